"""Type stubs of the compiled core (crates/hydrogas-py)."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

class CoreUnit:
    def __init__(self, values: dict[str, float], model: str = "paper") -> None: ...
    def stroke(self) -> tuple[float, float]: ...
    def static_pressure(self) -> float: ...
    def static_force(self, displacement: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def check_sine(self, frequency: float, amplitude: float) -> None: ...

def simulate_sine(
    unit: CoreUnit,
    frequency: float,
    amplitude: float,
    cycles: int,
    points_per_cycle: int,
    rtol: float,
    atol: float | None = None,
    step_budget: int = 2_000_000,
) -> dict[str, Any]: ...
def simulate_sine_batch(
    unit: CoreUnit,
    sines: list[tuple[float, float]],
    cycles: int,
    points_per_cycle: int,
    rtol: float,
    atol: float | None = None,
    step_budget: int = 2_000_000,
) -> list[dict[str, Any] | BaseException]: ...
def parameter_table(which: str) -> list[tuple[str, str, str, str, float]]: ...
def default_tolerances() -> tuple[float, float]: ...
