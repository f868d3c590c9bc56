"""The runtime dependencies are complete: a fresh venv with the wheel and what
pyproject declares (pinned by constraints.txt), no test extras, imports every
module of hydrogas and runs `hydrogas fit --help`.

Slow the first time (it builds the wheel and installs the dependencies); pip's
cache and cargo's incremental build make it quick after that.
"""

import os
import pkgutil
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def sh(*args, **kw):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kw)
    assert r.returncode == 0, f"{' '.join(map(str, args))}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


def test_a_venv_of_the_wheel_alone_imports_everything(tmp_path):
    maturin = shutil.which("maturin", path=str(Path(sys.executable).parent)) or shutil.which("maturin")
    assert maturin, "maturin is installed with the build tools (Makefile)"
    wheels = tmp_path / "wheels"
    sh(maturin, "build", "--release", "--quiet", "--out", wheels, cwd=ROOT)
    (wheel,) = wheels.glob("hydrogas-*.whl")
    venv = tmp_path / "venv"
    sh(sys.executable, "-m", "venv", venv)
    python = venv / "bin" / "python"
    # What `pip install .` installs: the package and its declared dependencies, nothing of the test extras.
    sh(python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "-c", ROOT / "constraints.txt", wheel)
    # Every module but the two __main__ entry points (importing one runs the command), which run below.
    names = sorted(m.name for m in pkgutil.walk_packages([str(ROOT / "python" / "hydrogas")], "hydrogas.")
                   if not m.name.endswith("__main__"))
    assert "hydrogas.cli.rig" in names and "hydrogas.rig.fit" in names
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    script = "import importlib, sys\nfor name in sys.argv[1:]:\n    importlib.import_module(name)\nprint('imported', len(sys.argv) - 1)"
    r = sh(python, "-c", script, "hydrogas", *names, cwd=tmp_path, env=env)
    assert f"imported {len(names) + 1}" in r.stdout
    # Nothing came from the test extras or the source tree.
    r = sh(python, "-c", "import hydrogas, importlib.util as u; print(hydrogas.__file__); print(u.find_spec('pytest'))", cwd=tmp_path, env=env)
    assert str(venv) in r.stdout.splitlines()[0] and r.stdout.splitlines()[1] == "None"
    r = sh(venv / "bin" / "hydrogas", "fit", "--help", cwd=tmp_path, env=env)
    assert "--params" in r.stdout and "--rtol" in r.stdout
    for module in ("hydrogas", "hydrogas.cli"):
        assert sh(python, "-m", module, "--version", cwd=tmp_path, env=env).stdout.startswith("hydrogas ")
