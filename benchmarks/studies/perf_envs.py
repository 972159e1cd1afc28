"""Environment throughput, measured side by side in one run and printed as ratios.

* single env through ``gym.make`` (all default wrappers) on ``WindGrid/TwoArea-v0``, zero actions, with the
  compiled env step and with the numpy step it replaced (``EnvCore.step_numpy``), and with the step schedule;
* the native vector env (``gym.make_vec(..., vectorization_mode="vector_entry_point")``) with N envs, both steps;
* Gymnasium's ``SyncVectorEnv`` of the same env with the same N, for the ratio.

Usage: ``python benchmarks/studies/perf_envs.py [--num-envs 256] [--steps 300]``
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import wind_grid_envs  # noqa: F401
from benchmarks.studies import step_schedule

ENV_ID = "WindGrid/TwoArea-v0"


#: the step schedule measured by benchmarks/studies/step_schedule.py, as env kwargs
SCHEDULE = dict(zip(("coarse_step_multiple", "event_window_s"), step_schedule.CHOSEN, strict=True))


def _use_numpy_step(env) -> None:
    core = env.unwrapped.core
    core.step = core.step_numpy


def single(steps: int, numpy_step: bool = False, **kwargs) -> float:
    env = gym.make(ENV_ID, **kwargs)
    if numpy_step:
        _use_numpy_step(env)
    env.reset(seed=0)
    a = np.zeros(env.action_space.shape, np.float32)
    for _ in range(20):
        env.step(a)
    env.reset(seed=0)
    t = time.perf_counter()
    done = 0
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
        done += 1
    return done / (time.perf_counter() - t)


def vector(kind: str, n: int, steps: int) -> float:
    if kind in ("native", "native-numpy"):
        venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
        if kind == "native-numpy":
            _use_numpy_step(venv)
    else:
        venv = gym.vector.SyncVectorEnv([lambda: gym.make(ENV_ID) for _ in range(n)])
    venv.reset(seed=0)
    a = np.zeros((n,) + venv.single_action_space.shape, np.float32)
    for _ in range(5):
        venv.step(a)
    t = time.perf_counter()
    for _ in range(steps):
        venv.step(a)
    return n * steps / (time.perf_counter() - t)


def main(argv=None) -> list[tuple]:
    """Print the figures; return (measure, value, ratio, target) rows for ``wind-grid-bench perf``."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--num-envs", type=int, default=256)
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args(argv)
    n1 = max(args.steps, 500)
    s_np, s, s_sched_np, s_sched, nat_np, nat = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for _ in range(2):  # interleaved, best of two: the machine is shared
        s_np = max(s_np, single(n1, numpy_step=True))
        s = max(s, single(n1))
        s_sched_np = max(s_sched_np, single(n1, numpy_step=True, **SCHEDULE))
        s_sched = max(s_sched, single(n1, **SCHEDULE))
        nat_np = max(nat_np, vector("native-numpy", args.num_envs, args.steps))
        nat = max(nat, vector("native", args.num_envs, args.steps))
    syn = vector("sync", args.num_envs, max(5, args.steps // 10))
    print(f"{ENV_ID}, 20 ms control steps (h = 2.5 ms), zero actions")
    print(f"single env via gym.make:            {s:10.0f} env steps/s   (target 20,000)")
    print(f"  numpy step (before):              {s_np:10.0f} env steps/s   (compiled {s / s_np:.2f}x)")
    print(f"  with the step schedule {SCHEDULE}: {s_sched:10.0f} env steps/s ({s_sched / s:.2f}x)")
    print(
        f"  schedule, numpy step (before):    {s_sched_np:10.0f} env steps/s   (compiled {s_sched / s_sched_np:.2f}x)"
    )
    print(f"native vector env, N = {args.num_envs:4d}:      {nat:10.0f} env steps/s   (target 200,000)")
    print(f"  numpy step (before):              {nat_np:10.0f} env steps/s   (compiled {nat / nat_np:.2f}x)")
    print(f"SyncVectorEnv, N = {args.num_envs:4d}:          {syn:10.0f} env steps/s")
    print(f"native / SyncVectorEnv:             {nat / syn:10.1f}x   (target 20x)")
    return [
        ("single env, gym.make, TwoArea-v0 (steps/s)", f"{s:.0f}", f"{s / s_np:.2f}x numpy step", ">= 20,000"),
        ("single env, gym.make, step schedule (steps/s)", f"{s_sched:.0f}", f"{s_sched / s:.2f}x uniform", ">= 20,000"),
        (
            f"native vector env N = {args.num_envs} (env steps/s)",
            f"{nat:.0f}",
            f"{nat / syn:.1f}x Sync",
            ">= 200,000; >= 20x",
        ),
    ]


if __name__ == "__main__":
    main()
