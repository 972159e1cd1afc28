"""Env speed of two checkouts side by side: the single env's steps/s and the native vector env's env-steps/s,
each measured in fresh processes, the two checkouts interleaved run by run (this machine is shared and noisy, so
only ratios measured together mean anything).

Usage: ``python benchmarks/studies/perf_checkouts.py BEFORE_DIR AFTER_DIR [--runs 5] [--env WindGrid/TwoArea-v1]``,
each directory a checkout of the repository (``git worktree add DIR COMMIT``). Each run steps the env through
its fault with zero actions (a warm-up first, so numba's compilation is not timed) and prints its medians and
the ratio after/before.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

PROBE = r"""
import json, sys, time
import gymnasium as gym, numpy as np
import wind_grid_envs  # noqa: F401
env_id, n_single, n_vec, n_envs = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
env = gym.make(env_id)
env.reset(seed=0)
a = np.zeros(env.action_space.shape, np.float32)
for _ in range(20):
    env.step(a)
t = time.perf_counter()
for _ in range(n_single):
    _, _, term, trunc, _ = env.step(a)
    if term or trunc:
        env.reset(seed=0)
single = n_single / (time.perf_counter() - t)
venv = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point")
venv.reset(seed=0)
a = np.zeros(venv.action_space.shape, np.float32)
for _ in range(5):
    venv.step(a)
t = time.perf_counter()
for _ in range(n_vec):
    venv.step(a)
print(json.dumps({"single": single, "vector": n_vec * n_envs / (time.perf_counter() - t)}))
"""


def measure(checkout: str, env_id: str, n_single: int, n_vec: int, n_envs: int) -> dict:
    env = dict(os.environ, PYTHONPATH=os.path.abspath(checkout), OMP_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", PROBE, env_id, str(n_single), str(n_vec), str(n_envs)], env=env,
                         capture_output=True, text=True, cwd=checkout)  # fmt: skip
    if out.returncode:
        raise SystemExit(f"{checkout}: the probe failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--env", default="WindGrid/TwoArea-v1")
    ap.add_argument("--steps", type=int, default=2000, help="single-env steps per run")
    ap.add_argument("--vec-steps", type=int, default=100, help="vector-env steps per run")
    ap.add_argument("--num-envs", type=int, default=64)
    args = ap.parse_args(argv)
    for d in (args.before, args.after):  # compile and cache each checkout's kernels first (not timed)
        measure(d, args.env, 50, 5, 4)
    res: dict = {"before": [], "after": []}
    for _ in range(args.runs):
        for key in ("before", "after"):
            res[key].append(measure(getattr(args, key), args.env, args.steps, args.vec_steps, args.num_envs))
    out = {}
    for metric, what in (("single", "single env, steps/s"), ("vector", f"vector env of {args.num_envs}, env-steps/s")):
        b = statistics.median(r[metric] for r in res["before"])
        a = statistics.median(r[metric] for r in res["after"])
        out[metric] = (b, a)
        runs_b = [round(r[metric]) for r in res["before"]]
        runs_a = [round(r[metric]) for r in res["after"]]
        print(f"{what}: before {b:,.0f}, after {a:,.0f}, after/before {a / b:.3f} (medians of {args.runs} runs: "
              f"{runs_b} / {runs_a})")  # fmt: skip
    return out


if __name__ == "__main__":
    main()
