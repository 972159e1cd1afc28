"""GrHDP, HDP and the PI baseline (issue 5, the parts that hold)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import wind_grid_envs  # noqa: F401
from agents import HDP, CheckpointError, GrHDP, PIBaseline
from agents import adp_kernel as K

OBS = spaces.Box(-10, 10, (9,), np.float32)
ACT = spaces.Box(-1, 1, (2,), np.float32)


@pytest.mark.parametrize("cls", [GrHDP, HDP])
def test_eq7_gradients_match_central_finite_differences(cls):
    ag = cls(observation_space=OBS, action_space=ACT, seed=3, init_range=0.8)
    x = np.random.default_rng(0).uniform(-1, 1, 9)
    w = ag.w
    names = ["wc1", "wc2", "wf1", "wf2", "wa1", "wa2"]
    grads = dict(zip(names, K.grad_j(*(w[n] for n in ("wa1", "wa2", "wf1", "wf2", "wc1", "wc2")), x, ag.uses_reference),
                     strict=True))  # fmt: skip
    nets = ["wc1", "wc2", "wa1", "wa2"] + (["wf1", "wf2"] if ag.uses_reference else [])
    for name in nets:
        fd = np.zeros_like(w[name])
        for idx in np.ndindex(w[name].shape):
            keep = w[name][idx]
            vals = []
            for d in (1e-6, -1e-6):
                w[name][idx] = keep + d
                vals.append(K.evaluate(w["wa1"], w["wa2"], w["wf1"], w["wf2"], w["wc1"], w["wc2"], x,
                                       ag.uses_reference)[2])  # fmt: skip
            w[name][idx] = keep
            fd[idx] = (vals[0] - vals[1]) / 2e-6
        rel = np.max(np.abs(grads[name] - fd)) / np.max(np.abs(fd))
        print(f"{cls.__name__} {name}: max relative difference {rel:.1e}")
        assert rel < 1e-6


def _drive(agent, n=40, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        out.append(agent.step(rng.normal(0, 0.5, 9), -abs(rng.normal()), False))
    return np.array(out)


@pytest.mark.parametrize("cls", [GrHDP, HDP])
def test_same_seed_gives_the_same_actions(cls):
    a = _drive(cls(observation_space=OBS, action_space=ACT, seed=5))
    b = _drive(cls(observation_space=OBS, action_space=ACT, seed=5))
    c = _drive(cls(observation_space=OBS, action_space=ACT, seed=6))
    assert np.array_equal(a, b) and not np.array_equal(a, c)


@pytest.mark.parametrize("cls", [GrHDP, HDP])
def test_save_load_reproduces_predict_step_and_schedule_state(cls, tmp_path):
    ag = cls(observation_space=OBS, action_space=ACT, seed=2)
    _drive(ag, 23)
    p = tmp_path / "agent.ckpt"
    ag.save(p)
    other = cls.load(p)
    assert other.num_timesteps == ag.num_timesteps and other.trial == ag.trial
    assert other.learning_rates() == ag.learning_rates()
    x = np.linspace(-1, 1, 9)
    assert np.array_equal(other.predict(x)[0], ag.predict(x)[0])
    assert np.array_equal(_drive(other, 10, seed=9), _drive(ag, 10, seed=9))
    assert all(np.array_equal(other.w[k], ag.w[k]) for k in ag.w)


def test_corrupt_truncated_and_wrong_version_checkpoints_fail_loudly(tmp_path):
    ag = GrHDP(observation_space=OBS, action_space=ACT, seed=1)
    p = tmp_path / "a.ckpt"
    ag.save(p)
    blob = bytearray(p.read_bytes())
    (tmp_path / "trunc.ckpt").write_bytes(blob[: len(blob) // 2])
    with pytest.raises(CheckpointError, match="corrupt|truncated"):
        GrHDP.load(tmp_path / "trunc.ckpt")
    flipped = bytearray(blob)
    flipped[-20] ^= 0x01
    (tmp_path / "flip.ckpt").write_bytes(bytes(flipped))
    with pytest.raises(CheckpointError, match="checksum"):
        GrHDP.load(tmp_path / "flip.ckpt")
    text = bytes(blob).replace(b'"version": 1', b'"version": 9')
    (tmp_path / "v9.ckpt").write_bytes(text)
    with pytest.raises(CheckpointError, match="format version 9"):
        GrHDP.load(tmp_path / "v9.ckpt")
    with pytest.raises(CheckpointError, match="holds a grhdp agent"):
        HDP.load(p)


def test_discrete_spaces_get_a_type_error_and_any_box_dimensions_work():
    with pytest.raises(TypeError, match="Box action space"):
        GrHDP(observation_space=OBS, action_space=spaces.Discrete(3))
    with pytest.raises(TypeError, match="Box observation space"):
        HDP(observation_space=spaces.Discrete(4), action_space=ACT)
    ag = GrHDP(observation_space=spaces.Box(-1, 1, (3, 2)), action_space=spaces.Box(0, 5, (3,)), seed=0)
    a = ag.step(np.zeros((3, 2)), 0.0)
    a = ag.step(np.ones((3, 2)), -1.0)
    assert a.shape == (3,) and np.all((a >= 0) & (a <= 5))


def test_learning_rates_follow_the_published_schedule():
    ag = GrHDP(observation_space=OBS, action_space=ACT, seed=0)
    seen = []
    for t in range(40):
        ag.num_timesteps = t
        seen.append(ag.learning_rates()[0])
    assert seen[0] == 0.3 and seen[4] == 0.3 and seen[5] == pytest.approx(0.25) and seen[-1] == 0.001


def test_agents_run_online_on_the_env_and_the_pi_baseline_is_zero():
    env = gym.make("WindGrid/TwoArea-v0")
    pi = PIBaseline(env)
    assert np.array_equal(pi.step(np.zeros(9), 0.0), np.zeros(2, np.float32))
    ag = GrHDP(env, seed=0).learn(60)
    assert ag.trial == 1 and ag.num_timesteps >= 59
    assert ag.last_counts.sum() > 0


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_sb3_training_command_writes_model_logs_and_evaluation(algo, tmp_path):
    import json

    from agents.train_sb3 import load_hyperparams, train

    assert load_hyperparams(algo, "WindGrid/TwoAreaRandom-v0")["policy"] == "MlpPolicy"
    res = train(algo, "WindGrid/TwoAreaRandom-v0", tmp_path, timesteps=512 if algo == "ppo" else 300)
    assert (tmp_path / "model.zip").exists() and (tmp_path / "progress.csv").exists()
    saved = json.loads((tmp_path / "evaluation.json").read_text())
    assert saved["timesteps"] == res["timesteps"]
    assert np.isfinite(saved["post_fault_cost_trained"]) and saved["post_fault_cost_pi"] == pytest.approx(
        41.387, abs=0.01
    )


def _post_fault_cost(env, agent) -> float:
    """One online trial on the paper scenario: sum of -r over the steps that end after the fault is applied."""
    obs, _ = env.reset(seed=0)
    agent.reset_trial()
    t_fault = env.unwrapped.core.t_start + 0.5
    reward, term, cost = 0.0, False, 0.0
    while True:
        obs, reward, term, trunc, info = env.step(agent.step(obs, reward, term))
        if info["t"] > t_fault:
            cost -= reward
        if term or trunc:
            agent.step(obs, reward, term)
            return cost


def test_grhdp_trial_2_beats_the_pi_baseline_on_scenario_i_in_the_median_over_seeds():
    """Paper Sec. III-C: trial 1 from random weights, trial 2 carries them on. The published hyperparameters,
    seeds 0-7 (every one of them, none picked): the median trial-2 cost is below the PI-only cost.

    Seen when written (dq_max_pu 0.1, dv_max_pu 0.02): PI 41.39; GrHDP trial 2 per seed 44.6 39.3 39.6 43.5 39.0
    44.9 39.9 38.9 (median 39.75, 5 of 8 below PI; trial 1 median 42.8). The gain is not reliable per seed: the
    test states the median, not every seed (see the issue notes).
    """
    env = gym.make("WindGrid/TwoArea-v0")
    pi = _post_fault_cost(env, PIBaseline(env))
    trial1, trial2 = [], []
    for seed in range(8):
        agent = GrHDP(env, seed=seed)
        trial1.append(_post_fault_cost(env, agent))
        trial2.append(_post_fault_cost(env, agent))
    print(f"PI {pi:.2f}; GrHDP trial 1 {np.round(trial1, 2)}; trial 2 {np.round(trial2, 2)}")
    assert pi == pytest.approx(41.39, abs=0.01)
    assert np.median(trial2) < pi, (pi, trial2)
    assert np.median(trial2) < np.median(trial1)  # trial 2 learnt from trial 1
