"""The unit on a vehicle: vehicle files, roads, the ride and its measures
(docs/vehicle.md). One module a concern:

- `vehicle`: vehicle files (TOML) read into the core's vehicle dict; the torsion-bar twin;
- `road`: roads as objects and the command line's forms;
- `run`: `ride` and `ride_batch` (the run itself is the core's);
- `result`: `RideResult`, the series and the summary;
- `iso2631`, `absorbed_power`, `measures`: the ride measures;
- `limit`: the ride-limited speed;
- `plots`, `report`: the figures and the HTML report.

``hydrogas.ride`` is this package, and calling it runs `ride`:
``hg.ride(vehicle, road, speed, distance)`` is ``hg.ride.ride(...)``, while
``hg.ride.road``, ``import hydrogas.ride.road`` and the rest stay modules.
"""

import sys as _sys
import types as _types

from . import road
from .limit import RideLimit, limit_speed, ride_limit
from .result import RideResult
from .run import DEFAULT_SAMPLE_RATE, ride, ride_batch
from .vehicle import TrailingArm, Vehicle, available_vehicles, load_vehicle

__all__ = ["DEFAULT_SAMPLE_RATE", "RideLimit", "RideResult", "TrailingArm", "Vehicle", "available_vehicles",
           "limit_speed", "load_vehicle", "ride", "ride_batch", "ride_limit", "road"]


class _CallablePackage(_types.ModuleType):
    """The package, callable as its `ride` function."""

    def __call__(self, *args, **kwargs):
        return ride(*args, **kwargs)


_sys.modules[__name__].__class__ = _CallablePackage
