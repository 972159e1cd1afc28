"""The same seed gives bit-identical trajectories in separate processes and with 1 or 2 numba threads."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

SCRIPT = r"""
import hashlib, sys
import gymnasium as gym
import numpy as np
import wind_grid_envs
from agents import GrHDP

h = hashlib.sha256()
env = gym.make("WindGrid/TwoAreaRandom-v0")
agent = GrHDP(env, seed=3)
obs, _ = env.reset(seed=11)
reward, term = 0.0, False
for _ in range(150):
    a = agent.step(obs, reward, term)
    obs, reward, term, trunc, info = env.step(a)
    h.update(obs.tobytes()); h.update(np.float64(reward).tobytes()); h.update(a.tobytes())
    if term or trunc:
        obs, _ = env.reset()
venv = gym.make_vec("WindGrid/TwoArea-v0", num_envs=32, vectorization_mode="vector_entry_point")
obs, _ = venv.reset(seed=5)  # 32 systems: the threaded kernels
rng = np.random.default_rng(0)
for _ in range(60):
    obs, r, te, tr, _ = venv.step(rng.uniform(-1, 1, (32, 2)).astype(np.float32))
    h.update(obs.tobytes()); h.update(r.tobytes())
import numba
print(numba.get_num_threads(), h.hexdigest())
"""


def _digest(threads: int) -> tuple[int, str]:
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads), "OMP_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    n, digest = out.stdout.split()[-2:]
    return int(n), digest


@pytest.mark.slow
def test_same_seed_gives_bit_identical_trajectories_across_processes_and_thread_counts():
    one_a = _digest(1)
    one_b = _digest(1)
    two = _digest(2)
    assert one_a[0] == 1 and two[0] == 2
    assert one_a[1] == one_b[1], "two processes differ"
    assert one_a[1] == two[1], "1 and 2 numba threads differ"
