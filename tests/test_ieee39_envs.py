"""WindGrid/IEEE39Wind-v0 and its random family, the per-farm PettingZoo env (issue 16 item 5)."""

import gymnasium as gym
import numpy as np
import pytest

import wind_grid_envs  # noqa: F401  (registers the ids)
from wind_grid_envs.envs.core import reward_from_info
from wind_grid_envs.envs.scenarios import IEEE39_WIND_RANDOM

ID, RANDOM_ID = "WindGrid/IEEE39Wind-v0", "WindGrid/IEEE39WindRandom-v0"


def _episode(env, actions, seed=0, steps=None):
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, info)]
    for k in range(steps or 10**6):
        obs, r, term, trunc, info = env.step(actions(k))
        out.append((obs, r, info))
        if term or trunc:
            break
    return out


def test_spaces_are_three_farm_actions_and_eight_signals_at_three_lags():
    env = gym.make(ID)
    assert env.action_space.shape == (3,) and env.observation_space.shape == (24,)
    obs, info = env.reset(seed=0)
    assert env.unwrapped.kind == "ieee39_wind" and info["t"] == 0.5
    assert np.all(obs == 0.0)  # deviations from the pre-fault steady state
    # three farms at about 248 MW each (300 x 1.5 MW at 11 m/s), the tie powers of the pre-fault flow
    for j in (1, 2, 3):
        assert 240.0 < info[f"p_w{j}_mw"] < 255.0
    assert info["p_tie_mw"] < -400.0 and info["p_g10_mw"] > 0.0


def test_zero_action_runs_the_episode_to_its_time_limit_and_the_fault_is_felt():
    steps = _episode(gym.make(ID), lambda k: np.zeros(3, np.float32))
    assert len(steps) - 1 == 525  # 0.5 s before the fault, 10 s after, 20 ms steps
    v1 = np.array([s[2]["v_w1_pu"] for s in steps])
    assert v1.min() < 0.8 * v1[0]  # the bus-16 fault at 1.0 s depresses the farms' voltage
    assert abs(v1[-1] - v1[0]) < 0.01  # and the system recovers


def test_each_action_drives_its_own_farms_reactive_power():
    base = _episode(gym.make(ID), lambda k: np.zeros(3, np.float32), steps=10)
    push = _episode(gym.make(ID), lambda k: np.array([0.0, 1.0, 0.0], np.float32), steps=10)
    info0, info1 = base[-1][2], push[-1][2]
    assert info1["dq_ref_w2_pu"] == pytest.approx(0.1) and info1["dq_ref_w1_pu"] == 0.0
    assert info1["q_w2_mvar"] - info0["q_w2_mvar"] > 20.0  # 0.1 pu of 500 MVA, before the fault
    assert abs(info1["q_w1_mvar"] - info0["q_w1_mvar"]) < 0.2 * (info1["q_w2_mvar"] - info0["q_w2_mvar"])


def test_reward_equals_the_wide_area_equation_recomputed_from_info():
    rng = np.random.default_rng(0)
    steps = _episode(gym.make(ID), lambda k: rng.uniform(-1, 1, 3).astype(np.float32), steps=80)
    infos = [s[2] for s in steps[1:]]
    for k in range(1, len(infos)):
        assert steps[k + 1][1] == pytest.approx(reward_from_info("ieee39_wind", infos[: k + 1]), rel=1e-9, abs=1e-12)


def test_same_seed_gives_identical_episodes_and_the_vector_env_agrees():
    rng_a = np.random.default_rng(3)
    acts = [rng_a.uniform(-1, 1, 3).astype(np.float32) for _ in range(40)]
    a = _episode(gym.make(RANDOM_ID), lambda k: acts[k], seed=7, steps=40)
    b = _episode(gym.make(RANDOM_ID), lambda k: acts[k], seed=7, steps=40)
    assert all(np.array_equal(x[0], y[0]) and x[1] == y[1] for x, y in zip(a, b, strict=True))
    venv = gym.make_vec(RANDOM_ID, num_envs=2, vectorization_mode="vector_entry_point")
    obs, _ = venv.reset(seed=7)
    assert np.array_equal(obs[0], a[0][0])
    for k in range(40):
        obs, r, term, trunc, _ = venv.step(np.stack([acts[k], acts[k]]))
        assert np.array_equal(obs[0], a[k + 1][0]) and r[0] == a[k + 1][1]


def test_random_family_keeps_its_test_split_out_of_training():
    train, test = IEEE39_WIND_RANDOM.split("train"), IEEE39_WIND_RANDOM.split("test")
    assert len(test) == 8 and not set(train) & set(test) and set(test) <= set(IEEE39_WIND_RANDOM.all())
    env = gym.make(RANDOM_ID, split="test")
    _, info = env.reset(seed=0, options={"scenario_index": 2})
    assert info["scenario"].startswith("3ph fault at bus 26 for 100 ms, trip 'Line_32'")


def test_pettingzoo_env_has_one_agent_per_farm_and_passes_the_api_tests():
    pz_test = pytest.importorskip("pettingzoo.test")  # the marl extra; the dev extra has it
    from wind_grid_envs import marl

    env = marl.ieee39_parallel_env()
    pz_test.parallel_api_test(env, num_cycles=20)
    pz_test.api_test(marl.ieee39_env(), num_cycles=5)
    obs, _ = env.reset(seed=0)
    assert sorted(obs) == ["farm_1", "farm_2", "farm_3"] and all(o.shape == (12,) for o in obs.values())
    single = gym.make(ID)
    s_obs, _ = single.reset(seed=0)
    act = {"farm_1": np.array([0.5], np.float32), "farm_2": np.array([-0.2], np.float32),
           "farm_3": np.array([1.0], np.float32)}  # fmt: skip
    obs, rew, *_ = env.step(act)
    s_obs, s_r, *_ = single.step(np.array([0.5, -0.2, 1.0], np.float32))
    assert all(r == s_r for r in rew.values())  # a shared team reward
    assert np.array_equal(obs["farm_2"], s_obs[[6, 7, 8, 9, 10, 11, 18, 19, 20, 21, 22, 23]])
    assert isinstance(marl.ieee39_raw_env(), object)


def test_pod_design_for_the_three_farms_reproduces_the_settings_and_damps_the_inter_area_mode():
    """benchmarks/tune_pod.py's three channels (dP_G10 -> each farm's Delta Q_ref, one at a time with the others
    in place) equal agents/pod_settings.toml [ieee39], and the sampled closed loop takes the 0.649 Hz mode from
    17.8 % to 25 %."""
    from agents.linear_control import closed_loop_mode, damping
    from agents.pod import action_unit_channels, channel_from_settings, load_settings
    from benchmarks.tune_pod import tune

    r = tune("ieee39")
    table = load_settings()["ieee39"]
    assert [ch["output"] for ch in table["channel"]] == ["dq_ref_w1", "dq_ref_w2", "dq_ref_w3"]
    for ch, (p, j, _i, _s) in zip(table["channel"], r["chans"], strict=True):
        _, _, q = channel_from_settings(ch)
        lim = r["limits"][j]
        assert np.allclose((p.gain * lim, p.t1_s, p.t2_s, p.limit * lim), (q.gain, q.t1_s, q.t2_s, q.limit), rtol=1e-4)
    env = gym.make(ID).unwrapped
    lm = env.linear_model()
    chans = action_unit_channels("ieee39", lm.output_names, env.action_limits_pu)
    lam0 = complex(*table["mode_open"])
    assert abs(damping(lam0) - 0.178) < 0.001
    assert damping(closed_loop_mode(lm, chans, lam0, env.control_dt)) >= 0.25 - 1e-6


def test_independent_grhdp_learners_run_the_episode_and_report_the_wide_area_metrics(tmp_path):
    """One GrHDP per farm (agents/independent.py) through the benchmark's job runner: trial 2 of the online
    protocol is reported, with the ieee39_wind metrics."""
    from benchmarks.jobs import Job, run_job

    res = run_job(Job("grhdp", "ieee39", 0), tmp_path)
    m = res["metrics"]
    assert res["kind"] == "ieee39_wind" and m["stable"] and np.isfinite(m["cost"])
    for key in ("p_tie_peak_dev_pu", "p_g10_mode_damping", "delta_max_swing_rad", "v_farm_min_fault_pu",
                "i_rotor_peak_pu"):  # fmt: skip
        assert np.isfinite(m[key]), key
    assert res["steps_before"] == 525  # trial 1's steps
    again = run_job(Job("grhdp", "ieee39", 0), tmp_path / "again")
    assert again["metrics"]["cost"] == m["cost"]  # deterministic for a seed
