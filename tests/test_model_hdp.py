"""Model-HDP (agents/model_hdp.py): the compiled batched kernel against its numpy statement, batch rows independent
of each other, the batched benchmark path equal to the serial one, the protocols, bad input, and a short seeded
learning run that must beat the PI loops on Zhangdong."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import wind_grid_envs  # noqa: F401
from agents import ModelHDP, PIBaseline
from agents import lq_core as L
from agents.lq_kernel import decide_batch, new_state
from agents.model_hdp import ModelHDPBatch
from agents.protocol import Protocol
from benchmarks.episodes import post_fault_metrics, run_episode
from benchmarks.jobs import Job, protocol_of, run_batch, run_job


def _plant(seed=0, n=4, m=2):
    """A stable random linear plant x' = A x + B u + w and a quadratic reward, for the kernel checks."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    a *= 0.9 / np.abs(np.linalg.eigvals(a)).max()
    b = rng.normal(size=(n, m))
    return rng, a, b


def test_compiled_kernel_matches_its_numpy_statement():
    """decide_batch and lq_core.model_hdp_learn/decide agree to rounding over 400 decisions of a linear plant
    (learning, the gate, the Riccati sweeps, the gain, the supervisor's counts)."""
    rng, a, b = _plant()
    n, m = b.shape
    hp = dict(gamma=0.95, r_ratio=1e-3, sweeps=3)
    st_c, st_n = new_state(1, n, m, 1e3, 0.1), new_state(1, n, m, 1e3, 0.1)
    x = rng.normal(size=n)
    u = np.zeros(m)
    out = np.zeros((1, m))
    for k in range(400):
        noise = rng.normal(0.0, 0.3, m)
        x1 = a @ x + b @ u + 0.01 * rng.normal(size=n)
        if k % 97 == 50:  # a "fault": a jump the innovation gate should reject
            x1 = x1 + 5.0
        r_sum = -float(x1 @ x1)
        learn = np.array([k > 0])
        decide_batch(np.array([True]), learn, x[None], u[None], np.array([r_sum]), x1[None], x1[None], noise[None],
                     *(st_c[f] for f in ("theta_m", "p_m", "err_ms", "n_err", "theta_r", "p_r", "mean_abs_r", "n_r",
                                         "p", "k", "counts", "gate_run")), hp["gamma"], hp["r_ratio"], hp["sweeps"],
                     3.0, True, 5, 9.9, True, out)  # fmt: skip
        if k > 0:
            L.model_hdp_learn(st_n, 0, x, u, r_sum, x1, 3.0, 9.9, True, 5)
        u_n = L.model_hdp_decide(st_n, 0, x1, noise, hp["gamma"], hp["r_ratio"], hp["sweeps"], True)
        np.testing.assert_allclose(out[0], u_n, rtol=1e-7, atol=1e-9)
        x, u = x1, out[0].copy()
    for f in ("theta_m", "p_m", "theta_r", "p", "k"):
        np.testing.assert_allclose(st_c[f], st_n[f], rtol=1e-6, atol=1e-8, err_msg=f)
    np.testing.assert_array_equal(st_c["counts"], st_n["counts"])
    assert st_c["counts"][0, 1] >= 3  # the jumps were gated
    # and it learnt the plant: the model's A, B within 5 % of the truth
    theta = st_c["theta_m"][0]
    assert np.abs(theta[:n].T - a).max() < 0.05 * np.abs(a).max()
    assert np.abs(theta[n : n + m].T - b).max() < 0.05 * np.abs(b).max()


def test_a_batch_row_equals_the_learner_alone():
    """Learner i of a batch of three (different seeds, one of them inactive for a while) is bit-identical to the
    same learner stepped alone."""
    obs_sp = spaces.Box(-10, 10, (4,), np.float32)
    act_sp = spaces.Box(-1, 1, (2,), np.float32)
    rng, a, b = _plant(1)
    seeds = [3, 4, 5]
    batch = ModelHDPBatch(obs_sp, act_sp, seeds)
    alone = [ModelHDPBatch(obs_sp, act_sp, [s]) for s in seeds]
    for _trial in range(2):
        batch.reset_trial()
        for al in alone:
            al.reset_trial()
        xs = rng.normal(size=(3, 4))
        r = np.zeros(3)
        for k in range(60):
            active = np.array([True, k % 7 != 3, True])
            u = batch.step(xs, r, False, active=active)
            for i, al in enumerate(alone):
                if active[i]:
                    ui = al.step(xs[i][None], r[i], False)[0]
                    np.testing.assert_array_equal(u[i], ui)
            xs = xs @ a.T + u.astype(float) @ b.T + 0.01 * rng.normal(size=(3, 4))
            r = -np.sum(xs**2, axis=1)
    for i, al in enumerate(alone):
        for f, v in batch.state.items():
            np.testing.assert_array_equal(v[i], al.state[f][0], err_msg=f)


@pytest.mark.slow
def test_batched_study_equals_the_serial_jobs(tmp_path):
    """run_batch over seeds 0 and 1 (vector env + batched learners) gives each seed's run_job result exactly."""
    jobs = [Job("model-hdp", "zhangdong", s) for s in (0, 1)]
    batched = run_batch(jobs, tmp_path / "batched", trace=False)
    serial = run_job(jobs[1], tmp_path / "serial", trace=False)
    assert batched[1]["metrics"]["cost"] == serial["metrics"]["cost"]
    assert batched[1]["steps_before"] == serial["steps_before"] == 40 * 525
    assert batched[0]["protocol"]["trials"] == 41


def test_protocols_are_stated_and_validated():
    assert protocol_of(Job("model-hdp", "zhangdong", 0)).trials == 41
    assert protocol_of(Job("grhdp", "zhangdong", 0)).trials == 2
    fam = Job("model-hdp", "zhangdong", 0, protocol="family")
    assert fam.key == "model-hdp__zhangdong__s0__family" and protocol_of(fam).training == "family"
    assert "random training family" in protocol_of(fam).describe()
    with pytest.raises(ValueError, match="protocol"):
        Job("pod", "zhangdong", 0, protocol="family")
    with pytest.raises(ValueError, match="trials"):
        Protocol(trials=0)
    with pytest.raises(ValueError, match="training"):
        Protocol(trials=3, training="elsewhere")


def test_bad_settings_and_observations_are_refused_by_name():
    env = gym.make("WindGrid/Zhangdong-v0")
    with pytest.raises(TypeError, match="hold"):
        ModelHDP(env, hold=5)
    with pytest.raises(ValueError, match="gamma"):
        ModelHDP(env, gamma=1.5)
    with pytest.raises(ValueError, match="hold_steps"):
        ModelHDP(env, hold_steps=0)
    with pytest.raises(ValueError, match="seed"):
        ModelHDP(env, seed=1.5)
    agent = ModelHDP(env, seed=0)
    with pytest.raises(ValueError, match="non-finite"):
        agent.step(np.full(6, np.nan, np.float32))
    with pytest.raises(ValueError, match="reward"):
        agent.step(np.zeros(6, np.float32), float("inf"))


def test_model_hdp_learns_to_beat_pi_on_zhangdong_in_three_trials():
    """Seed 0, two exploring trials and a noise-free third (the full protocol has 41): at least 20 % below the
    PI loops' post-fault cost (measured: -43 %, the full protocol -44 %; the POD -37 %), the same seed giving
    the same cost twice, and the innovation gate rejecting the fault's transitions."""
    env = gym.make("WindGrid/Zhangdong-v0")
    kind = env.unwrapped.kind
    pi = post_fault_metrics(kind, run_episode(env, PIBaseline(env), {"seed": 0}))["cost"]
    costs = []
    for _ in range(2):
        agent = ModelHDP(env, seed=0, explore_trials=2)
        for _trial in range(3):
            rec = run_episode(env, agent, {"seed": 0})
        costs.append(post_fault_metrics(kind, rec)["cost"])
    assert costs[0] == costs[1]
    assert costs[0] < 0.8 * pi, (costs[0], pi)
    assert agent.counts["gated"] > 0 and agent.counts["learnt"] > 200


@pytest.mark.parametrize(("cls", "bound"), [("LSHDP", 0.8), ("LSGrHDP", 0.95)])
def test_least_squares_model_free_agents_beat_pi_on_zhangdong_in_twenty_trials(cls, bound):
    """Seed 0, 19 exploring trials and a noise-free 20th: LS-HDP below 0.8 x PI (measured 0.671), LS-GrHDP below
    0.95 x PI (measured 0.896); the critic learnt from every held transition (no gate by default)."""
    import agents

    env = gym.make("WindGrid/Zhangdong-v1")
    kind = env.unwrapped.kind
    pi = post_fault_metrics(kind, run_episode(env, PIBaseline(env), {"seed": 0}))["cost"]
    agent = getattr(agents, cls)(env, seed=0, explore_trials=19)
    for _trial in range(20):
        rec = run_episode(env, agent, {"seed": 0})
    cost = post_fault_metrics(kind, rec)["cost"]
    assert cost < bound * pi, (cost, pi)
    assert agent.counts["learnt"] == 20 * 105 and agent.counts["gated"] == 0
