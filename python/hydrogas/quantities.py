"""Values with units, converted once to SI (the core works in SI only).

A bare number is SI; a string is a number and a unit, ``"12 MPa"``,
``"25 mm"``, ``"1.3e9 Pa"``, ``"2 L"``, ``"20 degC"``, ``"0.25 N*s/m"``.

The string is read by this module's own small grammar, never by an
expression evaluator::

    quantity := number [unit]
    number   := [+-] digits [. digits] [(e|E) [+-] digits]    (or .digits)
    unit     := (factor | 1) ((* | / | space) factor)*
    factor   := (name | "(" unit ")") [(^ | **) [+-] digits]

A name is a unit with an optional prefix (``MPa``, ``mm``, ``degC``); pint is
asked only to look each name up. The text is at most `MAX_LENGTH` characters,
exponents are whole numbers of at most `MAX_EXPONENT` in size and parentheses
nest at most `MAX_DEPTH` deep, so a parse does a bounded amount of work: no
string can make it hang. Anything else (arithmetic on numbers, ``;``, a unit
without a number, a number that is not finite) is a `ParameterError` naming
the value.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache

from .errors import ParameterError

MAX_LENGTH = 100
MAX_EXPONENT = 12
MAX_DEPTH = 4

_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_NAME = re.compile(r"[A-Za-z_\u00b0\u00b5\u03bc\u03a9][A-Za-z0-9_\u00b0\u00b5\u03bc\u03a9]*")
_INT = re.compile(r"[+-]?\d+")


@lru_cache(maxsize=1)
def _registry():
    import pint  # imported on first use: it costs a fifth of a second

    # Offset units read as their absolute value: "20 degC" is 293.15 K.
    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


@dataclass(frozen=True)
class Parsed:
    """A quantity string as the grammar reads it: the number, and the unit as
    ``((name, exponent), ...)`` (empty for a bare number). ``unit_text`` is the
    unit part as written (stripped), for callers that treat a suffix themselves
    (gauge pressure)."""

    number: float
    factors: tuple[tuple[str, int], ...]
    unit_text: str


class _Reader:
    def __init__(self, text: str, what: str):
        self.text, self.what, self.i = text, what, 0

    def fail(self, why: str) -> ParameterError:
        return ParameterError(f"{self.what}: cannot read {_shown(self.text)} as a number with a unit ({why})", _key(self.what))

    def skip(self) -> bool:
        start = self.i
        while self.i < len(self.text) and self.text[self.i] in " \t":
            self.i += 1
        return self.i > start

    def peek(self, s: str) -> bool:
        return self.text.startswith(s, self.i)

    def at_end(self) -> bool:
        return self.i >= len(self.text)

    def unit(self, depth: int) -> list[tuple[str, int]]:
        if re.match(r"1[ \t]*/", self.text[self.i : self.i + 40]):  # "1/s": a reciprocal
            self.i += 1
            factors: list[tuple[str, int]] = []
        else:
            factors = self.factor(depth)
        while True:
            spaced = self.skip()
            if self.at_end() or self.peek(")"):
                return factors
            sign = 1
            if self.peek("**"):
                raise self.fail(f"'**' at position {self.i + 1} must follow a unit")
            if self.peek("*"):
                self.i += 1
            elif self.peek("/"):
                self.i += 1
                sign = -1
            elif not spaced:
                raise self.fail(f"unexpected {self.text[self.i]!r} at position {self.i + 1}")
            self.skip()
            factors += [(n, sign * e) for n, e in self.factor(depth)]

    def factor(self, depth: int) -> list[tuple[str, int]]:
        if self.at_end():
            raise self.fail("a unit is missing at the end")
        if self.peek("("):
            if depth >= MAX_DEPTH:
                raise self.fail(f"parentheses nest deeper than {MAX_DEPTH}")
            self.i += 1
            self.skip()
            inner = self.unit(depth + 1)
            self.skip()
            if not self.peek(")"):
                raise self.fail("a '(' is not closed")
            self.i += 1
        else:
            m = _NAME.match(self.text, self.i)
            if not m:
                raise self.fail(f"expected a unit name at position {self.i + 1}, found {self.text[self.i]!r}")
            self.i = m.end()
            inner = [(m.group(), 1)]
        exponent = self.exponent()
        return [(n, e * exponent) for n, e in inner]

    def exponent(self) -> int:
        save = self.i
        self.skip()
        if self.peek("**"):
            self.i += 2
        elif self.peek("^"):
            self.i += 1
        else:
            self.i = save
            return 1
        self.skip()
        m = _INT.match(self.text, self.i)
        if not m:
            raise self.fail(f"an exponent must be a whole number (position {self.i + 1})")
        self.i = m.end()
        value = int(m.group())
        if abs(value) > MAX_EXPONENT:
            raise self.fail(f"the exponent {value} is larger than {MAX_EXPONENT}")
        if self.peek("^") or self.peek("**"):
            raise self.fail("an exponent of an exponent")
        return value


def _key(what: str) -> str | None:
    m = re.match(r"^parameter '([^']+)'$", what)
    return m.group(1) if m else None


def _shown(text: str) -> str:
    """The text as a message quotes it: whole when short, its head otherwise."""
    return repr(text) if len(text) <= 60 else repr(text[:57]) + "... (" + str(len(text)) + " characters)"


def parse(text: str, what: str = "value") -> Parsed:
    """Reads ``text`` by the grammar above; `ParameterError` naming ``what`` if it is not one."""
    if not isinstance(text, str):
        raise ParameterError(f"{what}: expected a string such as '12 MPa', got {text!r}", _key(what))
    if len(text) > MAX_LENGTH:
        raise ParameterError(f"{what}: {_shown(text)} is longer than {MAX_LENGTH} characters", _key(what))
    stripped = text.strip(" \t")
    if re.match(r"[+-]?(nan|inf(inity)?)\b", stripped, re.IGNORECASE):
        raise ParameterError(f"{what}: must be a finite number, got {text!r}", _key(what))
    r = _Reader(stripped, what)
    if not stripped:
        raise ParameterError(f"{what}: empty; expected a number with a unit, such as '12 MPa'", _key(what))
    m = _NUMBER.match(stripped)
    if not m:
        raise ParameterError(f"{what}: {_shown(text)} has no number; expected a number with a unit, such as '12 MPa'", _key(what))
    number = float(m.group())
    if not math.isfinite(number):
        raise ParameterError(f"{what}: {_shown(text)} is not a finite number", _key(what))
    r.i = m.end()
    r.skip()
    if r.text[r.i : r.i + 1] in ("*", "/", "^", "+", "-"):
        raise r.fail("one number and a unit, without arithmetic")
    unit_start = r.i
    factors: list[tuple[str, int]] = []
    if not r.at_end():
        factors = r.unit(0)
        r.skip()
        if not r.at_end():
            raise r.fail(f"unexpected {stripped[r.i]!r} at position {r.i + 1}")
    return Parsed(number, tuple(factors), stripped[unit_start:])


def _unit_of(factors: tuple[tuple[str, int], ...], text: str, what: str):
    """The pint unit of ``factors``: each name looked up alone, then multiplied."""
    import pint

    ureg = _registry()
    unit = ureg.dimensionless
    try:
        for name, exponent in factors:
            try:
                one = ureg.Unit(name)
            except pint.errors.UndefinedUnitError:
                raise ParameterError(f"{what}: cannot read {_shown(text)}: unknown unit {name!r}", _key(what)) from None
            unit = unit * one**exponent
    except ParameterError:
        raise
    except Exception as exc:  # noqa: BLE001 - any pint refusal is a bad unit, never a crash
        raise ParameterError(f"{what}: cannot use the unit of {_shown(text)} ({type(exc).__name__})", _key(what)) from None
    return unit


@lru_cache(maxsize=64)
def _target(si_unit: str):
    if si_unit.strip() == "1":
        return _registry().dimensionless
    return _unit_of(parse("1 " + si_unit, "unit").factors, si_unit, "unit")


def to_si(value: object, si_unit: str, what: str) -> float:
    """``value`` (number, or string with a unit) in ``si_unit``; ``what`` names it in errors."""
    if isinstance(value, bool):
        raise ParameterError(f"{what}: expected a number, got {value!r}", _key(what))
    if isinstance(value, (int, float)):
        try:
            result = float(value)
        except OverflowError:
            raise ParameterError(f"{what}: must be a finite number, got an integer of {len(str(abs(value)))} digits", _key(what)) from None
        if not math.isfinite(result):
            raise ParameterError(f"{what}: must be a finite number, got {result!r}", _key(what))
        return result
    if isinstance(value, str):
        return parsed_to_si(parse(value, what), value, si_unit, what)
    raise ParameterError(f"{what}: expected a number or a string such as '12 MPa', got {_shown(repr(value))}", _key(what))


def parsed_to_si(parsed: Parsed, text: str, si_unit: str, what: str) -> float:
    """A `Parsed` quantity in ``si_unit`` (the second half of `to_si`, for callers
    that look at the unit first, such as a gauge-pressure reading)."""
    import pint

    if not parsed.factors:
        return parsed.number  # a bare number in a string is SI too
    target = _target(si_unit)
    ureg = _registry()
    unit = _unit_of(parsed.factors, text, what)
    try:
        if len(parsed.factors) == 1 and parsed.factors[0][1] == 1:
            quantity = ureg.Quantity(parsed.number, parsed.factors[0][0])  # offset units (degC) alone
        else:
            quantity = ureg.Quantity(parsed.number, unit)
        result = float(quantity.to(target).magnitude)
    except pint.errors.DimensionalityError:
        raise ParameterError(f"{what}: {_shown(text)} is not in units of {si_unit} (got {unit:~})", _key(what)) from None
    except Exception as exc:  # noqa: BLE001 - overflow, an offset unit in a product: bad input
        raise ParameterError(f"{what}: cannot convert {_shown(text)} to {si_unit} ({type(exc).__name__})", _key(what)) from None
    if not math.isfinite(result):
        raise ParameterError(f"{what}: {_shown(text)} is not a finite number in {si_unit}", _key(what))
    return result
