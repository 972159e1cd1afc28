"""The Scenario II study behind ``two_area_wind_s2``'s dispatch and the numbers in its notes.

    OMP_NUM_THREADS=1 python benchmarks/studies/scenario2_study.py [--dispatch-mw 265,270,280,290,295,296,297,300]

1. Transfer sweep on the per-unit reading (the default case): G1 = G2 = P, the slack G3 balancing. Each row: the
   tie transfer P12 at the power-flow solution, G3's loading, the lowest load-bus voltage, the STATCOM's reactive
   output, the PI-only inter-area mode (eigenvalues) and the critical clearing times of the three-phase 0.01 ohm
   fault at B8 (the scenario's) and at B9 (Scenario I's location).
2. The transfer limits: the largest dispatch with an equilibrium (every device within its steady-state limits;
   :func:`~wind_grid_envs.sim.studies.stability.transfer_limit`), the nose of the P-V curve with the STATCOM's rating
   lifted (continuation from the previous solution), and the margin of the case's dispatch to both.
3. Scenario I, Scenario II and its ``ohmic`` variant side by side: the inter-area mode from the eigenvalues and from
   the matrix-pencil fit of the PI-only scenario's P12 (the test protocol: 15 s after clearing, from 0.3 s after
   it), and the critical clearing times at B8 and B9 (bisection to 1 ms). Takes about a minute on one core.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from wind_grid_envs.analysis import dominant_mode, settling_time
from wind_grid_envs.sim import Simulation, build_system, load_case
from wind_grid_envs.sim.models.converter_tables import device_tables
from wind_grid_envs.sim.network.network import bus_positions
from wind_grid_envs.sim.network.powerflow import PowerFlowError
from wind_grid_envs.sim.studies.modal import modal_analysis
from wind_grid_envs.sim.studies.stability import critical_clearing_time, tie_power_pu, transfer_limit, with_dispatch
from wind_grid_envs.sim.system import _device_power_flow  # the power flow build_system runs, devices included

AREA1_UNITS = (1, 2)
LOAD_BUSES = (7, 9)


def unit_mva(system) -> float:
    return float(system.case["genrou"]["sn_mva"][0])


def inter_area_mode(system):
    """(eigenvalue, f Hz, zeta) of the G1-G3 inter-area mode at the operating point."""
    m = modal_analysis(system)
    i = m.inter_area(1, 3)
    return complex(m.eigenvalues[i]), float(m.freq_hz[i]), float(m.damping_ratio[i])


def pi_only_p12_mode(system, tail_s: float = 15.0):
    """Dominant mode of P12 in the PI-only scenario run (the protocol of tests/test_wind_systems.py)."""
    ev = system.scenario_events
    sim = Simulation(system, events=ev)
    sim.reset(max(0.0, ev[0].t_on_s - 1.0))
    cols = sim.run(ev[0].t_off_s + tail_s, record_dt=0.02).columns()
    t, p12 = cols["t"], cols["P_tie_area1to2_total"]
    sel = t >= ev[0].t_off_s + 0.3
    return dominant_mode(t[sel], p12[sel]), settling_time(t, p12, 0.05, ev[0].t_off_s), bool(sim.stable[0])


def cct_ms(system, bus: int, hi_s: float = 3.0, tol_s: float = 1e-3) -> tuple[float, float]:
    """Critical clearing time (bracket, ms) of the case's scenario fault moved to ``bus``."""
    fault = dataclasses.replace(system.scenario_events[0], bus=bus)
    lo, hi = critical_clearing_time(system, fault, 0.01, hi_s, tol_s=tol_s)
    return lo * 1e3, hi * 1e3


def pv_nose_mw(case_name: str, p_from_pu: float, step_pu: float = 0.002) -> tuple[float, float]:
    """Nose of the transfer P-V curve with the STATCOM rating lifted: the last (dispatch, P12 MW) that the power
    flow solves when G1 = G2 rise in ``step_pu`` steps, each Newton solution started from the previous one."""
    base = load_case(case_name)
    for sets in base.param_sets.get("statcom_types", {}).values():
        sets.values["imax_pu"] = 100.0
    last = (float("nan"), float("nan"))
    warm = None
    p = p_from_pu
    while p < p_from_pu + 1.0:
        c = with_dispatch(base, AREA1_UNITS, p)
        if warm is not None:
            c["bus"].columns["v0_pu"][:] = np.abs(warm)
            c["bus"].columns["a0_rad"][:] = np.angle(warm)
        farms, stats, dp, sp = device_tables(c)
        try:
            pf, _, _ = _device_power_flow(c, bus_positions(c), farms, stats, dp, sp)
        except PowerFlowError:
            return last
        warm = pf.v
        last = (p, tie_power_pu(c, pf) * c.base_mva)
        p += step_pu
    return last


def operating_point(system) -> dict:
    base = system.case.base_mva
    pf = system.pf
    g3 = pf.s_gen[system.bus_pos[3]] * base
    st = pf.s_gen[system.stat_bus[0]].imag * base if len(system.stat_bus) else float("nan")
    vload = min(pf.vm[system.bus_pos[b]] for b in LOAD_BUSES)
    return {"tie_mw": tie_power_pu(system.case, system.pf) * base, "g3_mva": g3, "g3_pu": g3.real / unit_mva(system),
            "v_load_min": vload, "v8": pf.vm[system.bus_pos[8]], "q_statcom_mvar": st}  # fmt: skip


def sweep(dispatch_mw) -> None:
    print("1. Transfer sweep, two_area_wind_s2 (per-unit reading): G1 = G2 = P, G3 the slack")
    print("   P | P12 | G3 (pu of 400 MVA) | min V at loads | V8 | STATCOM Q | inter-area mode | CCT B8 | CCT B9")
    case = load_case("two_area_wind_s2")
    for p_mw in dispatch_mw:
        try:
            s = build_system(with_dispatch(case, AREA1_UNITS, p_mw / case.base_mva))
        except Exception as exc:  # noqa: BLE001 - the row reports why there is no equilibrium
            print(f"   {p_mw:6.1f} MW | no equilibrium: {type(exc).__name__}: {str(exc)[:90]}")
            continue
        op = operating_point(s)
        lam, f, z = inter_area_mode(s)
        b8, b9 = cct_ms(s, 8), cct_ms(s, 9)
        cols = [
            f"{p_mw:6.1f} MW",
            f"{op['tie_mw']:6.1f} MW",
            f"{op['g3_mva'].real:5.1f} MW ({op['g3_pu']:.3f})",
            f"{op['v_load_min']:.3f}",
            f"{op['v8']:.3f}",
            f"{op['q_statcom_mvar']:5.1f} MVAr",
            f"{f:.3f} Hz {z * 100:5.2f} % (sigma {lam.real:.3f} 1/s)",
            f"{b8[0]:.0f} ms",
            f"{b9[0]:.0f} ms",
        ]
        print("   " + " | ".join(cols), flush=True)


def limits() -> None:
    case = load_case("two_area_wind_s2")
    base = case.base_mva
    s = build_system(case)
    p_case = float(case["generator"]["p_pu"][case["generator"].index_of(1)])
    tie = tie_power_pu(s.case, s.pf) * base
    lo, hi, s_lim = transfer_limit(case, AREA1_UNITS, p_case, p_case + 0.3, tol_pu=1e-4)
    tie_lim = tie_power_pu(s_lim.case, s_lim.pf) * base
    p_nose, tie_nose = pv_nose_mw("two_area_wind_s2", p_case)
    print("2. Transfer limits of two_area_wind_s2")
    share = tie / unit_mva(s)
    print(f"   case dispatch: G1 = G2 = {p_case * base:.1f} MW, P12 = {tie:.1f} MW = {share:.3f} pu of a unit")
    print(f"   largest dispatch with an equilibrium: G1 = G2 = {lo * base:.2f} MW, P12 = {tie_lim:.2f} MW "
          f"(margin {100 * (tie_lim / tie - 1):.2f} % of the case's P12)")  # fmt: skip
    print(f"   P-V nose with the STATCOM unlimited: G1 = G2 = {p_nose * base:.1f} MW, P12 = {tie_nose:.1f} MW "
          f"(margin {100 * (tie_nose / tie - 1):.2f} %)")  # fmt: skip
    s1d = 7.0 / 9.0 * unit_mva(s) / base
    try:
        build_system(with_dispatch(case, AREA1_UNITS, s1d))
        print(f"   at Scenario I's dispatch ({s1d * base:.1f} MW): an equilibrium exists")
    except PowerFlowError as exc:
        print(f"   at Scenario I's dispatch ({s1d * base:.1f} MW): {exc}")


def compare() -> None:
    print("3. Scenario I vs Scenario II, PI only")
    print("   case | P12 (pu of a unit) | eigenvalue | f, zeta (eig) | f, zeta (pencil fit of P12) | 5 % settling | "
          "CCT own fault | CCT B9 | CCT B8")  # fmt: skip
    for name, variant in (("two_area_wind_s1", None), ("two_area_wind_s2", None), ("two_area_wind_s2", "ohmic")):
        s = build_system(name, variant=variant)
        lam, f, z = inter_area_mode(s)
        md, ts, ok = pi_only_p12_mode(s)
        own = s.scenario_events[0].bus
        ccts = {9: cct_ms(s, 9), 8: cct_ms(s, 8)}
        cols = [
            name + (f" ({variant})" if variant else ""),
            f"{tie_power_pu(s.case, s.pf) * s.case.base_mva / unit_mva(s):.3f}",
            f"{lam.real:.4f} +/- j{lam.imag:.4f}",
            f"{f:.3f} Hz {z * 100:.2f} %",
            f"{md.freq_hz:.3f} Hz {md.damping_ratio * 100:.2f} % (stable {ok})",
            f"{ts:.2f} s",
            f"B{own} {ccts[own][0]:.1f}-{ccts[own][1]:.1f} ms",
            f"{ccts[9][0]:.1f}-{ccts[9][1]:.1f} ms",
            f"{ccts[8][0]:.1f}-{ccts[8][1]:.1f} ms",
        ]
        print("   " + " | ".join(cols), flush=True)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dispatch-mw", default="265,270,280,290,295,296,297,300,300.4,300.5",
                    help="G1 = G2 set-points of the sweep, MW")  # fmt: skip
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    sweep([float(x) for x in args.dispatch_mw.split(",")])
    limits()
    compare()
    print(f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
