"""Soak: 1,000,000 env steps through the native vector env and 10,000 episodes of resets, watching resident memory
and step time.

Prints the resident set size (RSS, from /proc/self/status) and the time per step in each tenth of the run, the
RSS growth from the first to the last tenth, and the ratio of the last tenth's step time to the first's (creep).

Usage: ``OMP_NUM_THREADS=1 python benchmarks/studies/soak.py [--steps 1000000] [--num-envs 256] [--episodes 10000]``
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import wind_grid_envs  # noqa: F401


def rss_mb() -> float:
    """Resident set size of this process, MB."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def vector_soak(total_steps: int, num_envs: int, env_id: str = "WindGrid/TwoAreaRandom-v0") -> dict:
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    n_vec = max(10, total_steps // num_envs)
    chunk = n_vec // 10
    rows = []
    for _c in range(10):
        t = time.perf_counter()
        for _ in range(chunk):
            obs, r, term, trunc, _ = venv.step(rng.uniform(-1.2, 1.2, (num_envs, venv.single_action_space.shape[0])))
            if not (np.all(np.isfinite(obs)) and np.all(np.isfinite(r))):
                raise RuntimeError("non-finite observation or reward in the soak")
        rows.append(((time.perf_counter() - t) / (chunk * num_envs), rss_mb()))
    venv.close()
    return {"steps": 10 * chunk * num_envs, "per_step_s": [r[0] for r in rows], "rss_mb": [r[1] for r in rows]}


def reset_soak(episodes: int, env_id: str = "WindGrid/TwoAreaRandom-v0", steps_per_episode: int = 5) -> dict:
    env = gym.make(env_id)
    chunk = max(1, episodes // 10)
    rows = []
    a = np.zeros(env.action_space.shape, np.float32)
    for c in range(10):
        t = time.perf_counter()
        for k in range(chunk):
            env.reset(seed=c * chunk + k)
            for _ in range(steps_per_episode):
                env.step(a)
        rows.append(((time.perf_counter() - t) / chunk, rss_mb()))
    return {"episodes": 10 * chunk, "per_episode_s": [r[0] for r in rows], "rss_mb": [r[1] for r in rows]}


def summary(res: dict, key: str) -> tuple[float, float]:
    """(RSS growth from the second to the last tenth in MB, last/second tenth time ratio). The first tenth is
    warm-up: it builds and caches the random scenarios' systems."""
    t = res[key]
    return res["rss_mb"][-1] - res["rss_mb"][1], t[-1] / t[1]


def main(argv=None) -> list[tuple]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--num-envs", type=int, default=256)
    ap.add_argument("--episodes", type=int, default=10_000)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    v = vector_soak(args.steps, args.num_envs)
    gv, cv = summary(v, "per_step_s")
    print(f"vector env soak: {v['steps']} env steps (N = {args.num_envs}) in {time.perf_counter() - t0:.0f} s")
    for i, (t, m) in enumerate(zip(v["per_step_s"], v["rss_mb"], strict=True)):
        print(f"  tenth {i}: {t * 1e6:7.2f} us per env step, RSS {m:8.1f} MB")
    print(f"  RSS growth second -> last tenth: {gv:+.1f} MB; step time last/second tenth: {cv:.2f}x")
    t0 = time.perf_counter()
    e = reset_soak(args.episodes)
    ge, ce = summary(e, "per_episode_s")
    print(
        f"reset soak: {e['episodes']} episodes (reset + 5 steps, random scenarios) in {time.perf_counter() - t0:.0f} s"
    )
    for i, (t, m) in enumerate(zip(e["per_episode_s"], e["rss_mb"], strict=True)):
        print(f"  tenth {i}: {t * 1e3:7.3f} ms per episode, RSS {m:8.1f} MB")
    print(f"  RSS growth second -> last tenth: {ge:+.1f} MB; episode time last/second tenth: {ce:.2f}x")
    return [("soak: vector env RSS growth (MB)", f"{gv:+.1f}", f"{cv:.2f}x time", "flat"),
            ("soak: reset RSS growth (MB)", f"{ge:+.1f}", f"{ce:.2f}x time", "flat")]  # fmt: skip


if __name__ == "__main__":
    main()
