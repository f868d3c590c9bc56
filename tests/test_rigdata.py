"""Rig files: MTS 793 in both locales and plain CSV, read back exactly, and
every malformed file answered with its file, line and fault."""

import numpy as np
import pytest

import hydrogas as hg


@pytest.fixture(scope="module")
def run(bmr):
    return hg.simulate(bmr, hg.Sine(3.0, 0.02), cycles=2, points_per_cycle=120)


@pytest.mark.parametrize("locale", ["ENU", "DEU"])
def test_mts793_files_read_back_what_was_written(tmp_path, run, locale):
    path = tmp_path / f"rig_{locale}.dat"
    hg.write_mts793(path, run.time, run.displacement, run.force, locale=locale, blocks=3)
    text = path.read_text()
    assert text.count("MTS793|") == 3 and ("," in text.splitlines()[5]) == (locale == "DEU")
    rec = hg.read_mts793(path)
    assert rec.blocks == 3 and len(rec.time) == len(run.time)
    np.testing.assert_allclose(rec.time, run.time, rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(rec.displacement, run.displacement, rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(rec.force, run.force, rtol=1e-11)
    assert rec.units == {"time": "s", "displacement": "mm", "force": "kN"}


def test_csv_with_a_column_mapping_and_units(tmp_path, run):
    path = tmp_path / "rig.csv"
    rows = ["t,stroke,load"] + [f"{t:.17g},{s * 1e3:.17g},{f / 1e3:.17g}" for t, s, f in zip(run.time, run.displacement, run.force)]
    path.write_text("\n".join(rows) + "\n")
    rec = hg.read_table(path, columns={"time": "t", "displacement": "stroke", "force": "load"},
                        units={"displacement": "mm", "force": "kN"})
    np.testing.assert_allclose(rec.force, run.force, rtol=1e-12)
    np.testing.assert_allclose(rec.displacement, run.displacement, rtol=1e-12, atol=1e-16)
    flipped = hg.read_table(path, columns={"time": "t", "displacement": "stroke", "force": "load"},
                            units={"displacement": "mm", "force": "kN"}, convention="compression-positive")
    np.testing.assert_allclose(flipped.force, -rec.force)


def lines_of(tmp_path, run, **kw):
    path = tmp_path / "good.dat"
    hg.write_mts793(path, run.time[:20], run.displacement[:20], run.force[:20], **kw)
    return path.read_text().splitlines()


@pytest.mark.parametrize(
    "edit, line, says",
    [
        (lambda L: ["just some text"] + L[1:], 1, "not an MTS 793 data file"),
        (lambda L: [L[0].replace("|2|.|", "|7|.|")] + L[1:], 1, "unknown delimiter code '7'"),
        (lambda L: L[:3] + [L[3].replace("Axial Load", "Axial Force")] + L[4:], 4, "no channel 'Axial Load'"),
        (lambda L: L[:8] + [L[8].replace(L[8].split("\t")[2], "oops")] + L[9:], 9, "'oops' is not a number"),
        (lambda L: L[:9] + ["\t".join(L[9].split("\t")[:2])] + L[10:], 10, "truncated"),
        (lambda L: L[:10] + [L[7]] + L[11:], 11, "time does not increase"),
    ],
)
def test_malformed_files_name_the_file_line_and_fault(tmp_path, run, edit, line, says):
    bad = tmp_path / "bad.dat"
    bad.write_text("\n".join(edit(lines_of(tmp_path, run))) + "\n")
    with pytest.raises(hg.RigDataError) as err:
        hg.read_mts793(bad)
    message = str(err.value)
    assert message.startswith(f"{bad}:{line}: "), message
    assert says in message and "\n" not in message


def test_a_missing_csv_column_and_a_bad_convention(tmp_path):
    path = tmp_path / "rig.csv"
    path.write_text("time,displacement\n0,0\n1,0\n2,0\n3,0\n")
    with pytest.raises(hg.RigDataError, match=r"rig.csv:1: no column 'force'"):
        hg.read_table(path)
    path.write_text("time,displacement,force\n0,0,0\n1,0,0\n2,0,0\n3,0,0\n")
    with pytest.raises(hg.RigDataError, match="convention"):
        hg.read_table(path, convention="upside-down")


def test_a_rig_record_drives_the_model_through_its_measured_motion(tmp_path, bmr, run):
    path = tmp_path / "rig.dat"
    hg.write_mts793(path, run.time, run.displacement, run.force)
    rec = hg.read_mts793(path)
    again = hg.simulate(bmr, hg.Tabulated(rec.time, rec.displacement), times=rec.time)
    assert np.max(np.abs(again.force[120:] - rec.force[120:])) <= 2e-3 * np.ptp(rec.force)
