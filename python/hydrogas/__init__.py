"""hydrogas: simulator for hydro-gas (hydropneumatic) suspension units.

The physics and the stiff integrator run in a compiled core; this package
reads parameter files, runs experiments and hands back named arrays.

>>> import hydrogas as hg
>>> unit = hg.load_unit("bmr")
>>> res = hg.simulate(unit, hg.Sine(frequency=2.0, amplitude=0.025))
>>> df = res.last_cycle().to_pandas()
>>> list(df.columns)[:4]
['time', 'displacement', 'velocity', 'force']
"""

from ._core import __version__
from .errors import ExcitationError, HydrogasError, ParameterError, SolverError
from .experiment import Sine, Step, Tabulated, Triangle
from .parameters import ParameterInfo, Unit, available_units, load_unit, parameter_table
from .simulation import COLUMNS, AccuracyWarning, SimulationResult, SolverSettings, estimate_steps, simulate, simulate_batch
from .validity import ValidityWarning, warn_if_invalid
from .display import human
from .static import StaticCurve, static_curve
from .testplan import PlanResult, TestPlan, run_test_plan
from .metrics import cycle_metrics
from . import columns, examples, plot
from .tables import read as load_table
from . import rig
from .rig import (Comparison, Estimate, FitResult, MotionEstimate, RigDataError, RigRecord, compare,
                  dominant_frequency, estimate_motion, fit, read_mts793, read_table, steady_window, write_mts793)
from .fmu import export_fmu
from .fv import velocity_sweep
# The vehicle (docs/vehicle.md): `hg.ride(...)` runs a ride (the package is callable), `hg.road` the roads.
from .ride import RideLimit, RideResult, Vehicle, available_vehicles, load_vehicle, ride_batch, ride_limit, road
from . import ride
from .sweep import Sweep, SweepResult

__all__ = [
    "AccuracyWarning",
    "Step",
    "Triangle",
    "ValidityWarning",
    "estimate_steps",
    "human",
    "velocity_sweep",
    "warn_if_invalid",
    "COLUMNS",
    "ExcitationError",
    "HydrogasError",
    "ParameterError",
    "ParameterInfo",
    "SimulationResult",
    "Sine",
    "SolverError",
    "SolverSettings",
    "StaticCurve",
    "Tabulated",
    "PlanResult",
    "Comparison",
    "Estimate",
    "FitResult",
    "fit",
    "compare",
    "rig",
    "MotionEstimate",
    "estimate_motion",
    "dominant_frequency",
    "steady_window",
    "RigDataError",
    "RigRecord",
    "read_mts793",
    "read_table",
    "write_mts793",
    "RideLimit",
    "RideResult",
    "Vehicle",
    "available_vehicles",
    "load_vehicle",
    "ride",
    "ride_batch",
    "ride_limit",
    "road",
    "Sweep",
    "SweepResult",
    "TestPlan",
    "cycle_metrics",
    "run_test_plan",
    "Unit",
    "__version__",
    "columns",
    "examples",
    "export_fmu",
    "available_units",
    "load_table",
    "load_unit",
    "parameter_table",
    "plot",
    "simulate",
    "simulate_batch",
    "static_curve",
]
