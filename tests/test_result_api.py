"""The result as the SciPy stack expects it: items, dir(), repr, attrs, xarray,
Parquet and CSV round-trips with their metadata."""

import numpy as np
import pandas as pd
import pytest

import hydrogas as hg
from hydrogas.columns import TABLE


@pytest.fixture(scope="module")
def res(bmr):
    unit = bmr.with_overrides({"gas.pressure": "12 MPa"})
    return hg.simulate(unit, hg.Sine(2.0, 0.025), cycles=2, points_per_cycle=60)


@pytest.fixture(scope="module")
def invalid(bmr):
    return hg.simulate(bmr, hg.Sine(5.0, 0.05), cycles=2, points_per_cycle=60)


def test_traces_are_items_attributes_and_arrays(res):
    assert res["force"] is res.force
    assert isinstance(np.asarray(res["force"]), np.ndarray) and np.asarray(res["force"]).shape == (121,)
    assert "force" in res and "gas_temperature" not in res
    assert res.keys()[:4] == ("time", "displacement", "velocity", "force")
    with pytest.raises(KeyError, match="not a trace"):
        res["forse"]
    with pytest.raises(AttributeError):
        res.gas_temperature


def test_dir_lists_the_traces_it_has(res, bmr):
    names = dir(res)
    for trace in hg.COLUMNS + ("v_float", "flow", "power_loss"):
        assert trace in names
    assert "gas_temperature" not in names
    real = hg.simulate(bmr.with_overrides({"gas.model": "real"}), hg.Sine(1.0, 0.01), cycles=1, points_per_cycle=20)
    assert "gas_temperature" in dir(real) and real["gas_temperature"].min() > 200


def test_repr_names_unit_overrides_motion_validity_and_peaks(res, invalid):
    text = repr(res)
    p = res.last_cycle().peaks()
    assert text.startswith("<SimulationResult BMR unit (gas.pressure=12 MPa), sine 2 Hz / 25 mm")
    assert "valid" in text and "INVALID" not in text
    assert f"{p['peak_force_rebound'] / 1e3:.3f}" in text and f"{p['peak_damping_force_compression'] / 1e3:.3f}" in text
    assert len(text) < 400 and "\n" not in text
    bad = repr(invalid)
    assert "INVALID" in bad and "p1" in bad
    html = res._repr_html_()
    assert "<table>" in html and "gas.pressure=12 MPa" in html and f"{p['peak_force_compression'] / 1e3:.3f}" in html


def test_to_pandas_carries_units_and_metadata(res):
    df = res.to_pandas(extra=True)
    assert df.attrs["units"] == {name: TABLE[name][0] for name in df.columns}
    assert df.attrs["units"]["force"] == "N" and df.attrs["units"]["flow"] == "m^3/s"
    assert df.attrs["overrides"] == {"gas.pressure": "12 MPa"} and df.attrs["valid"] is True
    assert df.attrs["solver"]["rtol"] == hg.SolverSettings().rtol
    assert df.attrs["hydrogas_version"] == hg.__version__


def test_to_xarray_has_time_as_dimension_and_units(res, tmp_path):
    ds = res.to_xarray()
    assert ds.sizes == {"time": 121}
    np.testing.assert_array_equal(ds["time"].values, res.time)
    np.testing.assert_array_equal(ds["force"].values, res.force)
    assert ds["force"].dims == ("time",) and ds["force"].attrs["units"] == "N"
    assert ds["time"].attrs["units"] == "s" and ds["p1"].attrs["units"] == "Pa"
    assert ds.attrs["unit"] == "BMR" and ds.attrs["valid"] == 1
    # The attributes are netCDF-safe: the Dataset writes and reads back.
    import xarray as xr

    path = tmp_path / "run.nc"
    ds.to_netcdf(path, engine="scipy")
    back = xr.open_dataset(path, engine="scipy")
    np.testing.assert_array_equal(back["damping_force"].values, res.damping_force)
    assert back["force"].attrs["units"] == "N"
    back.close()


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_files_round_trip_with_their_metadata(res, tmp_path, suffix):
    path = tmp_path / f"run{suffix}"
    res.write(path)
    back = hg.load_table(path)
    assert list(back.columns) == list(hg.COLUMNS)
    for name in hg.COLUMNS:
        np.testing.assert_allclose(back[name].to_numpy(), res[name], rtol=1e-9, atol=1e-12 * np.abs(res[name]).max())
    meta = res.metadata()
    for key in ("unit", "model", "gas_model", "overrides", "solver", "valid", "invalid_reason", "hydrogas_version", "excitation"):
        assert back.attrs[key] == meta[key], key
    assert back.attrs["units"]["force"] == "N"


def test_pandas_reads_the_files_on_its_own(res, tmp_path):
    res.to_csv(tmp_path / "run.csv")
    plain = pd.read_csv(tmp_path / "run.csv", comment="#")
    assert tuple(plain.columns) == hg.COLUMNS and len(plain) == len(res)
    res.to_parquet(tmp_path / "run.parquet")
    df = pd.read_parquet(tmp_path / "run.parquet")
    assert df.attrs["units"]["p_gas"] == "Pa" and df.attrs["overrides"] == {"gas.pressure": "12 MPa"}
    import pyarrow.parquet as pq

    schema = pq.read_schema(tmp_path / "run.parquet")
    assert schema.field("force").metadata[b"unit"] == b"N"


def test_an_invalid_run_says_so_in_its_files(invalid, tmp_path):
    invalid.to_csv(tmp_path / "bad.csv")
    head = (tmp_path / "bad.csv").read_text().splitlines()
    assert "# valid: false" in head
    back = hg.load_table(tmp_path / "bad.csv")
    assert back.attrs["valid"] is False and "p1" in back.attrs["invalid_reason"]
    assert back.attrs["invalid"]["time"] == pytest.approx(invalid.invalid["time"])


def test_an_unknown_suffix_is_refused(res, tmp_path):
    with pytest.raises(hg.HydrogasError, match=r"\.xlsx is not a format"):
        res.write(tmp_path / "x.xlsx")
    assert not (tmp_path / "x.xlsx").exists()


def test_a_tabulated_run_has_the_same_api(bmr):
    t = np.linspace(0, 1, 201)
    run = hg.simulate(bmr, hg.Tabulated(t, 0.01 * np.sin(2 * np.pi * t), name="rec"))
    assert "whole run" in repr(run) and "rec" in repr(run)
    assert run.to_pandas().attrs["excitation"]["kind"] == "tabulated"
    assert run.to_xarray().sizes["time"] == 201


def test_the_rig_csv_reader_reads_the_projects_own_csv(res, tmp_path):
    res.to_csv(tmp_path / "run.csv")
    record = hg.read_table(tmp_path / "run.csv")
    np.testing.assert_allclose(record.force, res.force, rtol=1e-9)
    np.testing.assert_allclose(record.displacement, res.displacement, rtol=1e-9, atol=1e-15)


def test_special_outputs_take_csv():
    from hydrogas.tables import output_format

    # Standard output and devices are written through by hydrogas.files; they take CSV.
    assert output_format("-") == "csv" and output_format("/dev/null") == "csv"
    assert output_format("a.PARQUET") == "parquet"
