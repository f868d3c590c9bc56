"""The unit as a co-simulation FMU (FMI 3.0 or 2.0) for the simulators that
import them (Simulink, Dymola, OpenModelica, Hopsan, Adams, Chrono, FMPy ...).

The FMU carries the compiled core (crate ``hydrogas-fmu``) implementing the
standard's C API; between communication points the unit integrates itself
with its own stiff solver. Inputs: ``displacement`` and ``velocity``
(extension positive, docs/physics.md section 2); outputs: ``force``,
``damping_force``, ``p1``, ``p2``, ``p_gas``, ``x_float``,
``gas_temperature`` and ``valid``; every parameter of the unit by its dotted
name, tunable before initialisation.

Example: ``hg.export_fmu(hg.load_unit("bmr"), "bmr.fmu", fmi_version=3)``.
"""

from __future__ import annotations

import ctypes
import math
import platform
import uuid
import zipfile
from pathlib import Path

from ..errors import HydrogasError, ParameterError
from ..files import write_atomic
from ..parameters import Unit

LIBRARY = "libhydrogas_fmu.so"
#: The library's name inside the FMU: the model identifier.
MODEL_IDENTIFIER = "hydrogas"
#: FMI's platform folder names of this build, per version.
PLATFORMS = {3: "x86_64-linux", 2: "linux64"}

_HERE = Path(__file__).resolve().parent


def library_path() -> Path:
    """The compiled FMU library: the copy `make build` puts beside this module,
    else the workspace's cargo build (a source checkout)."""
    candidates = [_HERE / "binaries" / LIBRARY, _HERE.parents[2] / "target" / "release" / LIBRARY]
    for c in candidates:
        if c.is_file():
            return c
    raise HydrogasError(
        f"the FMU library {LIBRARY} is not built (looked in {', '.join(str(c.parent) for c in candidates)}); run `make build`"
    )


def _check_platform() -> None:
    if platform.system() != "Linux" or platform.machine() not in ("x86_64", "AMD64"):
        raise HydrogasError(f"FMUs are built for x86_64 Linux only, not {platform.system()} {platform.machine()}")


def resource_text(unit: Unit, token: str) -> str:
    """The unit as the FMU's ``resources/unit.txt`` holds it (SI values)."""
    lines = [
        "# hydrogas FMU: the unit (SI values, docs/physics.md section 4)",
        f"token = {token}",
        f"name = {unit.name}",
        f"model = {unit.model}",
        f"gas.model = {unit.gas}",
    ]
    for key, value in unit.values.items():
        lines.append(f"{key} = {'inf' if math.isinf(value) and value > 0 else repr(float(value))}")
    return "\n".join(lines) + "\n"


def model_description(unit: Unit, fmi_version: int = 3, token: str | None = None) -> str:
    """The modelDescription.xml of ``unit``'s FMU, as the library writes it."""
    if fmi_version not in PLATFORMS:
        raise ParameterError(f"fmi_version: must be 3 or 2, got {fmi_version!r}", "fmi_version")
    lib = ctypes.CDLL(str(library_path()))
    lib.hydrogas_fmu_model_description.restype = ctypes.c_void_p
    lib.hydrogas_fmu_model_description.argtypes = [ctypes.c_int, ctypes.c_char_p]
    lib.hydrogas_fmu_free_string.argtypes = [ctypes.c_void_p]
    text = resource_text(unit, token or f"{{{uuid.uuid4()}}}")
    ptr = lib.hydrogas_fmu_model_description(int(fmi_version), text.encode())
    try:
        xml = ctypes.string_at(ptr).decode()
    finally:
        lib.hydrogas_fmu_free_string(ptr)
    if xml.startswith("error: "):
        raise ParameterError(f"the unit cannot be exported: {xml[7:]}", "unit")
    return xml


def export_fmu(unit: Unit, path: "str | Path", fmi_version: int = 3) -> Path:
    """Writes ``unit`` as a co-simulation FMU of FMI version ``fmi_version``
    (3 or 2) to ``path`` (atomically) and returns the path."""
    if not isinstance(unit, Unit):
        raise ParameterError(f"unit: must be a hydrogas Unit, got {type(unit).__name__}", "unit")
    if isinstance(fmi_version, bool) or fmi_version not in PLATFORMS:
        raise ParameterError(f"fmi_version: must be 3 or 2, got {fmi_version!r}", "fmi_version")
    _check_platform()
    path = Path(path)
    if path.suffix != ".fmu":
        raise HydrogasError(f"{path}: an FMU's file name ends in .fmu")
    token = f"{{{uuid.uuid4()}}}"
    xml = model_description(unit, fmi_version, token)
    binary = library_path().read_bytes()
    resources = resource_text(unit, token)

    def write(tmp: str) -> None:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", xml)
            info = zipfile.ZipInfo(f"binaries/{PLATFORMS[fmi_version]}/{MODEL_IDENTIFIER}.so")
            info.external_attr = 0o755 << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, binary)
            z.writestr("resources/unit.txt", resources)

    return write_atomic(path, write)


__all__ = ["export_fmu", "library_path", "model_description", "resource_text", "MODEL_IDENTIFIER", "PLATFORMS"]
