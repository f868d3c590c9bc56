"""Rig data: reading a rig's records, estimating the motion it made and the lag
between its channels, comparing a unit against the records, identifying the
unit's parameters from them, and intervals by a block bootstrap.

Modules: `read` (MTS 793 and CSV files), `motion` (harmonic fit, smoothing
spline), `lag` (channel delay), `compare`, `fit`, `bootstrap`, `names`
(output names unique across a run's records).
"""

from .read import CONVENTIONS, MTS_CHANNELS, RigDataError, RigRecord, read_mts793, read_table, write_mts793
from .motion import MOTIONS, MotionEstimate, estimate_motion, noise_level
from .lag import estimate_lag
from .compare import Comparison, compare, dominant_frequency, plan_record, plot_comparison, steady_window
from .fit import Estimate, FitResult, fit, fitted_toml
from .bootstrap import block_bootstrap
from .names import unique_stems

__all__ = ["CONVENTIONS", "Comparison", "Estimate", "FitResult", "MOTIONS", "MTS_CHANNELS", "MotionEstimate",
           "RigDataError", "RigRecord", "block_bootstrap", "compare", "dominant_frequency", "estimate_lag",
           "estimate_motion", "fit", "fitted_toml", "noise_level", "plan_record", "plot_comparison", "read_mts793",
           "read_table", "steady_window", "unique_stems", "write_mts793"]
