"""The step schedule of the wind cases, measured: uniform RK4 steps against fine steps near events and coarse ones
elsewhere (``Simulation(coarse_step_multiple=n, event_window_s=W)``).

Why a schedule and not a smaller uniform step: at the operating point the fastest poles of the wind cases sit at
-200 rad/s (the STATCOM's voltage measurement and the GSC current loop; ``sim/studies/modal.py``), inside RK4's
stability interval at h = 10 ms (|lambda h| = 2.0 < 2.79), and away from events a 10 ms step moves no signal measurably.
What limits the step is accuracy in the fast transients after a fault, its clearing or a switching (the dc
links, the rotor currents, the thyristor exciters' field voltages), which last well under 0.1 s. So the schedule
takes the fine step within W after every event and n times it elsewhere, ending on the coarse grid.

For each wind case and schedule it prints:

* the acceptance check of the schedule: the worst change of any recorded signal, as a fraction of the
  signal's range, when every step of the schedule is halved (the scenario fault, PI only, 10 ms samples);
* the same against a uniform 0.625 ms reference run;
* the worst change against the uniform reference under random supplementary inputs, piecewise constant over
  20 ms control intervals from the fault on (full range of the envs' default limits, 0.1 pu): an agent's actions
  are not events, so their transients are integrated with the coarse step;
* the wall time of the scenario run relative to uniform steps of the case's default, best of three, in one run.

Usage: ``python benchmarks/studies/step_schedule.py [--cases two_area_wind_s1,...] [--schedules 1:0,4:0.1,...]``
(each schedule ``n:W`` or ``n:W:exponential``: the coarse multiple of the case's default step, the window in s,
and optionally the exponential step of the converters' lags, ``Simulation(stiff_step="exponential")``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from wind_grid_envs.sim import Simulation, build_system

CASES = ("two_area_wind_s1", "two_area_wind_s2", "zhangdong")
REFERENCE_STEP_S = 0.000625
#: the schedule this study chose (coarse multiple, window after each event in s): every check below 0.5 % on every
#: wind case (perf_sim, perf_envs and tests/test_step_schedule.py use it)
CHOSEN = (2, 0.1)
INPUT_AMPLITUDE_PU = 0.1


def worst_change(run: dict, ref: dict) -> tuple[float, str]:
    """max |run - ref| / range(ref) over every signal, and the signal's name."""
    worst, name = 0.0, ""
    for k, r in ref.items():
        if k == "t":
            continue
        span = max(float(np.ptp(r)), 1e-9)
        rel = float(np.max(np.abs(run[k] - r))) / span if np.all(np.isfinite(run[k])) else np.inf
        if rel > worst:
            worst, name = rel, k
    return worst, name


def scenario(case: str):
    system = build_system(case)
    ev = system.scenario_events
    t0 = max(0.0, ev[0].t_on_s - 0.5)
    t_eval = np.round(np.arange(t0, ev[0].t_off_s + 5.0, 0.01), 10)
    return system, ev, t0, t_eval


def random_inputs(system, ev, t_end: float, seed: int = 0) -> list:
    """Piecewise-constant random ``dq_ref`` (and ``dv_ref`` with a STATCOM) over 20 ms intervals from the fault."""
    rng = np.random.default_rng(seed)
    keys = ["dq_ref"] + (["dv_ref"] if system.statcom_ids else [])
    times = np.round(np.arange(ev[0].t_on_s, t_end - 0.02, 0.02), 10)
    return [(float(t), {k: float(INPUT_AMPLITUDE_PU * rng.uniform(-1, 1)) for k in keys}) for t in times]


def run(system, ev, t0, t_eval, h, n=1, window=0.0, inputs=(), stiff="rk4") -> tuple[dict, float]:
    sim = Simulation(system, events=ev, h=h, coarse_step_multiple=n, event_window_s=window, stiff_step=stiff)
    sim.reset(t0)
    t = time.perf_counter()
    cols = sim.run(float(t_eval[-1]), t_eval=t_eval, inputs=inputs).columns()
    wall = time.perf_counter() - t
    if not sim.stable[0]:
        raise RuntimeError(f"unstable at h = {h}, n = {n}, W = {window}")
    return cols, wall


def best_wall(system, ev, t0, t_eval, h, n, window, stiff="rk4", repeat=3) -> float:
    return min(run(system, ev, t0, t_eval, h, n, window, stiff=stiff)[1] for _ in range(repeat))


def study(case: str, schedules) -> list[dict]:
    system, ev, t0, t_eval = scenario(case)
    h = Simulation(system).h
    inputs = random_inputs(system, ev, float(t_eval[-1]))
    ref, _ = run(system, ev, t0, t_eval, REFERENCE_STEP_S)
    ref_in, _ = run(system, ev, t0, t_eval, REFERENCE_STEP_S, inputs=inputs)
    wall_uniform = best_wall(system, ev, t0, t_eval, h, 1, 0.0)
    rows = []
    for n, window, stiff in schedules:
        cols, _ = run(system, ev, t0, t_eval, h, n, window, stiff=stiff)
        halved, _ = run(system, ev, t0, t_eval, h / 2, n, window, stiff=stiff)
        with_in, _ = run(system, ev, t0, t_eval, h, n, window, inputs, stiff)
        wall = best_wall(system, ev, t0, t_eval, h, n, window, stiff)
        rows.append(
            dict(
                case=case,
                h=h,
                n=n,
                window=window,
                stiff=stiff,
                halving=worst_change(cols, halved),
                reference=worst_change(cols, ref),
                inputs=worst_change(with_in, ref_in),
                speedup=wall_uniform / wall,
            )  # fmt: skip
        )
    return rows


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--schedules", default="1:0,2:0.1,4:0.1,4:0.2,2:0.1:exponential,4:0.1:exponential")
    args = ap.parse_args(argv)
    schedules = []
    for item in args.schedules.split(","):
        n, w, *stiff = item.split(":")
        schedules.append((int(n), float(w), stiff[0] if stiff else "rk4"))
    print("case | fine h (ms) | coarse step (ms) | window (s) | lags | halving: worst % of range | vs 0.625 ms | "
          "with random inputs vs 0.625 ms | speed vs uniform")  # fmt: skip
    out = []
    for case in args.cases.split(","):
        for r in study(case, schedules):
            out.append(r)
            print(
                f"{r['case']} | {r['h'] * 1e3:.2f} | {r['n'] * r['h'] * 1e3:.2f} | {r['window']:.2f} | {r['stiff']} | "
                f"{r['halving'][0] * 100:.3f} ({r['halving'][1]}) | "
                f"{r['reference'][0] * 100:.3f} ({r['reference'][1]}) | "
                f"{r['inputs'][0] * 100:.3f} ({r['inputs'][1]}) | {r['speedup']:.2f}x",
                flush=True,
            )
    return out


if __name__ == "__main__":
    main()
