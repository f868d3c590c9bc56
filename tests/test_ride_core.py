"""The ride through the core against independent truth: a linear quarter vehicle against
its 2-DOF transfer function (random and sine roads), the generated ISO 8608 profile's
PSD, the torsion-bar twin's matching, and the Python geometry against the core's."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy import integrate, signal

import hydrogas as hg
from hydrogas.ride.plots import fig1_curves
from hydrogas.ride.vehicle import Vehicle

G = 9.81
MS, MU, K, C, KT, CT = 5125.4, 250.0, 249.4e3, 9.48e3, 1.0e6, 1.5e3


def linear_quarter(damping=C, tyre_damping=CT):
    spec = {
        "name": "linear-quarter", "gravity": G,
        "hull": {"mass": MS, "pitch_inertia": 0.0, "seat_x": 0.0},
        "stations": [{
            "name": "1", "x": 0.0,
            "suspension": {"kind": "linear", "stiffness": K, "damping": damping, "static_force": -MS * G},
            "mounting": {"kind": "direct"},
            "wheel_mass": MU, "tyre_stiffness": KT, "tyre_damping": tyre_damping,
        }],
    }
    return Vehicle.from_spec(spec)


def transfer(f, damping=C, tyre_damping=CT):
    """The 2-DOF quarter vehicle's response to the road h: hull acceleration and wheel
    travel (w = z_u - z_s, bump positive), per metre of road, at frequency f (Hz)."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    ks, kt = K + damping * s, KT + tyre_damping * s
    # [MS s^2 + ks, -ks; -ks, MU s^2 + ks + kt] [zs; zu] = [0; kt h]
    det = (MS * s**2 + ks) * (MU * s**2 + ks + kt) - ks**2
    zs = ks * kt / det
    zu = (MS * s**2 + ks) * kt / det
    return s**2 * zs, zu - zs


@pytest.fixture(scope="module")
def quarter_on_class_c():
    road = hg.road.ISO8608("C", seed=7)
    return road, hg.ride(linear_quarter(), road, "30 km/h", "1 km", settle=10.0)


def test_linear_quarter_on_iso8608_against_the_closed_form(quarter_on_class_c):
    road, res = quarter_on_class_c
    assert res.measures["lift_off_share_max"] == 0.0  # the system stays linear
    v = res.speed
    fmin, fmax = road.n_min * v, road.n_max * v

    def variance(which):
        def integrand(f):
            h = transfer(f)[which]
            return abs(h) ** 2 * road.psd(f / v) / v
        # the temporal PSD of the road is G_d(f / v) / v over the band f = v n
        edges = np.geomspace(fmin, fmax, 40)
        return sum(integrate.quad(integrand, a, b, limit=200)[0] for a, b in zip(edges[:-1], edges[1:]))

    start = int(10.0 * res.sample_rate)
    acc = res.data["hull_heave_acc"][start:]
    travel = res.data["wheel_travel_0"][start:]
    assert np.sqrt(np.mean(acc**2)) == pytest.approx(math.sqrt(variance(0)), rel=0.03)
    assert np.sqrt(np.mean(travel**2)) == pytest.approx(math.sqrt(variance(1)), rel=0.03)


@pytest.mark.parametrize("speed_kmh,wavelength", [(20.0, 4.0), (36.0, 2.5)])
def test_linear_quarter_on_a_sine_road_against_the_steady_state_response(speed_kmh, wavelength):
    amplitude = 0.01
    res = hg.ride(linear_quarter(), hg.road.Sine(amplitude, wavelength), f"{speed_kmh} km/h", f"{speed_kmh / 3.6 * 40} m")
    v = speed_kmh / 3.6
    f = v / wavelength
    t = res.data["time"]
    steady = t > t[-1] - 10.0  # the last 10 s: transients (time constant about 1.2 s) long gone
    basis = np.column_stack([np.sin(2 * np.pi * f * t[steady]), np.cos(2 * np.pi * f * t[steady]), np.ones(steady.sum())])
    for column, which in (("hull_heave_acc", 0), ("wheel_travel_0", 1)):
        coef, *_ = np.linalg.lstsq(basis, res.data[column][steady], rcond=None)
        measured = math.hypot(coef[0], coef[1])
        expected = abs(transfer(f)[which]) * amplitude
        assert measured == pytest.approx(expected, rel=0.005), column


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_generated_iso8608_profile_follows_its_class(seed):
    road = hg.road.ISO8608("D", seed=seed)
    dx = 0.05
    d = np.arange(5.0, 4005.0, dx)  # past the 5 m fade-in
    h = road.elevation(d)
    n, p = signal.welch(h, fs=1 / dx, nperseg=8192)
    band = (n > 0.03) & (n < 2.0)
    slope, intercept = np.polyfit(np.log10(n[band] / 0.1), np.log10(p[band]), 1)
    assert slope == pytest.approx(-2.0, abs=0.1)
    assert 10**intercept == pytest.approx(road.g_d0, rel=0.15)
    assert np.array_equal(h, road.elevation(d))
    assert not np.array_equal(h, road.with_seed(seed + 10).elevation(d))


def test_the_torsion_bar_twin_matches_the_units_static_load_and_rate():
    unit_vehicle = hg.load_vehicle("bmr-pitch")
    bar = unit_vehicle.with_suspension("torsion-bar")
    unit = hg.load_unit("bmr")
    su, sb = unit_vehicle.static_state(), bar.static_state()
    for i, (a, b) in enumerate(zip(su["stations"], sb["stations"])):
        spring = bar.spec["stations"][i]["suspension"]
        assert spring["kind"] == "linear"
        s0 = float(a["unit_s"])
        # The line through the unit's static point (the core's spring: static_force + stiffness s).
        assert spring["static_force"] + spring["stiffness"] * s0 == pytest.approx(unit.static_force(s0), rel=1e-9)
        assert float(b["unit_s"]) == pytest.approx(s0, abs=1e-7)
        curve = hg.static_curve(unit, [float(a["unit_s"])])
        assert spring["stiffness"] == pytest.approx(curve.stiffness[0], rel=1e-4)
        # The same load on the tyre but the unit's piston, which the core lumps into the unsprung mass
        # as m_p r0^2 (r0 the static motion ratio) and the twin has not.
        lumped = unit["piston.mass"] * float(a["motion_ratio"]) ** 2 * G
        assert b["tyre_force"] == pytest.approx(a["tyre_force"] - lumped, rel=1e-9)
    # The damper: the unit's equivalent viscous damping at 2 Hz / 25 mm, as the test plan's
    # loop metrics compute it (a second implementation).
    plan = hg.run_test_plan(unit, hg.TestPlan([2.0], [0.025], cycles=4))
    c_plan = float(plan.summary["equivalent_damping"].iloc[0])
    assert bar.spec["stations"][0]["suspension"]["damping"] == pytest.approx(c_plan, rel=0.01)


def test_static_state_carries_the_hull_and_puts_the_built_in_units_at_mid_stroke():
    for name in ("bmr-quarter", "bmr-pitch"):
        v = hg.load_vehicle(name)
        st = v.static_state()
        m_p = hg.load_unit("bmr")["piston.mass"]  # lumped into the unsprung mass as m_p r0^2
        total = v.spec["hull"]["mass"] + sum(s["wheel_mass"] + m_p * float(t["motion_ratio"]) ** 2
                                             for s, t in zip(v.spec["stations"], st["stations"]))
        assert sum(s["tyre_force"] for s in st["stations"]) == pytest.approx(total * v.spec["gravity"], rel=1e-9)
        for s in st["stations"]:
            assert abs(s["unit_s"]) < 1e-4  # mid-stroke to 0.1 mm (the hull mass is rounded to 10 g)


def test_the_cores_motion_ratio_is_the_python_geometrys():
    v = hg.load_vehicle("bmr-pitch")
    res = hg.ride(v, hg.road.Bump("60 mm", "1 m", start="2 m"), "10 km/h", "15 m")
    w, mr = res.data["wheel_travel_0"], res.data["motion_ratio_0"]
    assert np.ptp(w) > 0.02
    assert np.allclose(mr, v.motion_ratio(0, w), rtol=1e-6, atol=1e-9)
    # Fig. 1's wheel force is the unit force times the motion ratio, static curve included.
    travel, unit_wheel, bar_wheel = fig1_curves(v, 0)
    mid = np.argmin(np.abs(travel))
    assert unit_wheel[mid] == pytest.approx(bar_wheel[mid], rel=1e-6)
    assert unit_wheel[mid] == pytest.approx(v.spec["hull"]["mass"] * G / 6, rel=1e-5)


def test_fig1_of_a_hull_near_the_units_end_keeps_to_the_stroke_and_meets_the_static_load():
    # 80 t on the quarter unit stands ~2 mm from the end of its stroke, nearer than the stops.
    v = hg.load_vehicle("bmr-quarter", overrides={"hull.mass": "80 t"})
    travel, unit_wheel, bar_wheel = fig1_curves(v, 0)
    s_min, s_max = v.units[0].stroke()
    static = v.static_state()["stations"][0]
    s = static["unit_s"] - travel  # direct mounting
    assert s.min() > s_min and s.max() < s_max and len(travel) == 161
    assert static["unit_s"] - s_min < 0.005 and travel.min() < -0.1  # the extension side is left whole
    # At zero travel both curves carry the station's static load, the hull's weight.
    at0 = np.interp(0.0, travel, unit_wheel)
    assert at0 == pytest.approx(80e3 * v.spec["gravity"], rel=1e-4)
    assert np.interp(0.0, travel, bar_wheel) == pytest.approx(at0, rel=1e-4)


def test_a_unit_and_its_twin_see_the_same_road_and_differ_by_the_units_nonlinearity():
    road = hg.road.ISO8608("D", seed=5)
    a = hg.ride("bmr-quarter", road, "30 km/h", "300 m", settle=5.0)
    b = hg.ride("bmr-quarter", road, "30 km/h", "300 m", settle=5.0, suspension="torsion-bar")
    assert a.vehicle.suspension == "unit" and b.vehicle.suspension == "torsion-bar"
    assert np.array_equal(a.data["road_0"], b.data["road_0"])
    ma, mb = a.measures, b.measures
    assert ma["seat_weighted_rms"] > 0 and mb["seat_weighted_rms"] > 0
    # Same static load and mid-stroke rate, damping matched at one point: close, not equal.
    assert ma["seat_weighted_rms"] == pytest.approx(mb["seat_weighted_rms"], rel=0.5)
    assert ma["seat_weighted_rms"] != pytest.approx(mb["seat_weighted_rms"], rel=1e-3)


def test_the_result_as_pandas_xarray_parquet_and_summary(tmp_path):
    res = hg.ride("bmr-pitch", "bump:50mm:1m:2m", "15 km/h", "15 m")
    frame = res.to_pandas()
    assert len(frame) == len(res) and {"seat_acc", "wheel_travel_5", "p_gas_0"} <= set(frame.columns)
    ds = res.to_xarray()
    assert ds["wheel_travel"].dims == ("time", "station") and ds.sizes["station"] == 6
    np.testing.assert_array_equal(ds["unit_force"].values[:, 2], res.data["unit_force_2"])
    path = res.to_parquet(tmp_path / "r.parquet")
    back = pd.read_parquet(path)
    np.testing.assert_array_equal(back["tyre_force_3"].to_numpy(), res.data["tyre_force_3"])
    s = res.summary
    assert len(s) == 1 and s["valid"].iloc[0] and s["vehicle"].iloc[0] == "bmr-pitch"
    assert s["seat_weighted_rms"].iloc[0] == res.measures["seat_weighted_rms"] > 0
    # The seat is the hull's point at seat_x: a_seat = heave acc + seat_x pitch acc.
    x = res.vehicle.spec["hull"]["seat_x"]
    np.testing.assert_allclose(res.data["seat_acc"], res.data["hull_heave_acc"] + x * res.data["hull_pitch_acc"], atol=1e-9)
    # Its repr is the ride in a line, the worst station's figures worked out here from the series.
    text = repr(res)
    fs = res.static_tyre_forces
    dynamic = max(np.sqrt(np.mean((res.data[f"tyre_force_{i}"] - fs[i]) ** 2)) / fs[i] for i in range(6))
    travel = [res.data[f"wheel_travel_{i}"] for i in range(6)]
    assert f"dynamic tyre load r.m.s. {dynamic:.3g} of static" in text
    assert f"travel {min(w.min() for w in travel) * 1e3:.1f} to {max(w.max() for w in travel) * 1e3:.1f} mm" in text
    assert text.startswith("<RideResult bmr-pitch (unit) on bump") and f"{len(res)} samples" in text and len(text) < 500


def test_a_bump_taken_too_fast_lifts_the_wheel_and_lands_it():
    with pytest.warns(hg.ValidityWarning):  # the paper model's rebound chamber cavitates on the landing
        res = hg.ride("bmr-quarter", "bump:0.15m:0.6m:3m", "40 km/h", "30 m")
    m = res.measures
    assert m["lift_off_share_max"] > 0
    # the share of samples off the ground, read from the core's own contact flag
    assert m["stations"][0]["lift_off_share"] == pytest.approx(float(np.mean(res.data["contact_0"] == 0.0)), abs=1.5 / len(res))
    assert res.data["tyre_force_0"][-1] > 0  # landed
    for name in ("hull_heave", "wheel_0", "tyre_force_0", "unit_force_0", "seat_acc"):
        assert np.all(np.isfinite(res.data[name]))


def test_the_pitch_plane_ridden_with_rodas3_is_the_rodas4_ride():
    # Two integrators of different order and stages (RODAS3: 4 stages, order 3; RODAS4: 6, order 4)
    # on the same six-station ride, each at a tight tolerance: the same solution, independently reached.
    road = hg.road.ISO8608("D", seed=3)
    runs = {m: hg.ride("bmr-pitch", road, "30 km/h", "40 m", solver={"method": m, "rtol": 1e-7, "atol": 1e-9},
                       columns=["seat_acc", "wheel_travel"]) for m in ("rodas3", "rodas4")}
    a, b = (runs[m].data for m in ("rodas3", "rodas4"))
    scale = np.std(b["seat_acc"])
    assert np.max(np.abs(a["seat_acc"] - b["seat_acc"])) < 1e-3 * scale
    assert np.max(np.abs(a["wheel_travel_5"] - b["wheel_travel_5"])) < 1e-6
    # Each ran its own method: RODAS3 evaluates two new right-hand sides a step (and the Jacobian's), RODAS4 five.
    per_try = {m: r.meta["stats"]["rhs_evals"] / (r.meta["stats"]["accepted_steps"] + r.meta["stats"]["rejected_steps"]) for m, r in runs.items()}
    assert per_try["rodas3"] < 3.5 < 5.0 < per_try["rodas4"], per_try
