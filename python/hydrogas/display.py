"""Numbers in messages as a person writes them: ``human(173.14999999999998, "K")``
is ``"173.15 K"``, not the float's seventeen digits."""

from __future__ import annotations

import math


def human(x: float, unit: str = "", digits: int = 6) -> str:
    """``x`` to ``digits`` significant digits (4 to 6 make sense), trailing
    zeros dropped, exponent form only where a plain one would be long, then the unit.

    >>> human(173.14999999999998, "K")
    '173.15 K'
    >>> human(0.025, "m"), human(12e6, "Pa"), human(1e-7)
    ('0.025 m', '1.2e+07 Pa', '1e-07')
    """
    try:
        value = float(x)
    except (TypeError, ValueError):
        return f"{x} {unit}".strip()
    if math.isnan(value):
        text = "nan"
    elif math.isinf(value):
        text = "inf" if value > 0 else "-inf"
    else:
        text = f"{value:.{digits}g}"
        if "e" in text:
            mantissa, _, exponent = text.partition("e")
            if "." in mantissa:
                mantissa = mantissa.rstrip("0").rstrip(".")
            text = f"{mantissa}e{exponent}"
    return f"{text} {unit}".strip() if unit else text


__all__ = ["human"]
