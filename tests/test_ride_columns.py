"""``columns=``: a ride keeps only the series asked for, recorded so in the core, with the
same measures; an unknown name is one line naming it, before any work."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import hydrogas as hg
from hydrogas import _core
from hydrogas.columns import RIDE_HULL_SERIES, RIDE_STATION_SERIES

RUN = ("bmr-pitch", "iso8608:D", "30 km/h", "60 m")


@pytest.fixture(scope="module")
def full():
    return hg.ride(*RUN, seed=2)


def test_the_kept_series_are_the_full_run_s_and_the_measures_the_same(full):
    kept = hg.ride(*RUN, seed=2, columns=["seat_acc", "wheel_travel", "p1_3"])
    n = full.n_stations
    assert set(kept.data) == {"time", "seat_acc", "p1_3"} | {f"wheel_travel_{i}" for i in range(n)}
    for name in kept.data:
        np.testing.assert_array_equal(kept.data[name], full.data[name])
    pd.testing.assert_frame_equal(kept.summary, full.summary)
    # Every name the full run holds is a documented series.
    known = set(RIDE_HULL_SERIES) | {f"{c}_{i}" for c in RIDE_STATION_SERIES for i in range(n)}
    assert set(full.data) == known


def test_the_core_records_only_what_it_is_asked_for(full):
    v = full.vehicle
    times = np.arange(0, 2.0, 1 / 200)
    road = hg.road.ISO8608("D", seed=2).to_spec(length=200.0)
    got = _core.ride(v.core, road, 30 / 3.6, times, columns=["seat_acc", "tyre_force_1"])
    assert set(got) - {"meta"} == {"time", "seat_acc", "tyre_force_1"}
    whole = _core.ride(v.core, road, 30 / 3.6, times)
    assert len(set(whole) - {"meta"}) == len(RIDE_HULL_SERIES) + v.n_stations * len(RIDE_STATION_SERIES)
    np.testing.assert_array_equal(got["tyre_force_1"], whole["tyre_force_1"])
    # A sample skips a station none of whose series is kept; the energy still sums every station.
    for keep in (["energy_stored"], ["seat_acc"], ["unit_power_5", "hull_heave"]):
        part = _core.ride(v.core, road, 30 / 3.6, times, columns=keep)
        for name in keep:
            np.testing.assert_array_equal(part[name], whole[name])
    with pytest.raises(hg.ParameterError, match=r"columns.*'tyre_force_9' is not a column"):
        _core.ride(v.core, road, 30 / 3.6, times, columns=["tyre_force_9"])


def test_an_unknown_series_is_one_line_naming_it_before_any_run(monkeypatch):
    def no_run(*args, **kwargs):
        raise AssertionError("the ride ran")

    monkeypatch.setattr(_core, "ride", no_run)
    with pytest.raises(hg.ParameterError) as err:
        hg.ride(*RUN, columns=["seat_accel"])
    text = str(err.value)
    assert "\n" not in text and "'seat_accel' is not a ride series" in text and "did you mean 'seat_acc'" in text
    with pytest.raises(hg.ParameterError, match=r"'wheel_travel_6' is not a ride series"):
        hg.ride(*RUN, columns=["wheel_travel_6"])  # six stations: 0 to 5


def test_a_batch_keeps_the_series_asked_for():
    runs = hg.ride_batch("bmr-quarter", [("iso8608:D", "30 km/h", "40 m"), ("iso8608:E", "20 km/h", "40 m")],
                         columns=["seat_acc"], measures=False)
    for r in runs:
        assert set(r.data) == {"time", "seat_acc"}
    with_measures = hg.ride_batch("bmr-quarter", [("iso8608:D", "30 km/h", "40 m")], columns=["hull_heave"])
    assert set(with_measures[0].data) == {"time", "hull_heave"}
    assert with_measures[0].summary["dynamic_tyre_load_max"].iloc[0] > 0


def test_a_batch_reports_each_ride_as_it_ends_and_rides_the_same():
    jobs = [("iso8608:D", "30 km/h", "40 m"), ("iso8608:E", "20 km/h", "40 m"), ("sine:20mm:4m", "15 km/h", "30 m")]
    calls = []
    told = hg.ride_batch("bmr-quarter", jobs, columns=["seat_acc"], measures=False, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1, 3), (2, 3), (3, 3)]
    quiet = hg.ride_batch("bmr-quarter", jobs, columns=["seat_acc"], measures=False)
    for a, b in zip(told, quiet):
        np.testing.assert_array_equal(a.data["seat_acc"], b.data["seat_acc"])

    def broken(done, total):
        raise RuntimeError("the bar broke")

    again = hg.ride_batch("bmr-quarter", jobs[:1], columns=["seat_acc"], measures=False, progress=broken)
    np.testing.assert_array_equal(again[0].data["seat_acc"], quiet[0].data["seat_acc"])  # a broken bar is not the batch's


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "hydrogas", *args], capture_output=True, text=True)


def test_the_command_line_keeps_the_series_asked_for_and_draws_every_figure(tmp_path):
    out = tmp_path / "ride"
    r = _cli("ride", "--vehicle", "bmr-quarter", "--road", "iso8608:D", "--speed", "30km/h", "--distance", "60m",
             "--columns", "seat_acc,wheel_travel", "--output", str(out))
    assert r.returncode == 0, r.stderr
    assert list(pd.read_parquet(out / "series.parquet").columns) == ["time", "seat_acc", "wheel_travel_0"]
    assert (out / "report.html").exists() and (out / "summary.csv").exists()
    assert len(list(out.glob("*.png"))) >= 4
    bad = tmp_path / "never"
    r = _cli("ride", "--vehicle", "bmr-quarter", "--road", "iso8608:D", "--speed", "30km/h", "--distance", "60m",
             "--columns", "seat_acc,tyre_farce", "--output", str(bad))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "'tyre_farce' is not a ride series (did you mean 'tyre_force'?)" in r.stderr
    assert not bad.exists()
