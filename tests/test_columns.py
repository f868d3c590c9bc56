"""One set of column names everywhere: every table's names are in hydrogas.columns,
the same quantity has the same name in each, and the README's table is the module's."""

import re
from pathlib import Path

import numpy as np
import pytest

import hydrogas as hg
from hydrogas.columns import TABLE, unit_of

README = Path(__file__).resolve().parents[1] / "README.md"
UNIT_SUFFIX = re.compile(r"_(hz|m|m_s|n|n_m|n_s_m|j|pa|s|deg|w|k)$")


@pytest.fixture(scope="module")
def plan(bmr):
    return hg.run_test_plan(bmr, hg.TestPlan.from_roads(["36 km/h"], ["4 m"], ["20 mm"], cycles=2, points_per_cycle=120))


@pytest.fixture(scope="module")
def comparison(bmr, tmp_path_factory):
    run = hg.simulate(bmr, hg.Sine(2.0, 0.02), cycles=3, points_per_cycle=120)
    path = tmp_path_factory.mktemp("rig") / "r.dat"
    hg.write_mts793(path, run.time, run.displacement, run.force)
    return hg.compare(bmr, hg.read_mts793(path))


def _all_names(plan, comparison, bmr):
    from hydrogas import gas_spring

    res = plan.results[0]
    return {
        "summary": list(plan.summary.columns),
        "cycles()": list(plan.cycles().columns),
        "peaks()": list(res.peaks()),
        "cycle_metrics": list(hg.cycle_metrics(res.time, res.displacement, res.velocity, res.force, res.damping_force, 2.0, 0.02)),
        "compare": list(comparison.metrics),
        "to_pandas(extra=True)": list(res.to_pandas(extra=True).columns),
        "gas_spring.response": list(gas_spring.response(bmr, [1.0], "1.5 s").columns),
    }


def test_every_table_uses_the_names_of_the_one_table(plan, comparison, bmr):
    for where, names in _all_names(plan, comparison, bmr).items():
        unknown = [n for n in names if n not in TABLE]
        assert not unknown, f"{where}: {unknown} not in hydrogas.columns.TABLE"
        suffixed = [n for n in names if UNIT_SUFFIX.search(n)]
        assert not suffixed, f"{where}: unit suffixes {suffixed}"


def test_the_same_quantity_has_the_same_name_and_value_in_every_table(plan):
    res = plan.results[0]
    row = plan.summary.iloc[0]
    peaks = res.last_cycle().peaks()
    # peaks() names are summary columns, with the same values (the summary reads the last cycle).
    for name, value in peaks.items():
        assert row[name] == pytest.approx(value, rel=1e-12)
    cycles = plan.cycles()
    assert cycles["frequency"].iloc[0] == row["frequency"] == pytest.approx(10 / 4)
    assert cycles["amplitude"].iloc[0] == row["amplitude"] == pytest.approx(0.02)
    assert row["speed"] == pytest.approx(10.0) and row["wavelength"] == pytest.approx(4.0)
    # A peak from the traces themselves, independent of the metrics code.
    assert row["peak_force_rebound"] == pytest.approx(np.max(res.last_cycle().force))


def test_units_are_si_and_stated_once():
    assert unit_of("frequency") == "Hz" and unit_of("peak_force_rebound") == "N"
    assert unit_of("energy_per_cycle") == "J" and unit_of("equivalent_damping") == "N s/m"
    assert hg.simulation.UNITS["force"] == "N" and hg.simulation.UNITS["gas_temperature"] == "K"
    with pytest.raises(KeyError, match="frequency_hz"):
        unit_of("frequency_hz")


def test_the_readme_lists_the_table():
    text = README.read_text(encoding="utf-8")
    rows = dict(re.findall(r"^\| `([a-z0-9_]+)` \| ([^|]*) \|", text, flags=re.M))
    for name, (unit, _) in TABLE.items():
        assert name in rows, f"README: no row for {name}"
        assert rows[name].strip() == (unit or "-"), f"README: {name} in {rows[name]!r}, the module says {unit!r}"
