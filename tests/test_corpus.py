"""The bad-input corpus (tests/corpus/*.toml): every case runs the command line
in a fresh folder and asserts its exit code, one line on stderr that names
the thing, and that nothing was left behind (no file, no folder, no hidden
temporary). Each bug found gets its case here; the corpus only grows.

A case: ``id``, ``argv``, ``exit``, ``stderr`` (a substring of the one line),
and optionally ``files`` (name -> text written before the run), ``hex_files``
(name -> bytes as hex), ``creates`` (what a successful run may leave),
``lines`` (how many stderr lines, default 1).
"""

from __future__ import annotations

import signal
import tomllib
from pathlib import Path

import pytest

from hydrogas.cli import main

CORPUS = Path(__file__).parent / "corpus"


def _cases():
    for path in sorted(CORPUS.glob("*.toml")):
        for case in tomllib.loads(path.read_text(encoding="utf-8"))["case"]:
            yield pytest.param(case, id=f"{path.stem}:{case['id']}")


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def _alarm(signum, frame):
    raise TimeoutError("the case ran longer than its time limit")


@pytest.mark.parametrize("case", list(_cases()))
def test_case(case, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for name, text in case.get("files", {}).items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    for name, data in case.get("hex_files", {}).items():
        (tmp_path / name).write_bytes(bytes.fromhex(data))
    before = _tree(tmp_path)
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(case.get("time_limit", 60))
    try:
        code = main(case["argv"])
    except SystemExit as exc:  # argparse
        code = exc.code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    err = capsys.readouterr().err
    assert code == case["exit"], err
    lines = [l for l in err.splitlines() if l.strip()]
    if case["exit"] != 0:
        assert len(lines) == case.get("lines", 1), err
    assert case["stderr"] in err, err
    assert "Traceback" not in err and "internal error" not in err or case["exit"] == 1, err
    left = _tree(tmp_path) - before - set(case.get("creates", []))
    assert not left, f"left behind: {sorted(left)}"


def test_the_corpus_is_large_and_every_id_is_unique():
    ids = [c.values[0]["id"] for c in _cases()]
    assert len(ids) == len(set(ids))
    assert len(ids) >= 100  # raised as the corpus grows
