"""Per-control-step adaptation latency of GrHDP and HDP at the iteration caps (thresholds 0, so every iteration
runs: Nr/Nc/Na = 100/120/150), compiled kernel beside a pure-numpy reference of the same update, as a ratio.

The numpy reference (agents/adp_core.py) states the same equations (agents/adp_kernel.py docstring) and its result
is compared with the kernel's (max weight difference printed). The paper reports 0.1 ms per full adaptation in
MATLAB on a 3.2 GHz Xeon; the target here is <= 50 us median with the default n_hidden.

Usage: ``python benchmarks/studies/perf_agents.py [--steps 200]``
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
from gymnasium import spaces
from numba import njit

from agents import HDP, GrHDP
from agents.adp_core import numpy_adapt
from agents.adp_fused import adapt_fused

#: the paper's power-system caps (Sec. VI: Nr/Na/Nc = 100/150/120), where its 0.1 ms figure was measured
POWER_SYSTEM_CAPS = dict(n_reference_iters=100, n_action_iters=150, n_critic_iters=120)
#: steps over which kernel and numpy reference are compared: with every threshold 0 and rates of 0.3 the updates
#: are chaotic after ~15 steps (HDP), so rounding differences of 1e-16 grow to O(1) by step 20
AGREE_STEPS = 10


@njit(cache=True)
def _tanh_loop(z0, n):
    """n libm tanh calls on distinct arguments (the per-call cost the adaptation cannot go below)."""
    acc = 0.0
    z = z0
    for _ in range(n):
        acc += math.tanh(0.5 * z)
        z += 1e-9
    return acc


def tanh_ns(n=2_000_000, repeat=5) -> float:
    """Median cost of one compiled libm tanh call, in ns."""
    _tanh_loop(0.1, 10)
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        _tanh_loop(0.1, n)
        ts.append(time.perf_counter() - t)
    return statistics.median(ts) / n * 1e9


def tanh_calls(ag, counts) -> int:
    """Bipolar sigmoids one adaptation evaluates: the first forward pass, then per reference cycle its net and
    the critic, per critic cycle the critic, per action cycle all three nets (agents/adp_fused.py)."""
    nh_a, nh_f, nh_c = (ag.w[k].shape[0] for k in ("wa1", "wf1", "wc1"))
    ref = (nh_f + 1) if ag.uses_reference else 0
    per_forward = nh_a + ag.m + ref + nh_c
    it_f, it_c, it_a = (int(c) for c in counts)
    return per_forward + it_f * (ref + nh_c) + it_c * nh_c + it_a * per_forward


def _args(ag, x, r, j_prev):
    w, hp = ag.w, ag.hp
    la, lf, lc = ag.learning_rates()
    return ((w["wa1"], w["wa2"], w["wf1"], w["wf2"], w["wc1"], w["wc2"], x, r, j_prev, ag.uses_reference,
             hp["alpha"], 0.0, la, lf, lc, hp["n_action_iters"], hp["n_reference_iters"], hp["n_critic_iters"],
             hp["tol_action"], hp["tol_reference"], hp["tol_critic"], hp["cooperative"], hp["s_path"]))  # fmt: skip


def measure(cls, steps):
    """Time the agent's step, the compiled kernel (agents.adp_fused.adapt_fused) and its numpy statement
    (agents.adp_core.numpy_adapt) on the same inputs and schedule; the largest weight difference between the agent
    and the numpy statement after ``AGREE_STEPS`` steps (0.0: bit for bit)."""
    obs, act = spaces.Box(-10, 10, (9,), np.float32), spaces.Box(-1, 1, (2,), np.float32)
    kw = dict(tol_action=0.0, tol_critic=0.0, tol_reference=0.0, seed=0, **POWER_SYSTEM_CAPS)
    rng = np.random.default_rng(0)
    xs = rng.normal(0, 0.5, (steps + 1, 9))
    rs = -np.abs(rng.normal(0, 1, steps + 1))
    # the agent's step (the fused kernel plus the agent's Python: checks, schedule, action scaling)
    ag = cls(observation_space=obs, action_space=act, **kw)
    ag.step(xs[0], 0.0)
    t_agent = []
    for k in range(1, steps + 1):
        t = time.perf_counter()
        ag.step(xs[k], rs[k])
        t_agent.append(time.perf_counter() - t)
    # the fused kernel alone, timed, and its iteration counts
    new = cls(observation_space=obs, action_space=act, **kw)
    new.step(xs[0], 0.0)
    j_new = new._j_prev
    c_new = np.zeros(3, np.int64)
    work, u_new = new._workspace()
    t_new = []
    for k in range(1, steps + 1):
        a_new = _args(new, xs[k], rs[k], j_new)
        t = time.perf_counter()
        j_new = adapt_fused(*a_new, c_new, work, u_new)
        t_new.append(time.perf_counter() - t)
        new.trial_steps += 1
    # the numpy reference of the same update, on the same inputs and schedule
    ref = cls(observation_space=obs, action_space=act, **kw)
    wref = {k: v.copy() for k, v in ref.w.items()}
    ref.step(xs[0], 0.0)
    j_prev = ref._j_prev
    times_np = []
    hp = ref.hp
    for k in range(1, min(steps, AGREE_STEPS) + 1):
        ref.trial_steps = k - 1
        lr = ref.learning_rates()
        t = time.perf_counter()
        j_prev, _ = numpy_adapt(wref, xs[k], rs[k], j_prev, ref.uses_reference, hp["alpha"], lr,
                                (hp["n_action_iters"], hp["n_reference_iters"], hp["n_critic_iters"]),
                                (0.0, 0.0, 0.0), hp["cooperative"], hp["s_path"])  # fmt: skip
        times_np.append(time.perf_counter() - t)
    check = cls(observation_space=obs, action_space=act, **kw)
    check.step(xs[0], 0.0)
    for k in range(1, min(steps, AGREE_STEPS) + 1):
        check.step(xs[k], rs[k])
    diff = max(float(np.max(np.abs(check.w[n] - wref[n]))) for n in wref)
    med = statistics.median
    return dict(agent=med(t_agent), fused=med(t_new), numpy=med(times_np), diff_numpy=diff, counts=c_new.copy(),
                tanh_calls=tanh_calls(new, c_new))  # fmt: skip


def main(argv=None) -> list[tuple]:
    """Print the figures; return (measure, value, ratio, target) rows for ``wind-grid-bench perf``."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=200)
    args = ap.parse_args(argv)
    print("per-step adaptation at the caps (thresholds 0), n_hidden = 6, 9 inputs, 2 actions")
    rows = []
    for cls in (GrHDP, HDP):
        r = measure(cls, args.steps)
        t_tanh = tanh_ns()
        floor = r["tanh_calls"] * t_tanh * 1e-3
        print(
            f"{cls.__name__:6s} iterations ref/critic/action {tuple(int(c) for c in r['counts'])}\n"
            f"  kernel (agents.adp_fused) {r['fused'] * 1e6:7.1f} us median\n"
            f"  agent step (fused kernel + Python) {r['agent'] * 1e6:7.1f} us median; numpy reference "
            f"{r['numpy'] * 1e6:9.1f} us ({r['numpy'] / r['agent']:5.1f}x the agent), max weight difference "
            f"{r['diff_numpy']:.1e}\n"
            f"  floor: {r['tanh_calls']} tanh calls x {t_tanh:.1f} ns (libm, measured now) = {floor:.1f} us"
        )
        rows.append(
            (
                f"{cls.__name__} adaptation at the caps (us, median)",
                f"{r['agent'] * 1e6:.1f}",
                f"{r['numpy'] / r['agent']:.0f}x faster than numpy",
                "<= 50 us",
            )
        )
    return rows


if __name__ == "__main__":
    main()
