"""Bad input gets a clear exception naming the item; instability is reported with its time, never as NaN."""

import copy
import math
import tomllib

import numpy as np
import pytest

from wind_grid_envs.sim import (
    BusFault,
    CaseError,
    EventError,
    LineTrip,
    Simulation,
    SimulationError,
    build_system,
    load_case,
)
from wind_grid_envs.sim.case import CASES_DIR, parse_case


@pytest.fixture(scope="module")
def raw_book():
    return tomllib.loads((CASES_DIR / "kundur_book.toml").read_text())


def _col(raw, table, name):
    return raw[table]["columns"].index(name)


def test_missing_parameter_is_named(raw_book):
    raw = copy.deepcopy(raw_book)
    i = _col(raw, "genrou", "xd")
    raw["genrou"]["columns"].pop(i)
    for row in raw["genrou"]["rows"]:
        row.pop(i)
    with pytest.raises(CaseError, match=r"\[genrou\].*missing required column.*'xd'"):
        parse_case(raw)


def test_negative_parameter_is_named(raw_book):
    raw = copy.deepcopy(raw_book)
    raw["genrou"]["rows"][2][_col(raw, "genrou", "Td10")] = -8.0
    with pytest.raises(CaseError, match=r"\[genrou\] row 2 column 'Td10': must be > 0"):
        parse_case(raw)


def test_non_numeric_parameter_is_named(raw_book):
    raw = copy.deepcopy(raw_book)
    raw["tgov1"]["rows"][0][_col(raw, "tgov1", "R")] = "fast"
    with pytest.raises(CaseError, match=r"\[tgov1\] row 0 column 'R': expected a number, got 'fast'"):
        parse_case(raw)


def test_non_finite_parameter_is_refused(raw_book):
    raw = copy.deepcopy(raw_book)
    raw["line"]["rows"][0][_col(raw, "line", "x_pu")] = math.nan
    with pytest.raises(CaseError, match=r"\[line\] row 0 column 'x_pu'"):
        parse_case(raw)


def test_unit_missing_for_a_column_is_refused(raw_book):
    raw = copy.deepcopy(raw_book)
    del raw["genrou"]["units"]["xd"]
    with pytest.raises(CaseError, match=r"column 'xd' has no unit"):
        parse_case(raw)


def test_unknown_bus_in_a_line_is_named(raw_book):
    raw = copy.deepcopy(raw_book)
    raw["line"]["rows"][3][_col(raw, "line", "to_bus")] = 42
    with pytest.raises(CaseError, match=r"\[line\] row 3 \(L7-8b\): to_bus 42 is not a bus"):
        parse_case(raw)


def test_duplicate_ids_and_islands_are_refused(raw_book):
    raw = copy.deepcopy(raw_book)
    raw["line"]["rows"][1][0] = raw["line"]["rows"][0][0]
    with pytest.raises(CaseError, match=r"duplicate id"):
        parse_case(raw)
    raw = copy.deepcopy(raw_book)
    raw["line"]["rows"] = [r for r in raw["line"]["rows"] if r[0] not in ("L7-8a", "L7-8b")]
    with pytest.raises(CaseError, match=r"not connected to the slack bus"):
        parse_case(raw)


def test_inconsistent_machine_reactances_are_refused(raw_book):
    raw = copy.deepcopy(raw_book)
    raw["genrou"]["rows"][0][_col(raw, "genrou", "xd1")] = 2.5  # x'd above xd
    with pytest.raises(CaseError, match=r"genrou 1: needs xd2 < xd1 < xd and xl < xd1"):
        build_system(parse_case(raw))


def test_unknown_case_and_variant_are_named():
    with pytest.raises(CaseError, match="unknown case 'nope'"):
        load_case("nope")
    with pytest.raises(CaseError, match="unknown variant 'nope'"):
        load_case("kundur_book", variant="nope")


def test_fault_on_a_bus_that_does_not_exist_is_named(andes_system):
    with pytest.raises(EventError, match="fault on bus 99, which does not exist"):
        Simulation(andes_system, events=[BusFault(99, 1.0, 1.1)])
    with pytest.raises(EventError, match="line 'Line_99'"):
        Simulation(andes_system, events=[LineTrip("Line_99", 1.0)])


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"t_on_s": math.nan}, "t_on_s"),
        ({"t_off_s": 0.5}, "must be after"),
        ({"r": -1.0}, "non-negative"),
        ({"r": 0.0, "x": 0.0}, "non-zero"),
        ({"unit": "kohm"}, "unit"),
    ],
)
def test_bad_fault_parameters_are_named(kwargs, match):
    args = {"bus": 8, "t_on_s": 1.0, "t_off_s": 1.1, "r": 0.0, "x": 1e-4, "unit": "pu"}
    args.update(kwargs)
    with pytest.raises(EventError, match=match):
        BusFault(**args)


def test_bad_step_and_end_time_are_refused(andes_system):
    with pytest.raises(SimulationError, match="step h"):
        Simulation(andes_system, h=0.0)
    with pytest.raises(SimulationError, match="step h"):
        Simulation(andes_system, h=math.inf)
    sim = Simulation(andes_system)
    with pytest.raises(SimulationError, match="t_end"):
        sim.advance(math.nan)


def test_loss_of_synchronism_is_reported_with_its_time_not_as_nan(andes_system):
    sim = Simulation(andes_system, events=[BusFault(5, 1.0, 1.5)])
    cols = sim.run(10.0).columns()
    assert not sim.stable[0]
    assert "loss of synchronism" in sim.status_text() and "at t = 1.6" in sim.status_text()
    assert 1.5 < sim.t_fail[0] < 2.0
    assert cols["t"][-1] <= sim.t_fail[0]
    for name, values in cols.items():
        assert np.all(np.isfinite(values)), name
