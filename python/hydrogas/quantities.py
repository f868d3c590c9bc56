"""Values with units, converted once to SI (the core works in SI only).

A bare number is SI; a string is a number and a unit, ``"12 MPa"``,
``"25 mm"``, ``"1.3e9 Pa"``, ``"2 L"``, ``"20 degC"``. pint does the parsing and the
dimension check.
"""

from __future__ import annotations

import math
from functools import lru_cache

from .errors import ParameterError


@lru_cache(maxsize=1)
def _registry():
    import pint  # imported on first use: it costs a fifth of a second

    # Offset units read as their absolute value: "20 degC" is 293.15 K.
    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def to_si(value: object, si_unit: str, what: str) -> float:
    """``value`` (number, or string with a unit) in ``si_unit``; ``what`` names it in errors."""
    if isinstance(value, bool):
        raise ParameterError(f"{what}: expected a number, got {value!r}", what)
    if isinstance(value, (int, float)):
        result = float(value)
    elif isinstance(value, str):
        result = _parse(value, si_unit, what)
    else:
        raise ParameterError(f"{what}: expected a number or a string such as '12 MPa', got {value!r}", what)
    if not math.isfinite(result):
        raise ParameterError(f"{what}: must be a finite number, got {value!r}", what)
    return result


def _parse(text: str, si_unit: str, what: str) -> float:
    try:
        return float(text)  # a bare number in a string is SI too
    except ValueError:
        pass
    import pint

    ureg = _registry()
    try:
        quantity = ureg.Quantity(text.strip())
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, ValueError, TypeError, AttributeError) as exc:
        raise ParameterError(f"{what}: cannot read {text!r} as a value with a unit ({exc})", what) from None
    if isinstance(quantity, (int, float)):
        return float(quantity)
    try:
        return float(quantity.to(ureg(si_unit)).magnitude)
    except pint.errors.DimensionalityError:
        raise ParameterError(
            f"{what}: {text!r} is not in units of {si_unit} (got {quantity.units:~})", what
        ) from None
