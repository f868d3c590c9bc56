"""The quantity grammar: what it reads, agreeing with pint on well-formed
strings, and that no string makes it hang or raise anything but ParameterError."""

import multiprocessing
import time

import pint
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hydrogas.errors import ParameterError
from hydrogas.quantities import parse, to_si

UREG = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


@pytest.mark.parametrize(
    "text, unit",
    [("12 MPa", "Pa"), ("25mm", "m"), ("-5 mm", "m"), ("+1.5e-3 km", "m"), (".5 L", "m^3"), ("3 cm^2", "m^2"),
     ("870 kg/m**3", "kg/m^3"), ("0.25 N*s/m", "N*s/m"), ("0.25 N s / m", "N*s/m"), ("1 kN/(m/s)", "N*s/m"),
     ("100 bar", "Pa"), ("36 km/h", "m/s"), ("2 Hz", "Hz"), ("7", "1"), ("20 degC", "K"), ("68 degF", "K"),
     ("1 m^-2", "1/m^2")],
)
def test_well_formed_strings_read_as_pint_reads_them(text, unit):
    expected = UREG.Quantity(text).to(UREG(unit).units).magnitude if not text.replace(".", "").isdigit() else float(text)
    assert to_si(text, unit, "x") == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    "text", ["10**10**10 mm", "1 MPa/0", "(10 MPa", "10**400 Pa", "__import__('os') Pa", "10 MPa; 2", "MPa", "1 m^13",
             "1 (((((m)))))", "2*3 m", "1e999 m", "1 m^2^2", "1 m ^", "1 m/", "1 m*", "1 m)", "", "   ", "1 °", "1 m\n2"],
)
def test_what_is_not_a_number_and_a_unit_is_one_parameter_error_naming_the_value(text):
    with pytest.raises(ParameterError) as info:
        to_si(text, "m", "parameter 'gas.volume'")
    message = str(info.value)
    assert message.startswith("parameter 'gas.volume'") and "\n" not in message and len(message) < 300
    assert info.value.key == "gas.volume"


def test_the_unit_part_is_there_for_a_caller_that_reads_a_suffix():
    parsed = parse("  12.5 MPa  ")
    assert parsed.number == 12.5 and parsed.factors == (("MPa", 1),) and parsed.unit_text == "MPa"
    assert parse("1 N s/m^2").factors == (("N", 1), ("s", 1), ("m", -2))


def _parse_quietly(text):
    try:
        to_si(text, "Pa", "x")
    except ParameterError:
        pass


_ALPHABET = st.sampled_from(list("0123456789.eE+-*/^() _aPMmkgsNdC;'\"%\\x") + ["**", "MPa", "mm", "__", "degC", "10**"])


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(st.lists(_ALPHABET, max_size=40).map("".join), st.text(max_size=60)))
def test_random_strings_never_hang_and_raise_only_parameter_error(text):
    start = time.perf_counter()
    try:
        value = to_si(text, "Pa", "x")
    except ParameterError as exc:
        assert "\n" not in str(exc)
    else:
        assert isinstance(value, float)
    assert time.perf_counter() - start < 0.5, f"{text!r} took {time.perf_counter() - start:.2f} s"


def test_the_strings_that_once_hung_return_at_once_in_a_process_of_their_own():
    # A hang in the parser would hang this process; a child with a time-out cannot.
    ctx = multiprocessing.get_context("fork")
    for text in ["10**10**10 mm", "9**9**9**9 Pa", "(10**10)**(10**10) Pa"]:
        child = ctx.Process(target=_parse_quietly, args=(text,))
        child.start()
        child.join(10)
        alive = child.is_alive()
        if alive:
            child.kill()
        assert not alive and child.exitcode == 0, text
