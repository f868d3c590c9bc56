"""A ride experiment in a sweep: vehicles (docs/vehicle.md) as designs, the ride's measures as rows."""

import warnings

import pytest

import hydrogas as hg

RIDE = """
vehicle = "bmr-quarter"
measures = ["seat_weighted_rms", "absorbed_power"]
[factors]
"hull.mass" = { range = ["4 t", "6 t"], levels = 2 }
{extra}
[design]
kind = "grid"
[experiment]
kind = "ride"
road = "iso8608:D"
speeds = ["20 km/h", "40 km/h"]
distance = "60 m"
seed = 1
"""


def test_every_row_is_the_ride_of_that_vehicle_bit_for_bit(tmp_path):
    sweep = hg.Sweep.from_text(RIDE.replace("{extra}", ""))
    frame = sweep.run(tmp_path / "out").frame
    assert len(frame) == 2 * 2 and (frame["status"] == "ok").all()
    road = hg.road.ISO8608("D", seed=1)
    for d, values in enumerate(sweep.designs.values):
        vehicle = hg.load_vehicle("bmr-quarter", overrides={"hull.mass": values["hull.mass"]})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            direct = hg.ride_batch(vehicle, [(road, "20 km/h", "60 m"), (road, "40 km/h", "60 m")], seed=1)
        rows = frame[frame["design"] == d].reset_index(drop=True)
        for j, res in enumerate(direct):
            m = res.measures
            flat = res.summary.iloc[0]
            assert rows.loc[j, "seat_weighted_rms"] == flat["seat_weighted_rms"]
            assert rows.loc[j, "absorbed_power"] == flat["absorbed_power"]
            assert rows.loc[j, "speed"] == pytest.approx(res.speed, rel=1e-15) and m is not None


def test_a_unit_parameter_of_the_stations_is_a_factor():
    sweep = hg.Sweep.from_text(RIDE.replace("{extra}", '"station_defaults.set.gas.pressure" = { values = ["8 MPa", "12 MPa"] }'))
    exp = sweep.spec.experiment
    for values, overrides in zip(sweep.designs.values, sweep.overrides):
        vehicle = exp.subject(sweep.base, overrides)
        assert vehicle.units[0]["gas.pressure"] == values["station_defaults.set.gas.pressure"]
        assert vehicle.spec["hull"]["mass"] == values["hull.mass"]


@pytest.mark.parametrize("change, says", [
    (('"hull.mass"', '"hull.mas"'), "not a vehicle file's value"),
    (('measures = ["seat_weighted_rms", "absorbed_power"]', 'measures = ["seat_rms"]'), "unknown measure 'seat_rms'"),
    (('vehicle = "bmr-quarter"', 'unit = "bmr"'), "a ride experiment's base is a vehicle"),
    (('["4 t", "6 t"]', '["-4 t", "6 t"]'), "hull.mass"),
])
def test_bad_ride_sweeps_are_one_line_errors(change, says):
    with pytest.raises(hg.ParameterError, match=None) as info:
        hg.Sweep.from_text(RIDE.replace("{extra}", "").replace(*change))
    assert says in str(info.value) and "\n" not in str(info.value)
