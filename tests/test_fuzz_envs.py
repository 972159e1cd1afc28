"""Property-based fuzzing of every env ID (hypothesis): random and adversarial actions, random scenario kwargs
within their documented ranges, random seeds. At least 10,000 env steps in the default run.

Invariants: only the documented exceptions (ValueError naming the element for a non-finite action); every
observation and reward finite and inside the observation Box; ``terminated`` whenever the engine reports an
unstable state, and then ``info["reason"]`` set; clipping counted in ``info["clipped"]``.
"""

from __future__ import annotations

import os

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wind_grid_envs  # noqa: F401

ENV_IDS = ["WindGrid/TwoArea-v0", "WindGrid/TwoAreaWeak-v0", "WindGrid/Zhangdong-v0", "WindGrid/TwoAreaRandom-v0",
           "WindGrid/ZhangdongRandom-v0"]  # fmt: skip
BUSES = {"WindGrid/TwoArea-v0": range(1, 13), "WindGrid/TwoAreaWeak-v0": range(1, 13),
         "WindGrid/Zhangdong-v0": range(1, 18)}  # fmt: skip
STEPS_PER_EXAMPLE = 160
#: 5 IDs x 14 x 160 = 11,200 steps by default; the fuzz soak sets more, e.g.
#: ``WIND_GRID_FUZZ_EXAMPLES=300 OMP_NUM_THREADS=1 python -m pytest tests/test_fuzz_envs.py`` (240,000 steps)
EXAMPLES_PER_ID = int(os.environ.get("WIND_GRID_FUZZ_EXAMPLES", "14"))
STEPS = {"count": 0, "terminated": 0, "clipped": 0}

#: actions: ordinary, boundary, just outside, extreme finite values
ACTION_VALUES = st.one_of(
    st.floats(-1.0, 1.0, allow_nan=False),
    st.sampled_from(
        [-1.0, 1.0, 0.0, -0.0, np.nextafter(1.0, 2.0), -np.nextafter(1.0, 2.0), 1e300, -1e300, 5e-324, 3.0, -7.5]
    ),  # fmt: skip
)


@st.composite
def env_kwargs(draw, env_id):
    kw = {
        "control_dt": draw(st.sampled_from([0.005, 0.01, 0.02, 0.04])),
        "delay_steps": draw(st.integers(0, 3)),
        "noise_std": draw(st.sampled_from([0.0, 0.0, 0.01, 0.1])),
        "dq_max_pu": draw(st.floats(0.01, 0.5)),
        "dv_max_pu": draw(st.floats(0.005, 0.1)),
    }
    if env_id in BUSES and draw(st.booleans()):
        kw["fault_bus"] = draw(st.sampled_from(list(BUSES[env_id])))
        kw["fault_duration_s"] = draw(st.floats(0.01, 0.4))
    return kw


def _check_step(env, obs, reward, term, trunc, info):
    assert obs.dtype == np.float32 and env.observation_space.contains(obs), obs
    assert np.isfinite(reward), reward
    status = int(env.unwrapped.core.sim.status[0])
    if status != 0:
        assert term, f"engine status {status} but not terminated"
    if term:
        assert info.get("reason"), info
    assert not (term and trunc)
    assert info["clipped"] in (0, 1, 2)


def _fuzz(env_id, data):
    kw = data.draw(env_kwargs(env_id), label="kwargs")
    env = gym.make(env_id, **kw)
    seed = data.draw(st.integers(0, 2**31 - 1), label="seed")
    obs, _ = env.reset(seed=seed)
    assert env.observation_space.contains(obs)
    n = env.action_space.shape[0]
    mode = data.draw(st.sampled_from(["random", "bang", "constant", "drawn"]), label="mode")
    rng = np.random.default_rng(seed)
    const = np.array(data.draw(st.lists(ACTION_VALUES, min_size=n, max_size=n)), np.float64)
    nan_at = data.draw(st.one_of(st.none(), st.integers(0, STEPS_PER_EXAMPLE - 1)), label="nan_at")
    for k in range(STEPS_PER_EXAMPLE):
        if mode == "random":
            a = rng.uniform(-1.5, 1.5, n)
        elif mode == "bang":
            a = np.where(rng.random(n) < 0.5, -1.0, 1.0) * (1.0 if k % 2 else 1e6)
        elif mode == "constant":
            a = const
        else:
            a = np.array(data.draw(st.lists(ACTION_VALUES, min_size=n, max_size=n)), np.float64)
        if nan_at == k:
            bad = a.astype(np.float64).copy()
            bad[n - 1] = np.nan if k % 2 else np.inf
            with pytest.raises(ValueError, match=rf"action\[{n - 1}\]"):
                env.step(bad)
        sent = a.astype(np.float32) if k % 3 and np.all(np.abs(a) < 3e38) else np.asarray(a, np.float64)
        obs, reward, term, trunc, info = env.step(sent)
        STEPS["count"] += 1
        _check_step(env, obs, reward, term, trunc, info)
        expect_clip = int(np.sum(np.abs(sent.astype(np.float64)) > 1.0))
        assert info["clipped"] == expect_clip, (a, info["clipped"])
        STEPS["terminated"] += int(term)
        STEPS["clipped"] += int(info["clipped"] > 0)
        if term or trunc:
            obs, _ = env.reset()
            assert env.observation_space.contains(obs)


@pytest.mark.parametrize("env_id", ENV_IDS)
@settings(max_examples=EXAMPLES_PER_ID, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])  # fmt: skip
@given(data=st.data())
def test_random_and_adversarial_use_keeps_every_invariant(env_id, data):
    _fuzz(env_id, data)


def test_the_fuzzing_ran_at_least_ten_thousand_steps():
    """Runs after the fuzz tests in file order (pytest keeps it); alone, it runs them itself."""
    if STEPS["count"] == 0:
        for env_id in ENV_IDS:
            test_random_and_adversarial_use_keeps_every_invariant(env_id)
    print(STEPS)
    assert STEPS["count"] >= 10_000, STEPS
    assert STEPS["clipped"] > 0, STEPS


def test_an_unstable_episode_under_extreme_actions_keeps_every_invariant():
    """The fuzzing reaches instability only by chance (0-4 terminations in 11,200 steps, depending on the
    draw); this fixes one: a 0.5 s fault (past the 0.29 s critical clearing time) with bang-bang 1e6 actions."""
    env = gym.make("WindGrid/TwoArea-v0", fault_duration_s=0.5, dq_max_pu=0.5)
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(1)
    for _ in range(400):
        a = np.where(rng.random(2) < 0.5, -1e6, 1e6)
        obs, reward, term, trunc, info = env.step(a)
        _check_step(env, obs, reward, term, trunc, info)
        assert info["clipped"] == 2
        if term:
            assert "loss of synchronism" in info["reason"] or "collapse" in info["reason"], info["reason"]
            return
    pytest.fail("a 0.5 s fault with bang-bang actions did not lose stability")
