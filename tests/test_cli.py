"""The command line, run for real in a subprocess."""

import subprocess
import sys

import numpy as np
import pytest


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "hydrogas", *args], capture_output=True, text=True, cwd=cwd)


def test_simulate_writes_the_csv_and_prints_the_peaks(tmp_path):
    out = tmp_path / "run.csv"
    r = run("simulate", "--frequency", "2", "--amplitude", "25mm", "--cycles", "3", "--points-per-cycle", "100", "--output", str(out))
    assert r.returncode == 0, r.stderr
    lines = [line for line in out.read_text().splitlines() if not line.startswith("# ")]
    assert lines[0] == "time,displacement,velocity,force,damping_force,p1,p2,p_gas,x_float"
    table = np.loadtxt(lines[1:], delimiter=",")
    assert table.shape == (301, 9)
    assert "peak force" in r.stdout and "rebound" in r.stdout and "compression" in r.stdout
    last = table[-101:, 3]
    assert f"{last.max() / 1e3:9.3f} kN" in r.stdout and f"{last.min() / 1e3:9.3f} kN" in r.stdout


def test_overrides_and_user_files(tmp_path):
    import hydrogas as hg

    path = tmp_path / "mine.toml"
    path.write_text(hg.load_unit("bmr").to_toml())
    out = tmp_path / "a.csv"
    r = run("simulate", "--unit", str(path), "--set", "gas.pressure=12 MPa", "--frequency", "1", "--amplitude", "0", "--cycles", "1", "--points-per-cycle", "10", "--output", str(out))
    assert r.returncode == 0, r.stderr
    force = hg.load_table(out)["force"].to_numpy()
    assert force[0] == pytest.approx(-(12e6 + 1.316 * 9.81 / 0.003216) * 0.005026, rel=1e-9)


def test_params_show_prints_the_table_with_units():
    r = run("params", "show", "bmr")
    assert r.returncode == 0, r.stderr
    line = next(l for l in r.stdout.splitlines() if l.startswith("gas.pressure"))
    assert "1e+07" in line and "Pa" in line
    assert len([l for l in r.stdout.splitlines() if not l.startswith("#")]) == 19  # header + 18 parameters


@pytest.mark.parametrize(
    "args, says",
    [
        (["--frequency", "0", "--amplitude", "10mm"], "frequency: must be positive"),
        (["--frequency", "2", "--amplitude", "0.3"], "would empty the gas volume"),
        (["--frequency", "2", "--amplitude", "10kg"], "amplitude"),
        (["--frequency", "2", "--amplitude", "10mm", "--set", "oil.densty=800"], "did you mean 'oil.density'"),
        (["--frequency", "2", "--amplitude", "10mm", "--set", "gas.pressure"], "expected KEY=VALUE"),
        (["--frequency", "2", "--amplitude", "10mm", "--unit", "nowhere.toml"], "neither a built-in unit"),
        (["--frequency", "2", "--amplitude", "10mm", "--cycles", "0"], "cycles"),
        (["--frequency", "2", "--amplitude", "10mm", "--rtol", "2"], "rtol"),
        (["--frequency", "2", "--amplitude", "10mm", "--method", "radau"], "method: unknown integrator 'radau'"),
        (["--amplitude", "10mm"], "required: --frequency"),
    ],
)
def test_bad_input_is_one_line_with_a_non_zero_exit_and_no_file(tmp_path, args, says):
    out = tmp_path / "never.csv"
    r = run("simulate", *args, "--output", str(out))
    assert r.returncode == 2
    assert says in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists() and not list(tmp_path.iterdir())


def test_an_unwritable_output_is_refused_before_any_work(tmp_path):
    r = run("simulate", "--frequency", "2", "--amplitude", "10mm", "--output", str(tmp_path / "no" / "such" / "dir.csv"))
    assert r.returncode == 2 and "does not exist" in r.stderr


def test_version_names_the_platform():
    r = run("--version")
    assert r.returncode == 0 and "hydrogas" in r.stdout and "Python" in r.stdout


def test_simulate_writes_what_the_suffix_says_and_refuses_others(tmp_path):
    import hydrogas as hg

    for suffix in (".xlsx", ".txt", ""):
        bad = tmp_path / f"x{suffix}"
        r = run("simulate", "--frequency", "2", "--amplitude", "25mm", "--output", str(bad))
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert "not a format" in r.stderr and ".csv or .parquet" in r.stderr
        assert not bad.exists() and r.stdout == ""
    pq, csv = tmp_path / "run.parquet", tmp_path / "run.csv"
    for out in (pq, csv):
        r = run("simulate", "--set", "gas.pressure=12 MPa", "--frequency", "2", "--amplitude", "25mm", "--cycles", "2",
                "--points-per-cycle", "40", "--output", str(out))
        assert r.returncode == 0, r.stderr
    assert pq.read_bytes()[:4] == b"PAR1"
    a, b = hg.load_table(pq), hg.load_table(csv)
    np.testing.assert_allclose(a["force"], b["force"], rtol=1e-9)
    for meta in (a.attrs, b.attrs):
        assert meta["overrides"] == {"gas.pressure": "12 MPa"} and meta["unit"] == "BMR" and meta["model"] == "paper"
        assert meta["gas_model"] == "polytropic" and meta["solver"]["method"] == "rodas4p" and meta["valid"] is True
        assert meta["hydrogas_version"] == hg.__version__
