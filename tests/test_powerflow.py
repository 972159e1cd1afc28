"""Power flow against ANDES 2.0 (kundur_andes) and PYPOWER (kundur_book)."""

import numpy as np
import pytest
from conftest import pypower_case, read_csv

from wind_grid_envs.sim import PowerFlowError, load_case, solve_power_flow
from wind_grid_envs.sim.case import CASES_DIR, parse_case


def test_kundur_andes_power_flow_matches_andes_to_1e6():
    ref = read_csv("kundur_full_pflow_bus.csv")
    pf = solve_power_flow(load_case("kundur_andes"))
    assert np.max(np.abs(pf.vm - ref["v_pu"])) < 1e-6
    assert np.max(np.abs(pf.va_rad - ref["a_rad"])) < 1e-6
    gen = read_csv("kundur_full_pflow_gen.csv")
    for row in gen:
        k = int(row["bus"]) - 1
        assert abs(pf.s_gen[k].real - row["p_pu_sys"]) < 1e-6
        assert abs(pf.s_gen[k].imag - row["q_pu_sys"]) < 1e-6


@pytest.mark.parametrize("name", ["kundur_book", "kundur_andes"])
def test_power_flow_matches_pypower_on_the_same_data(name):
    import pypower.api as pypower  # a dev dependency: the cross-check must run, never skip

    case = load_case(name)
    ours = solve_power_flow(case)
    ppopt = pypower.ppoption(VERBOSE=0, OUT_ALL=0, PF_TOL=1e-12)
    res, success = pypower.runpf(pypower_case(case), ppopt)
    assert success
    vm = res["bus"][:, 7]
    va = np.radians(res["bus"][:, 8])
    assert np.max(np.abs(ours.vm - vm)) < 1e-6
    assert np.max(np.abs(ours.va_rad - va)) < 1e-6
    pg = {int(g[0]): complex(g[1], g[2]) / 100 for g in res["gen"]}
    for b, s in pg.items():
        assert abs(ours.s_gen[b - 1] - s) < 1e-6


def test_kundur_book_power_flow_reproduces_example_12_6():
    """Kundur (1994) Example 12.6 reports G1 185, G2 235, G3 176, G4 202 MVAr and angles 20.2/10.5/-6.8/-17.0 deg."""
    pf = solve_power_flow(load_case("kundur_book"))
    q = pf.s_gen[:4].imag * 100
    assert np.allclose(q, [185, 235, 176, 202], atol=1.0)
    assert np.allclose(np.degrees(pf.va_rad[:4]), [20.2, 10.5, -6.8, -17.0], atol=0.1)
    assert abs(pf.s_gen[2].real * 100 - 719) < 1.0


def test_power_flow_that_cannot_converge_raises_power_flow_error():
    import tomllib

    raw = tomllib.loads((CASES_DIR / "kundur_book.toml").read_text())
    for row in raw["load"]["rows"]:
        row[2] *= 8.0  # far beyond the transfer limit
    with pytest.raises(PowerFlowError, match=r"did not converge .*the tolerance is 1e-12 pu and this case's "
                       r"floating-point floor"):  # fmt: skip
        solve_power_flow(parse_case(raw))


def _kundur_book_scaled(k: float):
    """kundur_book with every power and admittance k times larger in pu (the same voltages solve it): its mismatch
    cannot get below the default tolerance (1e-12 pu) in floating point once k is large."""
    import tomllib

    raw = tomllib.loads((CASES_DIR / "kundur_book.toml").read_text())
    for table, cols, f in (("line", ("r_pu", "x_pu"), 1 / k), ("line", ("b_pu",), k),
                           ("transformer", ("r_pu", "x_pu"), 1 / k), ("shunt", ("g_pu", "b_pu"), k),
                           ("load", ("p_pu", "q_pu"), k), ("generator", ("p_pu",), k)):  # fmt: skip
        c = raw[table]["columns"]
        for row in raw[table]["rows"]:
            for name in cols:
                row[c.index(name)] *= f
    return parse_case(raw)


@pytest.mark.parametrize("k", [1e2, 1e4])
def test_a_power_flow_at_its_floating_point_floor_is_converged_not_failed(k):
    """Such a case was reported as "did not converge (largest mismatch 3.6e-12 pu)" at k = 100: a converged flow,
    its mismatch at the rounding floor of its large admittances (powerflow.mismatch_floor)."""
    from wind_grid_envs.sim.network.powerflow import mismatch_floor

    ref = solve_power_flow(load_case("kundur_book"))
    pf = solve_power_flow(_kundur_book_scaled(k))
    assert pf.mismatch > 1e-12 and pf.mismatch <= mismatch_floor(pf.ybus, pf.v)
    assert np.max(np.abs(pf.v - ref.v)) < 1e-12
    assert np.allclose(pf.s_gen / k, ref.s_gen, rtol=0, atol=1e-9)
