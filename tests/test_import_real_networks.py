"""Network data real cases carry: series capacitors (x < 0), negative charging of equivalents, zero-impedance
jumpers, several machines on one bus, stabilisers whose exciter is missing.

The files are fabricated here from MATPOWER's case9 (tests/data/case9.m, BSD) and the 39-bus RAW/DYR pair; PYPOWER
solves the same data for the cross-check.
"""

from __future__ import annotations

import copy
import warnings
from pathlib import Path

import numpy as np
import pytest

from wind_grid_envs.sim import BusFault, CaseError, Simulation, build_system, solve_power_flow
from wind_grid_envs.sim.case import parse_case
from wind_grid_envs.sim.importers import import_case

DATA = Path(__file__).parent / "data"
CASE9, RAW, DYR = DATA / "case9.m", DATA / "ieee39.raw", DATA / "ieee39.dyr"

# case9 with its 8-9 line series compensated (a capacitor of -0.06 pu at a new mid bus 10) and the 9-4 line's
# charging negative (as a network equivalent can have it)
_LINE_89 = "\t8\t9\t0.032\t0.161\t0.306\t250\t250\t250\t0\t0\t1\t-360\t360;"
_LINE_94 = "\t9\t4\t0.01\t0.085\t0.176\t250\t250\t250\t0\t0\t1\t-360\t360;"
_BUS_9 = "\t9\t1\t125\t50\t0\t0\t1\t1\t0\t345\t1\t1.1\t0.9;"


def series_capacitor_case9(tmp_path: Path, capacitor_x: float = -0.06) -> Path:
    text = CASE9.read_text()
    for old in (_LINE_89, _LINE_94, _BUS_9):
        assert old in text, old
    text = text.replace(_BUS_9, _BUS_9 + "\n\t10\t1\t0\t0\t0\t0\t1\t1\t0\t345\t1\t1.1\t0.9;")
    text = text.replace(
        _LINE_89,
        "\t8\t10\t0\t" + f"{capacitor_x:g}" + "\t0\t250\t250\t250\t0\t0\t1\t-360\t360;\n"
        "\t10\t9\t0.032\t0.161\t0.306\t250\t250\t250\t0\t0\t1\t-360\t360;",
    )
    text = text.replace(_LINE_94, _LINE_94.replace("0.176", "-0.02"))
    p = tmp_path / "case9_series_capacitor.m"
    p.write_text(text)
    return p


def _matrix(text: str, name: str) -> np.ndarray:
    block = text.split(f"mpc.{name} = [")[1].split("];")[0]
    return np.array([[float(x) for x in r.strip(" \t;").split()] for r in block.strip().splitlines()])


def _pypower(path: Path):
    import pypower.api as pypower  # a dev dependency: the cross-check must run, never skip

    text = path.read_text()
    ppc = {"version": "2", "baseMVA": 100.0, **{k: _matrix(text, k) for k in ("bus", "gen", "branch")}}
    res, ok = pypower.runpf(ppc, pypower.ppoption(VERBOSE=0, OUT_ALL=0, PF_TOL=1e-13))
    assert ok
    return res


def test_a_series_capacitor_and_negative_charging_solve_as_pypower_and_simulate(tmp_path):
    path = series_capacitor_case9(tmp_path)
    case = import_case(path).case()
    line = case["line"]
    assert -0.06 in list(line["x_pu"]) and -0.02 in list(line["b_pu"])
    pf = solve_power_flow(case)
    res = _pypower(path)
    assert np.max(np.abs(pf.vm - res["bus"][:, 7])) < 1e-9
    assert np.max(np.abs(pf.va_rad - np.radians(res["bus"][:, 8]))) < 1e-9
    sim = Simulation(build_system(case), events=[BusFault(7, 0.5, 0.55, r=0.0, x=1e-3)], h=0.002)
    cols = sim.run(tf=2.0, t_eval=np.arange(0, 2, 0.01)).columns()
    assert sim.stable[0], sim.status_text()
    assert np.max(np.abs(cols["omega_G2"][cols["t"] < 0.5] - 1.0)) < 1e-9  # the steady state holds


def test_a_zero_impedance_branch_is_refused_with_its_file_line(tmp_path):
    path = series_capacitor_case9(tmp_path, capacitor_x=0.0)
    with pytest.raises(CaseError, match=r"zero impedance.*\(that row is case9_series_capacitor\.m line \d+"):
        import_case(path).case()


def _raw_with_a_second_unit_at_bus_30(tmp_path: Path, dyr_extra: list[str] | None = None) -> Path:
    """ieee39 with a second generator at bus 30 (id '2', 200 MW, MBASE 400 MVA), with its own GENROU (H 3 s),
    IEEEX1 and TGOV1."""
    raw = RAW.read_text().splitlines()
    gen30 = next(t for t in raw if t.startswith("30, '1', "))
    twin = gen30.replace("30, '1', 436.086385", "30, '2', 200.0").replace(" 1040.0,", " 400.0,")
    raw.insert(raw.index(gen30) + 1, twin)
    dyr = DYR.read_text().splitlines()
    unit2 = [
        "30 'GENROU' 2 10.2 0.03 1.5 0.04 3.0 0.0 1.0 0.69",
        "    0.31 0.31 0.00792 0.125 0.0 0.0 /",
        next(t for t in dyr if t.startswith("30 'IEEEX1' 1 ")).replace("'IEEEX1' 1 ", "'IEEEX1' 2 "),
        next(t for t in dyr if t.startswith("30 'TGOV1' 1 ")).replace("'TGOV1' 1 ", "'TGOV1' 2 "),
    ]
    (tmp_path / "two30.raw").write_text("\n".join(raw) + "\n")
    (tmp_path / "two30.dyr").write_text("\n".join(dyr + unit2 + (dyr_extra or [])) + "\n")
    return tmp_path / "two30.raw"


def test_several_machines_on_one_bus_each_have_their_own_dynamics_and_columns(tmp_path):
    imp = import_case(_raw_with_a_second_unit_at_bus_30(tmp_path))
    case = imp.case()
    gen = case["generator"]
    at30 = [int(g) for g, b in zip(gen["id"], gen["bus"], strict=True) if b == 30]
    assert len(at30) == 2 and sorted(case["genrou"]["gen"].tolist()).count(at30[1]) == 1
    assert sorted(case["ieeex1"]["machine"].tolist()).count(at30[1]) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # ieee39: xl above xd2, as published
        system = build_system(case)
    pf = system.pf
    b30 = system.bus_pos[30]
    s1, s2 = pf.s_unit[at30[0]], pf.s_unit[at30[1]]
    assert s2.real == pytest.approx(2.0, abs=1e-12) and s1.real == pytest.approx(4.36086385, abs=1e-9)
    assert s1 + s2 == pytest.approx(pf.s_gen[b30], abs=1e-12)
    assert s1.imag == pytest.approx(s2.imag, abs=1e-12)  # equal Q ranges (9999 - -9999): Q shared equally
    sim = Simulation(system, events=[BusFault(16, 0.5, 0.6, r=0.0, x=1e-4)], h=0.002)
    cols = sim.run(tf=2.0, t_eval=np.arange(0, 2, 0.01)).columns()
    assert sim.stable[0], sim.status_text()
    w1, w2 = cols[f"omega_G{at30[0]}"], cols[f"omega_G{at30[1]}"]
    pre = cols["t"] < 0.5
    assert np.max(np.abs(w1[pre] - 1.0)) < 1e-9 and np.max(np.abs(w2[pre] - 1.0)) < 1e-9
    assert np.max(np.abs(w1 - w2)) > 1e-4  # H 4.2 s and 3 s on their own bases: they swing apart


def test_voltage_controllers_on_one_bus_must_share_the_set_point():
    case = copy.deepcopy(import_case(CASE9).raw)
    gen = case["generator"]
    cols = gen["columns"]
    twin = list(gen["rows"][1])
    twin[cols.index("id")] = 99
    twin[cols.index("v_pu")] = 1.05
    gen["rows"].append(twin)
    with pytest.raises(CaseError, match=r"generators 2 and 99\): both control bus 2's voltage"):
        parse_case(case)


def test_a_stabiliser_whose_exciter_is_missing_is_reported_and_skipped(tmp_path):
    pss = "30 'IEEEST' 2 3 0 0.0 0.0 0.0 0.0 0.0 0.0 0.0 0.0 0.0 0.75 1.0 4.2 -2.0 0.1 -0.1 0.0 0.0 /"
    path = _raw_with_a_second_unit_at_bus_30(tmp_path, [pss])
    text = path.with_suffix(".dyr").read_text().splitlines()
    path.with_suffix(".dyr").write_text("\n".join(t for t in text if not t.startswith("30 'IEEEX1' 2 ")) + "\n")
    imp = import_case(path)
    skipped = "\n".join(imp.report.skipped_lines())
    assert "IEEEST of machine" in skipped and "has no exciter" in skipped
    case = imp.case()
    gen = case["generator"]
    second = [int(g) for g, b in zip(gen["id"], gen["bus"], strict=True) if b == 30][1]  # its machine id too
    assert second not in set(case["ieeest"]["machine"].tolist()) and len(case["ieeest"]) == 10  # the file's ten
