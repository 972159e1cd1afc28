"""The measured floors behind the engine's speed targets: what one evaluation of the model costs, how many a control
interval needs, what a compiled call costs to enter, and the ceilings those imply (printed next to the targets).

* one ``derivs`` evaluation (network solution plus every device's equations) of each wind case at its operating
  point, in a compiled loop, and the network solution alone;
* evaluations per 20 ms control interval away from events: 4 per RK4 step, 8 steps of 2.5 ms (uniform) or 4 of
  5 ms (the step schedule ``benchmarks.studies.step_schedule.CHOSEN``);
* the ceiling on real-time factor at B = 1 that the two imply (20 ms / (evaluations x cost)), against 1,000x;
* numba's dispatch cost per array argument (a compiled no-op with 1 and 44 arguments) and the env step's
  compiled call (``envs/compiled_step.py: env_step``: the actions and two arenas, 8 arrays; 56 before the engine's
  and the env's arrays were packed into arenas), against the 50 us per step of 20,000 steps/s.

Usage: ``python benchmarks/studies/perf_floor.py``
"""

from __future__ import annotations

import inspect
import time

import numpy as np
from numba import njit

from benchmarks.studies.step_schedule import CHOSEN
from wind_grid_envs.envs.compiled_step import env_step
from wind_grid_envs.sim import Simulation, build_system
from wind_grid_envs.sim.engine import kernel
from wind_grid_envs.sim.models.layout import DeviceArrays
from wind_grid_envs.sim.models.machines import fill_trig
from wind_grid_envs.sim.models.wecc import NWP
from wind_grid_envs.sim.network.netsolve import solve_network

CASES = ("two_area_wind_s1", "two_area_wind_s2", "zhangdong")


@njit  # not cached: it calls the engine's kernels, whose changes numba's cache would not see here
def _loop(n, network_only, x, mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, zaa, nl_a, nlp, dp, sp, dfig_a,
          stat_a, pod_a, podp, fam, mctl, va):  # fmt: skip
    nx = x.shape[0]
    ia = np.empty(va.shape[0], dtype=np.complex128)
    buf = np.empty(16)
    trig = np.empty(2 * gen_a.shape[0])
    dx = np.empty(nx)
    nnl = nl_a.shape[0]
    ws = np.empty(2 * nnl + 4 * nnl * nnl + 1)
    wsc = np.empty(3 * nnl + 1, dtype=np.complex128)
    ng = gen_a.shape[0]
    conv = DeviceArrays(dp, sp, dfig_a, stat_a, ws, wsc, fam, pod_a, podp, np.empty(pod_a.shape[0]), np.zeros((0, NWP)),
                        np.zeros((0, 3), np.int64), np.zeros((0, 3), np.int64), np.zeros((0, 24)), np.zeros(ng),
                        np.zeros(0, np.int64), np.zeros((0, 4)), np.ones(ng), mctl)  # fmt: skip
    acc = 0.0
    for _ in range(n):
        if network_only:
            fill_trig(x, gen_a.shape[0], trig)
            solve_network(x, mtype, mp, gen_a, zaa, nl_a, nlp, va, ia, trig, conv)
            acc += va[0].real
        else:
            kernel.derivs(x, dx, mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, zaa, nl_a, nlp, va, ia, buf, trig,
                          conv)  # fmt: skip
            acc += dx[0]
    return acc


def per_call_us(fn, args, n, repeat=5) -> float:
    fn(10, *args)
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn(n, *args)
        best = min(best, (time.perf_counter() - t) / n)
    return best * 1e6


def evaluation_cost(case: str) -> tuple[float, float]:
    s = build_system(case)
    sim = Simulation(s)
    args = (
        s.x0.copy(),
        sim.mtype,
        sim.etype,
        sim.ptype,
        sim.gtype,
        sim.machine_params[0],
        sim.exciter_params[0],
        sim.pss_params[0],
        sim.governor_params[0],
        sim.gen_a,
        sim.zaa[0, 0],
        sim.nl_a,
        sim.nlp[0],
        sim.dfig_params[0],
        sim.statcom_params[0],
        sim.dfig_a,
        sim.stat_a,
        sim.pod_a,
        sim.podp[0, 0],
        sim.fam,
        sim.mctl,
        sim.va[0].copy(),
    )
    full = per_call_us(lambda n, *a: _loop(n, False, *a), args, 20000)
    net = per_call_us(lambda n, *a: _loop(n, True, *a), args, 20000)
    return full, net


def dispatch_us(n_args: int, reps: int = 20000) -> float:
    ns: dict = {}
    exec(f"def f({', '.join(f'a{i}' for i in range(n_args))}):\n    return 0\n", ns)
    f = njit(ns["f"])
    arrs = [np.zeros(3) for _ in range(n_args)]
    f(*arrs)
    best = np.inf
    for _ in range(5):
        t = time.perf_counter()
        for _ in range(reps):
            f(*arrs)
        best = min(best, (time.perf_counter() - t) / reps)
    return best * 1e6


def main(argv=None) -> list[tuple]:
    n_sched = CHOSEN[0]
    evals_uniform = 4 * 8  # 8 RK4 steps of 2.5 ms per 20 ms
    evals_sched = 4 * (8 // n_sched)
    rows = []
    cost = {}
    print("case | one derivs evaluation (us) | network solution alone (us) | ceiling at B = 1, uniform 2.5 ms | "
          f"ceiling, schedule {n_sched} x 2.5 ms")  # fmt: skip
    for case in CASES:
        full, net = evaluation_cost(case)
        cost[case] = full
        ceil_u = 20e3 / (evals_uniform * full)
        ceil_s = 20e3 / (evals_sched * full)
        print(f"{case} | {full:.2f} | {net:.2f} | {ceil_u:.0f}x real time | {ceil_s:.0f}x real time")
        rows.append((f"{case}: real-time ceiling of RK4 at B = 1 (schedule)", f"{ceil_s:.0f}x", "", ">= 1,000x"))
    need = 20e3 / 1000 / cost[CASES[0]]
    print(
        f"{CASES[0]}: 1,000x real time needs at most {need:.1f} evaluations per 20 ms at this cost (one RK4 step "
        f"of {4 / need * 20:.0f} ms), or one evaluation in {20 / evals_sched:.2f} us with the schedule"
    )
    d1, d44 = dispatch_us(1), dispatch_us(44)
    per_arg = (d44 - d1) / 43
    n_env = len(inspect.signature(env_step.py_func).parameters)
    print(
        f"numba dispatch: {d1:.2f} us with 1 array argument, {d44:.2f} us with 44 ({per_arg * 1e3:.0f} ns per "
        f"array); the env step's compiled call takes {n_env} arrays: ~{d1 + (n_env - 1) * per_arg:.1f} us to enter "
        f"(~{d1 + 55 * per_arg:.1f} us with the 56 it took before the arenas)"
    )
    rows.append(("numba dispatch per array argument (ns)", f"{per_arg * 1e3:.0f}", "", f"(env step: {n_env} arrays)"))
    return rows


if __name__ == "__main__":
    main()
