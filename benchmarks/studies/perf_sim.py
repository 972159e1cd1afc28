"""Simulator performance, measured side by side in one run and printed as ratios.

Case: kundur_andes with the bus-8 three-phase fault 1.0-1.1 s (rf = 0, xf = 1e-4), 20 s, as
``tests/data/traj_kundur_full_fault8_h0.002.csv``. For each configuration it prints the accuracy against that
ANDES trajectory (max |d omega|, tie power error as % of range) next to the speed, so speed is only compared at
equal or better accuracy.

* wall time per simulated second, one call over 20 s, B = 1 and B = 256 (per system);
* wall time per 20 ms control step (one ``advance`` call per 20 ms, as an RL env steps), B = 1 and B = 256;
* ANDES 2.0 on the same case at h = 2 ms (``TDS.run`` restarted every 20 ms, as ``andes.rl`` does), when the
  optional ``validation`` extra is installed. Otherwise the ANDES figures measured on this machine
  (ANDES 2.0's timing of its reference runs: 771 ms per simulated s and 17.3 ms per 20 ms step at h = 2 ms) are used and
  labelled "quoted".

Usage: ``python benchmarks/studies/perf_sim.py [--repeat 5] [--batch 256] [--andes]`` (``--repeat 1 --batch 8``: a smoke
run of every configuration in a few seconds; its ratios mean little)
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from benchmarks.studies import step_schedule
from wind_grid_envs.sim import BusFault, Simulation, build_system

REF = Path(__file__).resolve().parents[2] / "tests" / "data" / "traj_kundur_full_fault8_h0.002.csv"
ANDES_QUOTED = {"ms_per_sim_s": 771.0, "ms_per_20ms": 17.27}  # summary.md sections 3 and 6, h = 2 ms
ANDES_WIND_QUOTED_MS_PER_20MS = 75.5  # summary.md section 6: kundur_wtdta1 (WECC wind chain), h = 2 ms
TF = 20.0
FAULT = [BusFault(8, 1.0, 1.1, r=0.0, x=1e-4)]


def accuracy(system, h: float) -> tuple[float, float]:
    ref = np.genfromtxt(REF, delimiter=",", names=True)
    sim = Simulation(system, events=FAULT, h=h)
    cols = sim.run(float(ref["t"][-1]), t_eval=ref["t"]).columns()
    dw = max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])) for i in range(1, 5))
    tie = ref["P_tie_area1to2_total"]
    return dw, np.max(np.abs(cols["P_tie_area1to2_total"] - tie)) / np.ptp(tie) * 100


def time_one_call(system, h, batch, repeat):
    sim = Simulation(system, events=FAULT, h=h, batch=batch)
    sim.advance(0.05)  # compile / warm up
    out = []
    for _ in range(repeat):
        sim.reset()
        t = time.perf_counter()
        sim.advance(TF)
        out.append(time.perf_counter() - t)
    return min(out), statistics.median(out)


def time_increments(system, h, batch, repeat, n_inc=500):
    sim = Simulation(system, events=FAULT, h=h, batch=batch)
    sim.advance(0.05)
    out = []
    for _ in range(repeat):
        sim.reset()
        t = time.perf_counter()
        for i in range(1, n_inc + 1):
            sim.advance(0.02 * i)
        out.append((time.perf_counter() - t) / n_inc)
    return min(out), statistics.median(out)


def _andes_case(xlsx: str):
    """An ANDES 2.0 system of ``kundur/<xlsx>`` with the bus-8 fault, its power flow solved, h = 2 ms."""
    import andes

    ss = andes.load(andes.get_case(f"kundur/{xlsx}"), setup=False, no_output=True, default_config=True)
    ss.add("Fault", {"bus": 8, "tf": 1.0, "tc": 1.1, "rf": 0.0, "xf": 1e-4})
    ss.setup()
    ss.Toggler.u.v[:] = 0
    ss.PFlow.run()
    ss.TDS.config.tstep = 0.002
    ss.TDS.config.no_tqdm = 1
    return ss


def _andes_ms_per_20ms(ss) -> float:
    """Wall time (ms) per 20 ms step of ``TDS.run`` restarted every 20 ms, as ``andes.rl`` steps, over 2 s."""
    t = time.perf_counter()
    for i in range(1, 101):
        ss.TDS.config.tf = 0.02 * i
        ss.TDS.run(no_summary=True)
    return (time.perf_counter() - t) / 100 * 1e3


def andes_measure(repeat):
    """ANDES 2.0 bus-8 fault at h = 2 ms: full run and 20 ms restarts. None if andes is not installed."""
    try:
        import andes  # noqa: F401  (optional, GPL: only ever run as an external reference)
    except ImportError:
        return None
    andes.config_logger(stream_level=40)
    full, inc = [], []
    for _ in range(repeat):
        ss = _andes_case("kundur_full.xlsx")
        ss.TDS.config.tf = TF
        t = time.perf_counter()
        ss.TDS.run()
        full.append((time.perf_counter() - t) / TF * 1e3)
        ss.TDS.reinit()
        ss.TDS.config.save_every = 0
        inc.append(_andes_ms_per_20ms(ss))
    return {"ms_per_sim_s": min(full), "ms_per_20ms": min(inc)}


def andes_wind_measure(repeat):
    """ANDES 2.0 kundur_wtdta1 (WECC wind chain replacing G4), bus-8 fault, h = 2 ms, 20 ms restarts."""
    try:
        import andes  # noqa: F401
    except ImportError:
        return None
    andes.config_logger(stream_level=40)
    inc = []
    for _ in range(repeat):
        ss = _andes_case("kundur_wtdta1.xlsx")
        ss.TDS.config.save_every = 0
        ss.TDS.init()
        inc.append(_andes_ms_per_20ms(ss))
    return min(inc)


def _best_call_s(sim: Simulation, tf: float, repeat: int) -> float:
    """The best wall time (s) of ``repeat`` runs of one ``advance`` call from the reset state to ``tf``."""
    best = np.inf
    for _ in range(repeat):
        sim.reset()
        t = time.perf_counter()
        sim.advance(tf)
        best = min(best, time.perf_counter() - t)
    return best


WECC_REF = Path(__file__).resolve().parents[2] / "tests" / "data" / "traj_kundur_wtdta1_fault8_h0.002.csv"


def wecc_case(repeat: int, andes_ms: float) -> dict[str, float]:
    """kundur_wtdta1 (the WECC chain replacing G4) with the bus-8 fault at ANDES's h = 2 ms: its ANDES
    agreement, and the wall time per 20 ms step (500 steps through the fault, B = 1) and of one 15 s call, next
    to ANDES's ms per 20 ms step measured in the same run (``andes_ms``)."""
    system = build_system("kundur_wtdta1")
    ref = np.genfromtxt(WECC_REF, delimiter=",", names=True)
    sim = Simulation(system, events=FAULT, h=0.002)
    cols = sim.run(float(ref["t"][-1]), t_eval=ref["t"]).columns()
    dw = max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])) for i in (1, 2, 3))
    tie = ref["P_tie_area1to2_total"]
    dp = np.max(np.abs(cols["P_tie_area1to2_total"] - tie)) / np.ptp(tie) * 100
    t_inc, _ = time_increments(system, 0.002, 1, repeat)
    sim = Simulation(system, events=FAULT, h=0.002)
    sim.advance(0.05)
    full = _best_call_s(sim, 15.0, repeat)
    us_inc = t_inc * 1e6
    print(
        f"\nkundur_wtdta1 (3 GENROU + the WECC chain, {system.n_states} states), bus-8 fault, h = 2 ms: max |d omega| "
        f"= {dw:.2e} pu, |d P_tie| = {dp:.3f} % of range vs ANDES; {us_inc:.1f} us per 20 ms step "
        f"({andes_ms * 1e3 / us_inc:.0f}x ANDES's {andes_ms:.2f} ms), one 15 s call {full * 1e3:.1f} ms "
        f"({0.02 / t_inc:.0f}x real time)"
    )
    return {"us_per_20ms": us_inc, "x_andes": andes_ms * 1e3 / us_inc, "dw": dw, "dp_pct": dp}


IEEE39_REF = Path(__file__).resolve().parents[2] / "tests" / "data" / "traj_ieee39_fault16_10ms.csv"
#: ANDES 2.0's timing of its ieee39_full reference run on this machine: about 1.9 s per simulated second (bus-16
#: fault, h = 2 ms)
ANDES_IEEE39_QUOTED_MS_PER_SIM_S = 1900.0
IEEE39_FAULT = [BusFault(16, 1.0, 1.1, r=0.0, x=1e-4)]


def andes_ieee39_measure(repeat: int, tf: float = 3.0):
    """ANDES 2.0 ieee39_full with the bus-16 fault (its shipped Toggler off), h = 2 ms: ms per simulated second
    of ``TDS.run`` over ``tf`` s, best of ``repeat``. None if andes is not installed."""
    try:
        import andes
    except ImportError:
        return None
    andes.config_logger(stream_level=40)
    best = np.inf
    for _ in range(repeat):
        ss = andes.load(andes.get_case("ieee39/ieee39_full.xlsx"), setup=False, no_output=True, default_config=True)
        ss.add("Fault", {"bus": 16, "tf": 1.0, "tc": 1.1, "rf": 0.0, "xf": 1e-4})
        ss.setup()
        ss.Toggler.u.v[:] = 0
        ss.PFlow.run()
        ss.TDS.config.tstep = 0.002
        ss.TDS.config.tf = tf
        ss.TDS.config.no_tqdm = 1
        t = time.perf_counter()
        ss.TDS.run(no_summary=True)
        best = min(best, (time.perf_counter() - t) / tf * 1e3)
    return best


def ieee39_case(repeat: int, andes_ms_per_s: float) -> dict[str, float]:
    """ieee39 (10 GENROU + IEEEX1 + TGOV1N + IEEEST, 10 BusFreq) with the bus-16 fault at ANDES's
    h = 2 ms: its ANDES agreement and the wall time of one 15 s call (best of ``repeat``), next to ANDES's ms per
    simulated second (``andes_ms_per_s``)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the published xl > xd2 of the 39-bus data
        system = build_system("ieee39")
    ref = np.genfromtxt(IEEE39_REF, delimiter=",", names=True)
    sim = Simulation(system, events=IEEE39_FAULT, h=0.002)
    cols = sim.run(float(ref["t"][-1]), t_eval=ref["t"]).columns()
    dw = max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])) for i in range(1, 11))
    ms_s = _best_call_s(sim, 15.0, repeat) / 15.0 * 1e3
    print(
        f"\nieee39 ({system.n_states} states), bus-16 fault, h = 2 ms: max |d omega| = {dw:.2e} pu vs ANDES; "
        f"{ms_s:.2f} ms per simulated s ({andes_ms_per_s / ms_s:.0f}x ANDES's {andes_ms_per_s:.0f} ms), "
        f"{1e3 / ms_s:.0f}x real time"
    )
    return {"ms_per_sim_s": ms_s, "x_andes": andes_ms_per_s / ms_s, "dw": dw}


#: the step schedule measured by benchmarks/studies/step_schedule.py (coarse multiple, window after each event in s)
WIND_SCHEDULE = step_schedule.CHOSEN


def wind_case(repeat, andes_ms, big: int = 256):
    """Scenario I (two_area_wind_s1, its own fault at 5.0-5.1 s) stepped in 20 ms control intervals, with uniform
    steps and with the fine/coarse schedule side by side (the same run, interleaved repeats)."""
    system = build_system("two_area_wind_s1")
    h = Simulation(system).h
    n_c, win = WIND_SCHEDULE
    print(
        f"\ntwo_area_wind_s1 (3 GENROU + DFIG farm + STATCOM, {system.n_states} states), 20 ms steps through the "
        f"scenario fault; uniform h = {h * 1e3} ms, and the schedule {n_c} x {h * 1e3} ms outside {win} s after "
        f"each event:"
    )
    print(
        f"{'B':>5} {'schedule':>9} {'us per 20 ms step':>18} {'per system':>11} {'x real time':>12} "
        f"{'x ANDES wind':>13} {'x uniform':>10}"
    )
    out = {}
    for batch in (1, big):
        sims = {
            "uniform": Simulation(system, events=system.scenario_events, batch=batch),
            "schedule": Simulation(system, events=system.scenario_events, batch=batch, coarse_step_multiple=n_c,
                                   event_window_s=win),
        }  # fmt: skip
        best = dict.fromkeys(sims, np.inf)
        n_inc = 500 if batch == 1 else 60
        for sim in sims.values():
            sim.advance(0.04)
        for _ in range(repeat if batch == 1 else max(1, repeat // 2)):
            for name, sim in sims.items():
                sim.reset(4.0)
                t = time.perf_counter()
                for i in range(1, n_inc + 1):
                    sim.advance(4.0 + 0.02 * i)
                best[name] = min(best[name], (time.perf_counter() - t) / n_inc)
        for name in sims:
            per_sys = best[name] / batch
            out[(batch, name)] = per_sys
            print(
                f"{batch:5d} {name:>9} {best[name] * 1e6:18.1f} {per_sys * 1e6:11.2f} {0.02 / per_sys:12.0f} "
                f"{andes_ms * 1e-3 / per_sys:13.0f} {best['uniform'] / best[name]:10.2f}"
            )
    return out


def main(argv=None) -> list[tuple]:
    """Print the table; return (measure, value, ratio, target) rows for ``wind-grid-bench perf``."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5, help="timing repeats; the best is reported (default 5)")
    ap.add_argument("--batch", type=int, default=256, help="the large batch compared with B = 1 (default 256)")
    ap.add_argument("--andes", action="store_true", help="require ANDES (fail if it is not installed)")
    args = ap.parse_args(argv)
    big = args.batch
    system = build_system("kundur_andes")
    andes_res = andes_measure(max(1, args.repeat // 2))
    if andes_res is None:
        if args.andes:
            raise SystemExit("ANDES is not installed: pip install -e '.[validation]'")
        andes_res, andes_label = ANDES_QUOTED, "quoted (summary.md)"
    else:
        andes_label = "measured now"
    print(
        f"ANDES 2.0, h = 2 ms ({andes_label}): {andes_res['ms_per_sim_s']:.1f} ms per simulated s, "
        f"{andes_res['ms_per_20ms']:.2f} ms per 20 ms step"
    )
    print()
    head = (
        f"{'h (ms)':>7} {'B':>4} {'max dw (pu)':>12} {'dPtie %rng':>11} {'ms/sim-s/sys':>13} {'x ANDES':>8} "
        f"{'us/20ms/sys':>12} {'x ANDES':>8}"
    )
    print(head)
    rows = {}
    for h in (0.002, 0.005, 0.01):
        dw, dp = accuracy(system, h)
        for batch in (1, big):
            rep = args.repeat if batch == 1 else max(1, args.repeat // 2)
            t_full, _ = time_one_call(system, h, batch, rep)
            t_inc, _ = time_increments(system, h, batch, rep, n_inc=500 if batch == 1 else 100)
            ms_sim_s = t_full / TF / batch * 1e3
            us_inc = t_inc / batch * 1e6
            rows[(h, batch)] = (ms_sim_s, us_inc)
            print(
                f"{h * 1e3:7.1f} {batch:4d} {dw:12.2e} {dp:11.3f} {ms_sim_s:13.4f} "
                f"{andes_res['ms_per_sim_s'] / ms_sim_s:8.0f} {us_inc:12.2f} "
                f"{andes_res['ms_per_20ms'] * 1e3 / us_inc:8.0f}"
            )
    andes_w = andes_wind_measure(max(1, args.repeat // 2))
    andes_w_label = "measured now" if andes_w is not None else "quoted (summary.md)"
    andes_w = andes_w if andes_w is not None else ANDES_WIND_QUOTED_MS_PER_20MS
    print(f"\nANDES 2.0 kundur_wtdta1 (WECC wind chain), h = 2 ms ({andes_w_label}): {andes_w:.2f} ms per 20 ms step")
    wecc = wecc_case(args.repeat, andes_w)
    andes_39 = andes_ieee39_measure(max(1, args.repeat // 2))
    andes_39_label = "measured now" if andes_39 is not None else "quoted"
    andes_39 = andes_39 if andes_39 is not None else ANDES_IEEE39_QUOTED_MS_PER_SIM_S
    print(f"\nANDES 2.0 ieee39_full, bus-16 fault, h = 2 ms ({andes_39_label}): {andes_39:.0f} ms per simulated s")
    ieee39 = ieee39_case(args.repeat, andes_39)
    wind = wind_case(args.repeat, andes_w, big)
    u1, ub, s1, sb = wind[(1, "uniform")], wind[(big, "uniform")], wind[(1, "schedule")], wind[(big, "schedule")]
    print(
        f"wind case, B = {big} vs B = 1 per-system throughput: {u1 / ub:.1f}x uniform, {s1 / sb:.1f}x schedule; "
        f"B = {big} aggregate: {0.02 / ub:.0f}x real time uniform, {0.02 / sb:.0f}x schedule"
    )
    print()
    for h in (0.002, 0.005, 0.01):
        a, b = rows[(h, 1)], rows[(h, big)]
        print(
            f"h = {h * 1e3:.0f} ms: B = {big} per-system throughput vs B = 1: {a[0] / b[0]:.1f}x (one 20 s call), "
            f"{a[1] / b[1]:.1f}x (20 ms steps)"
        )
    ms5, us5 = rows[(0.005, 1)]
    b5 = rows[(0.005, big)]
    return [
        (
            f"kundur, h = 5 ms, B = 1: us per 20 ms step (ANDES {andes_label})",
            f"{us5:.1f}",
            f"{andes_res['ms_per_20ms'] * 1e3 / us5:.0f}x ANDES",
            ">= 100x",
        ),
        (f"kundur, h = 5 ms, B = {big} vs B = 1 per-system throughput", "", f"{ms5 / b5[0]:.1f}x", ">= 10x (B = 256)"),
        (
            "wind case S1, B = 1: real-time factor (20 ms steps, uniform h)",
            f"{0.02 / u1:.0f}x",
            f"{andes_w * 1e-3 / u1:.0f}x ANDES wind",
            ">= 1,000x real time",
        ),
        (
            f"wind case S1, B = 1: real-time factor, schedule {WIND_SCHEDULE[0]} x h outside {WIND_SCHEDULE[1]} s",
            f"{0.02 / s1:.0f}x",
            f"{u1 / s1:.2f}x uniform",
            ">= 1,000x real time",
        ),
        (
            f"kundur_wtdta1 (WECC chain), h = 2 ms, B = 1: us per 20 ms step (ANDES {andes_w_label})",
            f"{wecc['us_per_20ms']:.1f}",
            f"{wecc['x_andes']:.0f}x ANDES",
            ">= 100x",
        ),
        (
            f"ieee39, h = 2 ms, B = 1: ms per simulated s (ANDES {andes_39_label})",
            f"{ieee39['ms_per_sim_s']:.2f}",
            f"{ieee39['x_andes']:.0f}x ANDES",
            ">= 100x",
        ),
        (
            f"wind case S1, B = {big}: aggregate real-time factor (uniform h)",
            f"{0.02 / ub:.0f}x",
            f"{u1 / ub:.1f}x B = 1",
            ">= 10x B = 1",
        ),
    ]


if __name__ == "__main__":
    main()
