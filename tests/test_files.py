"""Output paths: FIFOs, devices and '-' written through, symlinks followed,
modes kept, unwritable places found before the run, SIGTERM cleaning up."""

import os
import stat
import subprocess
import sys
import threading

import numpy as np
import pytest

from hydrogas.cli import main
from hydrogas.errors import OutputError
from hydrogas.files import check_writable_file, check_writable_folder, remove_empty_planned, staged, together, write_text_atomic

RUN = ["simulate", "--frequency", "2", "--amplitude", "10mm", "--cycles", "1", "--points-per-cycle", "20"]
HEADER = "time,displacement,velocity,force,damping_force,p1,p2,p_gas,x_float"


def test_a_fifo_is_written_through_and_stays_a_fifo(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    os.mkfifo("f.csv")
    got = {}

    def reader():
        with open("f.csv") as handle:
            got["text"] = handle.read()

    t = threading.Thread(target=reader)
    t.start()
    assert main(RUN + ["--output", "f.csv"]) == 0
    t.join(30)
    assert stat.S_ISFIFO(os.stat("f.csv").st_mode)
    lines = [l for l in got["text"].splitlines() if not l.startswith("#")]  # past the metadata header
    assert lines[0] == HEADER and len(lines) == 22
    assert sorted(os.listdir()) == ["f.csv"]  # no temporary left


def test_a_symlink_is_followed_to_its_target_which_keeps_its_mode(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "data").mkdir()
    target = tmp_path / "data" / "t.csv"
    target.write_text("old\n")
    target.chmod(0o600)
    os.symlink("data/t.csv", "link.csv")
    assert main(RUN + ["--output", "link.csv"]) == 0
    assert os.path.islink("link.csv") and os.readlink("link.csv") == "data/t.csv"
    assert HEADER in target.read_text().splitlines()
    assert stat.S_IMODE(target.stat().st_mode) == 0o600
    assert sorted(os.listdir("data")) == ["t.csv"]


def test_an_existing_file_keeps_its_mode_and_a_new_one_gets_the_umask(tmp_path):
    old = tmp_path / "a.txt"
    old.write_text("x")
    old.chmod(0o640)
    write_text_atomic(old, "y")
    assert old.read_text() == "y" and stat.S_IMODE(old.stat().st_mode) == 0o640
    mask = os.umask(0o027)
    try:
        write_text_atomic(tmp_path / "b.txt", "z")
    finally:
        os.umask(mask)
    assert stat.S_IMODE((tmp_path / "b.txt").stat().st_mode) == 0o640


def test_dev_null_stays_a_device_and_dev_full_is_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(RUN + ["--output", "/dev/null"]) == 0
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full on this system")
    capsys.readouterr()
    assert main(RUN + ["--output", "/dev/full"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["hydrogas: error: output '/dev/full': cannot write (no space left on the device)"]
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)
    assert os.listdir() == []


def test_dash_writes_the_csv_to_standard_output_alone(tmp_path):
    r = subprocess.run([sys.executable, "-m", "hydrogas", *RUN, "--output", "-"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    lines = [l for l in r.stdout.splitlines() if not l.startswith("#")]
    table = np.loadtxt(lines[1:], delimiter=",")
    assert lines[0] == HEADER and table.shape == (21, 9)
    assert "peak force" in r.stderr  # the summary goes aside
    assert os.listdir(tmp_path) == []


def test_a_place_where_no_file_can_be_made_is_found_before_the_run(tmp_path):
    with pytest.raises(OutputError, match="cannot create a file in '/proc'"):
        check_writable_file("/proc/x.csv")
    with pytest.raises(OutputError, match="does not exist"):
        check_writable_file(tmp_path / "nowhere" / "x.csv")
    with pytest.raises(OutputError, match="is a folder"):
        check_writable_file(tmp_path)
    with pytest.raises(OutputError, match="cannot write in the folder '/proc'"):
        check_writable_folder("/proc/out")
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputError, match="exists and is not a folder"):
        check_writable_folder(tmp_path / "file")


def test_an_output_folder_is_made_on_the_first_write_and_goes_if_left_empty(tmp_path):
    out = check_writable_folder(tmp_path / "a" / "b")
    assert not (tmp_path / "a").exists()
    remove_empty_planned()
    out = check_writable_folder(tmp_path / "c")
    write_text_atomic(out / "x.txt", "1")
    assert (tmp_path / "c" / "x.txt").read_text() == "1"
    remove_empty_planned()
    assert (tmp_path / "c").is_dir()


def test_files_written_together_land_together_or_not_at_all(tmp_path):
    (tmp_path / "old.txt").write_text("old")
    with pytest.raises(RuntimeError):
        with together():
            write_text_atomic(tmp_path / "a.txt", "a")
            write_text_atomic(tmp_path / "old.txt", "new")
            assert not (tmp_path / "a.txt").exists() and (tmp_path / "old.txt").read_text() == "old"
            assert staged(tmp_path / "a.txt").read_text() == "a"  # what the block wrote, read before it lands
            raise RuntimeError("a figure failed")
    assert sorted(os.listdir(tmp_path)) == ["old.txt"] and (tmp_path / "old.txt").read_text() == "old"
    with together():
        write_text_atomic(tmp_path / "a.txt", "a")
        with together():  # an inner block lands with the outer one
            write_text_atomic(tmp_path / "b.txt", "b")
        assert not (tmp_path / "b.txt").exists()
        write_text_atomic(tmp_path / "old.txt", "new")
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "b.txt", "old.txt"] and (tmp_path / "old.txt").read_text() == "new"
    assert staged(tmp_path / "a.txt") == tmp_path / "a.txt"


def test_a_ride_whose_last_figure_fails_writes_nothing(tmp_path, monkeypatch, capsys):
    import hydrogas.ride.plots as plots

    def broken(*args, **kwargs):
        raise ValueError("the figure could not be drawn")

    monkeypatch.setattr(plots, "fig1_curves", broken)
    out = tmp_path / "ride"
    code = main(["ride", "--vehicle", "bmr-quarter", "--road", "sine:10mm:5m", "--speed", "20km/h", "--distance", "30m",
                 "--output", str(out)])
    assert code != 0 and "the figure could not be drawn" in capsys.readouterr().err
    assert not out.exists()  # neither the series, the summary, the figures before it, nor a temporary


SIGTERM_SCRIPT = """
import os, pathlib, signal, sys
from hydrogas import cli
original = pathlib.Path.write_text
def write_text(self, *a, **k):
    done = original(self, *a, **k)
    if self.name.startswith(".x."):  # the temporary file of x.csv, written
        os.kill(os.getpid(), signal.SIGTERM)  # as a user's kill would, mid-write
    return done
pathlib.Path.write_text = write_text
sys.exit(cli.main(sys.argv[1:]))
"""


def test_sigterm_mid_write_leaves_no_temporary_file(tmp_path):
    r = subprocess.run([sys.executable, "-c", SIGTERM_SCRIPT, *RUN, "--output", "x.csv"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 143, r.stderr
    assert r.stderr.strip() == "hydrogas: terminated"
    assert os.listdir(tmp_path) == []


def test_a_text_cell_with_a_hash_survives_the_comment_reader(tmp_path):
    """Readers skip the metadata header with comment="#", which would cut an unquoted
    'rec#1.csv' at its '#': such cells are quoted, and read back whole (others are not quoted)."""
    import pandas as pd

    from hydrogas import report, tables

    frame = pd.DataFrame({"file": ["rec#1.csv", 'a,"b"#c', "plain"], "force": [1.5, -2.25, float("nan")]})
    for path, write in ((tmp_path / "with.csv", lambda p: tables.write_csv(frame, p, {"unit": "BMR"})),
                        (tmp_path / "without.csv", lambda p: report.write_csv(frame, p))):
        write(path)
        back = pd.read_csv(path, comment="#")
        assert list(back["file"]) == list(frame["file"]) and back["force"][:2].tolist() == [1.5, -2.25]
        assert "\nplain," in path.read_text(encoding="utf-8")
