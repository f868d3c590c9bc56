"""The ride API's bad input: each one `HydrogasError` naming the argument, before any work
(the command line's are in tests/corpus/ride.toml)."""

import math
import re
import time

import numpy as np
import pytest

import hydrogas as hg
from hydrogas.errors import HydrogasError

RUN = ("bmr-quarter", "sine:20mm:4m", "20 km/h", "100 m")  # 18 s of ride


@pytest.mark.parametrize("settle, words", [(-2, "settle: must be zero or positive"), (math.nan, "settle: must be a finite number"),
                                           ("3 kg", "settle"), (18.0, "settle: 18 s leaves nothing of a 18 s run")])
def test_a_settle_that_is_not_a_time_inside_the_run(settle, words):
    with pytest.raises(HydrogasError, match=words):
        hg.ride(*RUN, settle=settle)


def test_settle_and_sample_rate_take_units_and_a_settle_leaves_its_seconds_out():
    a = hg.ride(*RUN, settle="2 s", sample_rate="400 Hz")
    b = hg.ride(*RUN, settle=2.0, sample_rate=400)
    assert a.settle == 2.0 and a.sample_rate == 400.0
    assert a.measures["seat_weighted_rms"] == b.measures["seat_weighted_rms"]
    # The same ride measured whole differs: the settle really leaves the start out.
    assert hg.ride(*RUN, sample_rate=400).measures["seat_weighted_rms"] != a.measures["seat_weighted_rms"]


def test_a_sample_rate_below_the_weightings_band_is_warned_of():
    with pytest.warns(UserWarning, match="below twice ISO 2631-1's 80 Hz band"):
        hg.ride(*RUN, sample_rate=50)


def test_a_batch_job_of_the_wrong_shape_is_named_before_any_ride():
    with pytest.raises(HydrogasError, match=r"jobs\[1\]: expected \(road, speed, distance\)"):
        hg.ride_batch("bmr-quarter", [RUN[1:], ("sine:20mm:4m", "20 km/h")])


def test_overrides_must_be_a_mapping():
    with pytest.raises(HydrogasError, match="overrides: expected a mapping"):
        hg.load_vehicle("bmr-quarter", overrides=["hull.mass=5t"])


def test_a_bad_power_limit_is_refused_before_the_batch():
    start = time.process_time()
    with pytest.raises(HydrogasError, match="limit_w: must be a positive number of watts"):
        hg.ride_limit("bmr-pitch", ["C", "D", "E", "F"], None, "1 km", limit_w="6 W")
    assert time.process_time() - start < 5  # 48 rides of 1 km would take far longer


def test_station_takes_a_stations_index_only():
    res = hg.ride("bmr-pitch", "sine:20mm:4m", "20 km/h", "20 m")
    np.testing.assert_array_equal(res.station(5)["wheel_travel"], res.data["wheel_travel_5"])
    for bad in (6, -1, 1.0, None, "1"):
        with pytest.raises(HydrogasError, match="is not a station of bmr-pitch"):
            res.station(bad)


def test_a_rides_files_and_frames_say_what_ran(tmp_path):
    from hydrogas.ride.report import write_ride

    res = hg.ride(hg.load_vehicle("bmr-quarter", overrides={"hull.mass": "6 t"}), "iso8608:D", "30 km/h", "60 m", seed=3,
                  solver={"rtol": 1e-4}, settle="1 s")
    write_ride(res, tmp_path)
    summary = hg.load_table(tmp_path / "summary.csv")
    series = hg.load_table(tmp_path / "series.parquet")
    for attrs in (summary.attrs, series.attrs, res.to_pandas().attrs):
        assert attrs["overrides"] == {"hull.mass": "6 t"} and attrs["vehicle"] == "bmr-quarter" and attrs["road_seed"] == 3
        assert attrs["solver"] == {"method": "RODAS4", "rtol": 1e-4, "atol": 1e-6, "step_budget": 5_000_000}
        assert attrs["settle"] == 1.0 and attrs["sample_rate"] == 200.0 and attrs["station_units"][0]["model"] == "paper"
    assert series.attrs["units"]["wheel_travel_0"] == "m" and series.attrs["units"]["seat_acc"] == "m/s^2"
    assert summary["seat_weighted_rms"].iloc[0] == pytest.approx(res.measures["seat_weighted_rms"], rel=1e-9)


def test_ride_limits_table_keeps_its_columns_when_every_ride_fails():
    limit = hg.ride_limit("bmr-quarter", ["H"], ["20 km/h", "30 km/h"], "200 m")  # the paper model's chamber drains
    assert limit.table["absorbed_power"].isna().all() and limit.table["invalid_reason"].str.contains("solver stopped").all()
    full = hg.ride_limit("bmr-quarter", ["C"], ["10 km/h", "20 km/h"], "100 m")
    assert list(limit.table.columns) == list(full.table.columns)
    assert limit.table.attrs["classes"] == ["H"] and full.table.attrs["vehicle"] == "bmr-quarter"


def test_a_wheel_that_rings_past_the_samples_nyquist_is_warned_of_before_the_ride():
    import warnings

    from hydrogas.ride.run import Job

    stiff = hg.load_vehicle("bmr-quarter", overrides={"station[*].tyre_stiffness": "1e15 N/m"})
    ring = math.sqrt(1e15 / stiff.spec["stations"][0]["wheel_mass"]) / (2 * math.pi)
    with pytest.warns(UserWarning, match=re.escape(f"rings at {ring:.4g} Hz or more, above the 100 Hz that 200 Hz samples show")):
        Job(stiff, "iso8608:D", "30 km/h", "100 m")
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        for name in ("bmr-quarter", "bmr-pitch"):  # their wheels ring near 10 Hz
            Job(hg.load_vehicle(name), "iso8608:D", "30 km/h", "100 m")
