"""Case-file fuzzing (hypothesis): mutated case files (a column removed, a wrong type, a negative or zero value,
a duplicate ID, a disconnected bus, a dangling reference) get a clear error naming the table, or, where the
mutation is still a valid case, build and run with finite states or a reported instability. Never a crash deep in
numba, never a silent NaN."""

from __future__ import annotations

import copy
import math
import re
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wind_grid_envs.sim import CaseError, PowerFlowError, Simulation, build_system
from wind_grid_envs.sim.case import CASES_DIR, PARAM_SETS, parse_case
from wind_grid_envs.sim.models.converter_tables import DeviceInitError
from wind_grid_envs.sim.system import InitError

CASES = ["kundur_book", "kundur_andes", "two_area_wind_s1", "zhangdong"]
DOCUMENTED = (CaseError, PowerFlowError, InitError, DeviceInitError)


def _raw(name: str) -> dict:
    p = CASES_DIR / f"{name}.toml"
    raw = tomllib.loads(p.read_text())
    for inc in raw.get("case", {}).get("include", []):
        for key, val in tomllib.loads((p.parent / inc).read_text()).items():
            raw.setdefault(key, {}).update(val)
    return raw


RAW = {n: _raw(n) for n in CASES}


def _with_pod(name: str) -> dict:
    """The case with its ``pod`` variant's POD table as a top-level table (so mutations reach it)."""
    raw = copy.deepcopy(RAW[name])
    raw["pod_leadlag"] = raw["variants"]["pod"]["add"]["pod_leadlag"]
    return raw


POD_RAW = {n: _with_pod(n) for n in ("two_area_wind_s1", "zhangdong")}


def _tables(raw):
    return [k for k, v in raw.items() if isinstance(v, dict) and "rows" in v and "columns" in v and v["rows"]]


@st.composite
def mutation(draw, raws=None, table=None):
    """A mutated case: of one of ``raws`` (default: CASES), in ``table`` (default: any of its tables)."""
    name = draw(st.sampled_from(CASES if raws is None else list(raws)))
    raw = copy.deepcopy((RAW if raws is None else raws)[name])
    if table is None:
        table = draw(st.sampled_from(_tables(raw)))
    tb = raw[table]
    kind = draw(st.sampled_from(["drop_column", "wrong_type", "negate", "zero", "nan", "duplicate_id",
                                 "disconnect_bus", "dangling_bus", "short_row"]))  # fmt: skip
    col = draw(st.integers(0, len(tb["columns"]) - 1))
    row = draw(st.integers(0, len(tb["rows"]) - 1))
    cname = tb["columns"][col]
    if kind == "drop_column":
        tb["columns"].pop(col)
        for r in tb["rows"]:
            r.pop(col)
    elif kind == "wrong_type":
        tb["rows"][row][col] = draw(st.sampled_from(["fast", [1, 2], {"a": 1}, True]))
    elif kind in ("negate", "zero", "nan"):
        v = tb["rows"][row][col]
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            tb["rows"][row][col] = {"negate": -abs(v) - 1.0, "zero": 0.0, "nan": math.nan}[kind]
    elif kind == "duplicate_id":
        tb["rows"].append(list(tb["rows"][row]))
    elif kind == "short_row":
        tb["rows"][row] = tb["rows"][row][:-1]
    elif kind in ("disconnect_bus", "dangling_bus"):
        bus_ids = [r[raw["bus"]["columns"].index("id")] for r in raw["bus"]["rows"]]
        b = draw(st.sampled_from(bus_ids))
        for t in ("line", "transformer"):
            if t not in raw:
                continue
            cols = raw[t]["columns"]
            ends = [cols.index(c) for c in ("bus1", "bus2", "from_bus", "to_bus", "f", "t") if c in cols]
            if kind == "disconnect_bus":
                raw[t]["rows"] = [r for r in raw[t]["rows"] if all(r[i] != b for i in ends)]
            elif ends and raw[t]["rows"]:
                raw[t]["rows"][0][ends[0]] = 9999  # a bus that does not exist
    return name, table, cname, kind, raw


@settings(max_examples=160, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])  # fmt: skip
@given(m=mutation())
def test_a_mutated_case_file_fails_clearly_or_runs_cleanly(m):
    _fails_clearly_or_runs_cleanly(m)


def _fails_clearly_or_runs_cleanly(m):
    name, table, cname, kind, raw = m
    try:
        case = parse_case(raw)
        system = build_system(case)
    except DOCUMENTED as exc:
        msg = str(exc)
        assert msg, (kind, table, cname)
        # the message names a table ([name]), a column, a bus or the failing stage: never a bare numba error
        assert re.search(r"\[\w+\]|column|bus|row|power flow|initiali|case", msg, re.I), msg
        return
    sim = Simulation(system, events=system.scenario_events)
    sim.advance(0.2)
    assert np.all(np.isfinite(sim.x)) or not sim.stable[0], (kind, table, cname, sim.status_text())


@settings(max_examples=40, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])  # fmt: skip
@given(m=mutation(POD_RAW, "pod_leadlag"))
def test_a_mutated_pod_table_fails_clearly_or_runs_cleanly(m):
    """The POD table of the pod variants (S1: p_tie onto the STATCOM; Zhangdong: v_bus and p_farm onto the farm)."""
    _fails_clearly_or_runs_cleanly(m)


def test_each_kind_of_mutation_is_refused_with_the_item_named():
    raw = copy.deepcopy(RAW["kundur_book"])
    raw["line"]["rows"].append(list(raw["line"]["rows"][0]))
    with pytest.raises(CaseError, match=r"\[line\].*duplicate"):
        parse_case(raw)
    raw = copy.deepcopy(RAW["kundur_book"])
    i = raw["line"]["columns"].index("x_pu")
    raw["line"]["rows"][0][i] = "0.1"
    with pytest.raises(CaseError, match=r"\[line\] row 0 column 'x_pu'"):
        parse_case(raw)
    for col in ("r_pu", "x_pu"):  # a zero impedance (a negative one is a series capacitor, accepted)
        raw["line"]["rows"][0][raw["line"]["columns"].index(col)] = 0.0
    with pytest.raises(CaseError, match=r"\[line\] row 0 \(.*\): zero impedance"):
        parse_case(raw)
    raw = copy.deepcopy(RAW["kundur_book"])
    raw["bus"]["rows"].append([99] + list(raw["bus"]["rows"][0][1:]))
    with pytest.raises(CaseError, match=r"(?i)bus.*99|99.*connect"):
        parse_case(raw)
    assert set(PARAM_SETS) >= {"dfig_types"}
