"""ISO 2631-1 weightings and measures against the standard's tables and closed forms;
absorbed power against a time-domain run of its body model."""

import math

import numpy as np
import pytest
from scipy import signal

from hydrogas.ride import iso2631
from hydrogas.ride.absorbed_power import DEFAULT_BODY, absorbed_power

# ISO 2631-1:1997 weighting factors x 1000 at the one-third-octave bands 0.5-80 Hz:
# W_k and W_d from Table 3 (principal weightings), W_e from Table 4 (additional weightings).
BANDS = [0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80]
TABLE = {
    "Wk": [418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036, 988, 902, 768, 636, 513, 405,
           314, 246, 186, 132],
    "Wd": [853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253, 212, 161, 125, 100, 80.0, 63.2,
           49.4, 38.8, 29.5, 21.1],
    "We": [862, 939, 941, 880, 772, 632, 512, 409, 323, 253, 202, 160, 125, 100, 80.1, 62.5, 50.0, 39.9, 31.6,
           24.7, 19.4, 14.8, 10.5],
}
# The table prints W_d at 10 Hz as 212; W_d falls as 1/f there (253 at 8 Hz, 161 at 12.5 Hz: 253 x 8/10 = 202)
# and the standard's own filter definition gives 201.7: a misprint, left out of the comparison.
MISPRINTS = {("Wd", 10)}


def _last_digit(value: float) -> float:
    """One unit of the last printed digit (the tables print three significant figures)."""
    return 10 ** (math.floor(math.log10(value)) - 2)


@pytest.mark.parametrize("name", ["Wk", "Wd", "We"])
def test_weightings_match_the_standards_table_within_its_rounding(name):
    # The tables are computed at the nominal band frequencies; compare there, within one unit of
    # the last printed digit (the printed values are the standard's own evaluation, rounded).
    for f, printed in zip(BANDS, TABLE[name]):
        if (name, f) in MISPRINTS:
            continue
        ours = 1000 * float(iso2631.magnitude(name, f))
        assert abs(ours - printed) <= _last_digit(printed), (name, f, ours, printed)


def test_the_left_out_entry_is_the_1_over_f_value():
    ours = 1000 * float(iso2631.magnitude("Wd", 10.0))
    assert ours == pytest.approx(253 * 8 / 10, rel=0.005)


@pytest.mark.parametrize("name,f", [("Wk", 1.0), ("Wk", 5.0), ("Wk", 16.0), ("Wd", 2.0), ("We", 0.8), ("We", 8.0)])
def test_weighted_rms_of_a_sine_is_amplitude_over_root_two_times_the_weighting(name, f):
    fs, a = 400.0, 1.7
    t = np.arange(int(60 * fs)) / fs
    aw = iso2631.weight(a * np.sin(2 * np.pi * f * t + 0.3), fs, name)
    steady = aw[int(15 * fs): int(45 * fs)]
    assert iso2631.rms(steady) == pytest.approx(a / math.sqrt(2) * float(iso2631.magnitude(name, f)), rel=2e-3)


def test_vdv_mtvv_and_crest_factor_of_a_sine():
    fs, a, f, T = 500.0, 2.0, 4.0, 20.0
    t = np.arange(int(T * fs)) / fs
    x = a * np.sin(2 * np.pi * f * t)
    # int (a sin)^4 dt over whole periods = 3 a^4 T / 8
    assert iso2631.vdv(x, fs) == pytest.approx(a * (3 * T / 8) ** 0.25, rel=1e-6)
    assert iso2631.mtvv(x, fs) == pytest.approx(a / math.sqrt(2), rel=1e-3)
    assert iso2631.crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-4)


def test_running_rms_sees_a_burst_for_one_second():
    fs = 100.0
    x = np.zeros(1000)
    x[500:550] = 3.0  # half a second at 3
    r = iso2631.running_rms(x, fs, 1.0)
    assert r.max() == pytest.approx(3.0 * math.sqrt(0.5), rel=1e-9)
    assert iso2631.mtvv(x, fs) == pytest.approx(3.0 * math.sqrt(0.5), rel=1e-9)


def test_comfort_reactions_follow_annex_c():
    assert iso2631.comfort_reaction(0.2) == "not uncomfortable"
    assert iso2631.comfort_reaction(0.55) == "a little uncomfortable / fairly uncomfortable"
    assert iso2631.comfort_reaction(1.3) == "uncomfortable / very uncomfortable"
    assert iso2631.comfort_reaction(3.0) == "extremely uncomfortable"


def _body_dissipation(acc, fs):
    """The same body model run in the time domain: mean power in its damper."""
    b = DEFAULT_BODY
    # States: relative displacement and velocity of m1 to the seat, driven by the seat acceleration a:
    # u'' = -(k u + c u') / m1 - a.
    sys = signal.StateSpace([[0, 1], [-b.k / b.m1, -b.c / b.m1]], [[0], [-1]], [[0, 1]], [[0]])
    t = np.arange(len(acc)) / fs
    _, du, _ = signal.lsim(sys, acc, t)
    return b.c * du**2


@pytest.mark.parametrize("f", [2.0, 5.0, 9.0])
def test_absorbed_power_of_a_sine_equals_the_body_models_dissipation(f):
    fs, a = 400.0, 1.5
    t = np.arange(int(40 * fs)) / fs
    x = a * np.sin(2 * np.pi * f * t)
    p_time = float(np.mean(_body_dissipation(x, fs)[int(10 * fs):]))
    assert absorbed_power(x[int(10 * fs):], fs) == pytest.approx(p_time, rel=5e-3)
    assert absorbed_power(x, fs) == pytest.approx(float(DEFAULT_BODY.coefficient(f)) * a**2 / 2, rel=2e-3)


def test_absorbed_power_peaks_near_5_hz_and_is_quadratic_in_amplitude():
    f = np.linspace(0.5, 30, 600)
    k = DEFAULT_BODY.coefficient(f)
    assert 4.0 < f[np.argmax(k)] < 6.0
    fs = 200.0
    t = np.arange(4000) / fs
    x = np.sin(2 * np.pi * 3 * t) + 0.4 * np.sin(2 * np.pi * 7 * t)
    assert absorbed_power(2 * x, fs) == pytest.approx(4 * absorbed_power(x, fs), rel=1e-12)


def test_the_limit_speed_is_interpolated_and_says_where_it_is_not_reached():
    from hydrogas.ride.limit import limit_speed

    v = [1.0, 2.0, 3.0, 4.0]
    assert limit_speed(v, [1.0, 4.0, 8.0, 9.0], 6.0) == (pytest.approx(2.5), "")
    speed, note = limit_speed(v, [1.0, 2.0, 3.0, 4.0], 6.0)
    assert math.isnan(speed) and "below 6 W up to 14.4 km/h" in note
    speed, note = limit_speed(v, [7.0, 8.0, 9.0, 9.5], 6.0)
    assert math.isnan(speed) and "above 6 W already at 3.6 km/h" in note
    speed, note = limit_speed(v, [1.0, 2.0, math.nan, 9.0], 6.0)
    assert math.isnan(speed) and "the run at 10.8 km/h failed" in note
