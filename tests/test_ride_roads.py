"""Roads as objects and as the command line's forms; measured profiles in any units."""

import numpy as np
import pytest

import hydrogas as hg
from hydrogas.errors import ExcitationError
from hydrogas.ride.road import ISO8608_CLASSES


def test_iso8608_classes_are_the_standards_geometric_means():
    # ISO 8608: class A 16e-6 m^3 at n0 = 0.1 cycles/m, each class four times the one before (to H).
    assert ISO8608_CLASSES["A"] == pytest.approx(16e-6)
    assert ISO8608_CLASSES["D"] == pytest.approx(1024e-6)
    assert ISO8608_CLASSES["H"] == pytest.approx(262144e-6)
    r = hg.road.ISO8608("d", seed=4)
    spec = r.to_spec(length=500.0)
    assert spec == {"kind": "iso8608", "class": "D", "seed": 4, "n_min": 0.011, "n_max": 2.83, "length": 500.0}
    assert r.g_d0 == pytest.approx(1024e-6)
    assert hg.road.ISO8608(gd0="2e-3 m^3").to_spec(length=1.0)["gd0"] == pytest.approx(2e-3)
    assert float(r.psd(0.2)) == pytest.approx(1024e-6 / 4)


@pytest.mark.parametrize("text,spec", [
    ("iso8608:E", {"kind": "iso8608", "class": "E"}),
    ("sine:20mm:4m", {"kind": "sine", "amplitude": 0.02, "wavelength": 4.0}),
    ("bump:0.1m:0.5m", {"kind": "bump", "height": 0.1, "length": 0.5, "start": 5.0}),
    ("pothole:80mm:0.6m:12m", {"kind": "pothole", "height": 0.08, "length": 0.6, "start": 12.0}),
    ("step:50mm", {"kind": "step", "height": 0.05, "start": 5.0}),
    ("ramp:0.1m:2m:1m", {"kind": "ramp", "height": 0.1, "length": 2.0, "start": 1.0}),
])
def test_the_command_line_forms(text, spec):
    got = hg.road.parse(text, seed=2).to_spec(length=100.0)
    assert {k: got[k] for k in spec} == spec


@pytest.mark.parametrize("text,words", [
    ("iso8608:J", "unknown (ISO 8608 classes are A to H)"),
    ("sine:20mm", "expected sine:AMPLITUDE:WAVELENGTH"),
    ("sine:20kg:4m", "not in units of m"),
    ("corrugation:1m", "unknown kind 'corrugation'"),
    ("bump:-0.1m:0.5m", "bump height: must be positive"),
])
def test_bad_roads_are_one_line_errors(text, words):
    with pytest.raises(ExcitationError) as e:
        hg.road.parse(text)
    assert words in str(e.value) and "\n" not in str(e.value)


def test_a_profile_in_any_units(tmp_path):
    p = tmp_path / "p.csv"
    p.write_text("# measured\nx [ft],z [mm]\n0,0\n10,5\n20,-3\n30,1\n40,0\n")
    prof = hg.road.Profile.from_csv(p, distance="x", elevation="z")
    assert prof.distance[1] == pytest.approx(3.048)
    assert prof.elevation[1] == pytest.approx(0.005)
    spec = hg.road.parse(f"profile:{p}").to_spec()
    assert spec["kind"] == "profile" and spec["elevation"][2] == pytest.approx(-0.003)
    q = tmp_path / "q.csv"
    q.write_text("0,0\n1,2\n2,1\n3,0\n")
    prof = hg.road.Profile.from_csv(q, units={"distance": "km", "elevation": "cm"})
    assert prof.distance[-1] == pytest.approx(3000.0) and prof.elevation[1] == pytest.approx(0.02)
    with pytest.raises(ExcitationError, match="units: unknown column 'distanse'"):  # not read as metres in silence
        hg.road.Profile.from_csv(q, units={"distanse": "ft"})


def test_a_profile_whose_distance_goes_back(tmp_path):
    p = tmp_path / "p.csv"
    p.write_text("d,h\n0,0\n1,0\n0.5,0\n2,0\n")
    with pytest.raises(ExcitationError, match="distance must increase"):
        hg.road.Profile.from_csv(p, distance="d", elevation="h")
    with pytest.raises(ExcitationError, match="no column 'e'"):
        hg.road.Profile.from_csv(p, distance="d", elevation="e")


def test_the_road_modules_examples_run():
    import doctest

    import hydrogas.ride.road as module

    result = doctest.testmod(module)
    assert result.failed == 0 and result.attempted > 0


def test_a_tyre_contact_length_averages_a_sine_road_by_its_closed_form():
    # A moving average over L passes a wave of wavelength a times sin(pi L / a) / (pi L / a).
    import math

    amplitude, wavelength, length = 0.01, 0.8, 0.3
    vehicle = hg.load_vehicle("bmr-quarter", overrides={"station_defaults.tyre_contact_length": f"{length} m"})
    assert vehicle.spec["stations"][0]["tyre_contact_length"] == pytest.approx(length)
    res = hg.ride(vehicle, hg.road.Sine(amplitude, wavelength), "10 m/s", "30 m", sample_rate=400, columns=["road"])
    t, road = res.data["time"], res.data["road_0"]
    steady = t > 1.0
    x = math.pi * length / wavelength
    k = 2 * math.pi / wavelength
    expected = amplitude * math.sin(x) / x * np.sin(k * 10.0 * t[steady])
    np.testing.assert_allclose(road[steady], expected, atol=1e-12)
    with pytest.raises(hg.ParameterError) as err:
        hg.load_vehicle("bmr-quarter", overrides={"station_defaults.tyre_contact_length": "-0.1 m"})
    assert "tyre_contact_length: must not be negative" in str(err.value) and "\n" not in str(err.value)


def test_a_profile_too_sparse_for_its_spline_is_warned_of_and_a_dense_one_is_not(tmp_path):
    import warnings

    sparse = tmp_path / "sparse.csv"
    sparse.write_text("0,0\n10,0.01\n20,0\n30,0.02\n200,0\n")
    with pytest.warns(UserWarning, match=r"between its points at 30 and 200 m the road's spline reaches"):
        hg.ride("bmr-quarter", f"profile:{sparse}", "30 km/h", "150 m", columns=["road_0"])
    x = np.arange(0.0, 200.0, 0.1)
    dense = tmp_path / "dense.csv"
    dense.write_text("".join(f"{a},{0.02 * np.sin(a / 3) + 0.005 * np.sin(2.1 * a)}\n" for a in x))
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        hg.ride("bmr-quarter", f"profile:{dense}", "30 km/h", "150 m", columns=["road_0"])
