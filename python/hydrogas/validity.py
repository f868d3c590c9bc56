"""Where a result left the model's validity, said where the user looks.

Every result carries ``valid`` and ``invalid_reason``; the functions that
return results (``simulate``, ``simulate_batch``, ``run_test_plan``, the gas
spring's, ``compare`` and ``fit``) call `warn_if_invalid`, which issues a
`ValidityWarning`. It is a `UserWarning`, so the usual filters apply::

    import warnings, hydrogas as hg
    warnings.simplefilter("error", hg.ValidityWarning)   # invalid results raise
    warnings.simplefilter("ignore", hg.ValidityWarning)  # or pass silently

The command line prints each warning as one line on stderr, and ``--strict``
turns any of them into exit code 4.
"""

from __future__ import annotations

import warnings
from typing import Iterable

from .display import human


class ValidityWarning(UserWarning):
    """A result lies (partly) outside the model's validity (docs/physics.md section 6):
    an absolute pressure fell to zero or below, or a volume reached zero."""


#: What each quantity the core watches is, in words, and its SI unit.
QUANTITIES = {
    "p1": ("the rebound-chamber pressure p1", "Pa"),
    "p2": ("the compression-chamber pressure p2", "Pa"),
    "rebound_volume": ("the rebound-chamber volume", "m^3"),
    "compression_volume": ("the compression-chamber volume", "m^3"),
    "gas_volume": ("the gas volume", "m^3"),
    "gas_temperature": ("the gas temperature", "K"),
}


def reason(invalid: dict | None) -> str | None:
    """The sentence for a core's ``{"time", "quantity", "value"}`` record (None when valid).

    The one wording of every place that tells it (the result, the warning, the
    command line's stderr line, the plan's summary and report): when the quantity
    first left the domain, and, for a pressure, the lowest it reached after, with when.

    >>> reason({"time": 0.1234567, "quantity": "p1", "value": -0.02e6, "lowest": -1.729e6, "lowest_time": 0.62})
    'the rebound-chamber pressure p1 fell below zero absolute at t = 0.123457 s (minimum -1.73 MPa at t = 0.62 s): real oil cavitates there'
    """
    if invalid is None:
        return None
    if "reason" in invalid:
        return invalid["reason"]
    quantity, value, time = invalid["quantity"], float(invalid["value"]), float(invalid["time"])
    words, unit = QUANTITIES.get(quantity, (quantity, ""))
    at = f"at t = {human(time, 's')}"
    if quantity == "oil_mass":  # the paper model's drift (simulate.rs, DRIFT_LIMIT)
        return (f"by t = {human(time, 's')} the paper model's oil mass had drifted enough to move the loop by more than "
                "1 % of its peak-to-peak force, and it drifts more every cycle (its equations do not conserve oil mass, "
                "docs/physics.md section 6): use the extended model, which does (--unit bmr-extended)")
    if unit == "Pa":
        floor = "below zero absolute" if value <= 0 else "to the oil's vapour pressure"
        if "lowest" not in invalid:  # a record that keeps only the first instant (a ride's station)
            return f"{words} fell {floor} {at}: real oil cavitates there"
        lowest, when = float(invalid["lowest"]), float(invalid.get("lowest_time", time))
        return (f"{words} fell {floor} {at} (minimum {human(lowest / 1e6, 'MPa', 3)} at t = {human(when, 's')}): "
                "real oil cavitates there")
    if unit == "m^3":
        return f"{at} {words} reached {human(value, 'm^3')}: the unit has run out of travel there"
    return f"{at} {words} reached {human(value, unit)}, outside the model's range"


def _reason_of(item) -> str | None:
    if item is None or isinstance(item, str):
        return item
    if isinstance(item, dict):
        return reason(item)
    return getattr(item, "invalid_reason", None)


def warn_if_invalid(result_or_reason, where: str = "", *, stacklevel: int = 2) -> bool:
    """Issues one `ValidityWarning` when ``result_or_reason`` is invalid: a
    result (anything with ``invalid_reason``), a core record dict, a reason
    string, or None (valid). ``where`` names the run ("2 Hz / 25 mm", "fit").
    Returns True when it warned."""
    text = _reason_of(result_or_reason)
    if not text:
        return False
    prefix = f"{where}: " if where else ""
    warnings.warn(f"{prefix}outside the model's validity: {text}", ValidityWarning, stacklevel=stacklevel + 1)
    return True


def warn_points(items: Iterable[tuple[str, object]], what: str = "points", *, stacklevel: int = 2) -> int:
    """One `ValidityWarning` naming every invalid item of ``(label, result_or_reason)``
    pairs (a test plan's points, a batch's runs); returns how many were invalid."""
    every = [(label, _reason_of(item)) for label, item in items]
    bad = [(label, text) for label, text in every if text]
    if bad:
        listed = "; ".join(f"{label}: {text}" for label, text in bad)
        # "1 of 4 points": a count that reads right in the singular too.
        warnings.warn(f"{len(bad)} of {len(every)} {what} outside the model's validity: {listed}", ValidityWarning,
                      stacklevel=stacklevel + 1)
    return len(bad)


__all__ = ["QUANTITIES", "ValidityWarning", "reason", "warn_if_invalid", "warn_points"]
