"""Gymnasium, SB3 and PettingZoo environments."""

import re

import gymnasium as gym
import numpy as np
import pytest

import wind_grid_envs  # noqa: F401  (registers the ids)
from wind_grid_envs import ENV_IDS
from wind_grid_envs.envs.core import reward_from_info
from wind_grid_envs.envs.scenarios import TWO_AREA_RANDOM, ZHANGDONG_RANDOM
from wind_grid_envs.sim import Simulation

ALL_IDS = list(ENV_IDS)


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_gymnasium_env_checker_passes(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_sb3_env_checker_passes(env_id):
    from stable_baselines3.common.env_checker import check_env

    check_env(gym.make(env_id).unwrapped, warn=False)


def test_fresh_interpreter_can_make_by_module_prefixed_id():
    import subprocess
    import sys

    code = (
        "import gymnasium as gym; e = gym.make('wind_grid_envs:WindGrid/TwoArea-v0'); print(e.reset(seed=1)[0].shape)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "(9,)"


def test_pettingzoo_api_tests_pass():
    from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test
    from pettingzoo.utils.conversions import parallel_to_aec

    from wind_grid_envs.marl import parallel_env

    parallel_api_test(parallel_env(), num_cycles=60)
    parallel_seed_test(lambda: parallel_env(noise_std=0.01), num_cycles=30)
    api_test(parallel_to_aec(parallel_env()), num_cycles=30)


def _rollout(env, seed, n, rng_seed=7):
    rng = np.random.default_rng(rng_seed)
    obs, info = env.reset(seed=seed)
    out = [obs]
    for _ in range(n):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out.append(np.append(obs, r))
        if term or trunc:
            break
    return np.concatenate(out)


def test_same_seed_gives_identical_trajectories():
    a = _rollout(gym.make("WindGrid/TwoAreaRandom-v0", noise_std=0.01), 3, 120)
    b = _rollout(gym.make("WindGrid/TwoAreaRandom-v0", noise_std=0.01), 3, 120)
    c = _rollout(gym.make("WindGrid/TwoAreaRandom-v0", noise_std=0.01), 4, 120)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("env_id", ["WindGrid/TwoAreaRandom-v0", "WindGrid/Zhangdong-v0"])
def test_make_vec_equals_n_single_envs_with_consecutive_seeds(env_id):
    n, seed, steps = 3, 11, 60
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", noise_std=0.005)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1.2, 1.2, (steps, n) + venv.single_action_space.shape)
    vo, _ = venv.reset(seed=seed)
    v_obs, v_rew = [vo], []
    for k in range(steps):
        o, r, term, trunc, _ = venv.step(acts[k])
        v_obs.append(o)
        v_rew.append(r)
    for i in range(n):
        env = gym.make(env_id, noise_std=0.005)
        o, _ = env.reset(seed=seed + i)
        assert np.array_equal(o, v_obs[0][i])
        for k in range(steps):
            o, r, term, trunc, _ = env.step(acts[k, i])
            assert np.array_equal(o, v_obs[k + 1][i]), (i, k)
            assert r == v_rew[k][i]


def test_vector_env_autoresets_in_next_step_and_same_step_modes():
    for mode in ("NextStep", "SameStep"):
        venv = gym.make_vec("WindGrid/TwoArea-v0", num_envs=2, vectorization_mode="vector_entry_point",
                            autoreset_mode=mode)  # fmt: skip
        venv.reset(seed=0)
        assert venv.metadata["autoreset_mode"].value == mode
        n_ep = venv.core.n_steps
        for _ in range(n_ep):
            o, r, term, trunc, info = venv.step(np.zeros((2, 2)))
        assert trunc.all()
        if mode == "SameStep":
            assert info["_final_obs"].all() and info["final_obs"][0].shape == (9,)
            assert np.all(o == 0.0)  # already reset
        o, r, term, trunc, info = venv.step(np.zeros((2, 2)))
        if mode == "NextStep":
            assert np.all(o == 0.0) and np.all(r == 0.0) and not trunc.any()


def test_vector_env_after_an_autoreset_equals_a_single_env_reset_then():
    """NEXT_STEP: the reset step's info is the reset state's, and the next episode (measurement noise included)
    is the single env's after its reset; SAME_STEP's final_info is Gymnasium's dict of masked arrays."""
    from wind_grid_envs.envs.grid_env import WindGridEnv
    from wind_grid_envs.envs.vector import WindGridVectorEnv

    n_ep = 4
    acts = np.random.default_rng(0).uniform(-1, 1, (2 * n_ep + 2, 1, 2))
    venv = WindGridVectorEnv(num_envs=1, max_episode_steps=n_ep, scenario="two_area_1", noise_std=0.01)
    _, info0 = venv.reset(seed=3)
    for k in range(n_ep):
        venv.step(acts[k])
    o_reset, _, _, _, info = venv.step(acts[n_ep])  # the reset step
    single = gym.wrappers.TimeLimit(WindGridEnv(scenario="two_area_1", noise_std=0.01), n_ep)
    single.reset(seed=3)
    for k in range(n_ep):
        single.step(acts[k, 0])
    s_reset, s_info = single.reset()
    assert np.array_equal(o_reset[0], s_reset) and info["p12_mw"][0] == s_info["p12_mw"] and info["clipped"][0] == 0
    assert info["_p12_mw"].all() and info0["scenario"][0] == s_info["scenario"] and info0["_scenario"].all()
    for k in range(n_ep + 1, 2 * n_ep + 1):
        assert np.array_equal(venv.step(acts[k])[0][0], single.step(acts[k, 0])[0])
    same = gym.wrappers.vector.DictInfoToList(WindGridVectorEnv(num_envs=2, max_episode_steps=2,
                                                                autoreset_mode="SameStep"))  # fmt: skip
    same.reset(seed=0)
    same.step(np.zeros((2, 2)))
    _, _, _, trunc, infos = same.step(np.zeros((2, 2)))
    core = same.env.core
    assert trunc.all() and infos[1]["final_info"]["t"] == pytest.approx(core.t_start + 2 * core.dt)  # its last t


def test_vector_env_refuses_actions_not_shaped_as_its_action_space():
    venv = gym.make_vec("WindGrid/TwoArea-v0", num_envs=3, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    for bad in (np.zeros((2, 3)), np.zeros(6), np.zeros((1, 6)), np.zeros((3, 2), complex), np.zeros((3, 2), bool)):
        with pytest.raises(ValueError, match="actions must"):
            venv.step(bad)
    venv.step(np.zeros((3, 2), np.int64))  # integers are numbers


def test_zero_action_reproduces_the_engines_pi_only_trajectory():
    env = gym.make("WindGrid/TwoArea-v1").unwrapped
    env.reset(seed=0)
    infos = []
    for _ in range(100):
        infos.append(env.step(np.zeros(2))[4])
    system = env.scenario.system()
    sim = Simulation(system, events=system.scenario_events)
    sim.reset(env.core.t_start)
    t = np.array([i["t"] for i in infos])
    cols = sim.run(t[-1], t_eval=t).columns()
    # at an event instant the env observes the post-event network (what the next interval starts from), a
    # trajectory records the pre-event sample (ANDES convention): compare everywhere else
    ev_times = [e.t_on_s for e in system.scenario_events] + [e.t_off_s for e in system.scenario_events]
    keep = ~np.isin(np.round(t, 9), np.round(ev_times, 9))
    assert keep.sum() == len(t) - 2
    p12 = cols["P_tie_area1to2_total"] * system.case.base_mva
    assert np.allclose(np.array([i["p12_mw"] for i in infos])[keep], p12[keep], rtol=0, atol=1e-9)
    assert np.allclose(np.array([i["v_wind_pu"] for i in infos])[keep], cols["V_W1"][keep], rtol=0, atol=1e-12)
    q = np.array([i["q_statcom_mvar"] for i in infos])
    assert np.allclose(q[keep], cols["Q_S1"][keep] * system.case.base_mva, atol=1e-9)
    assert infos[t.tolist().index(5.0)]["v_wind_pu"] < 0.6  # the fault is visible at its own instant


@pytest.mark.parametrize("env_id", ["WindGrid/TwoArea-v0", "WindGrid/Zhangdong-v0"])
def test_reward_equals_paper_equation_recomputed_from_info(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    hist = []
    for _ in range(80):
        _, r, term, trunc, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        hist.append(info)
        assert r == pytest.approx(reward_from_info(env.kind, hist), rel=1e-9, abs=1e-12)
        assert r <= 0.0


def test_ppo_runs_2000_steps_on_the_sb3_adapter():
    import torch
    from stable_baselines3 import PPO

    from wind_grid_envs.sb3 import VecEnvAdapter

    torch.set_num_threads(1)
    venv = VecEnvAdapter("WindGrid/TwoAreaRandom-v0", num_envs=4, seed=0)
    model = PPO("MlpPolicy", venv, n_steps=128, batch_size=128, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=2000)
    assert model.num_timesteps >= 2000
    act, _ = model.predict(venv.reset(), deterministic=True)
    assert act.shape == (4, 2) and np.all(np.isfinite(act))


def test_sb3_adapter_fills_terminal_observation_and_time_limit_flag():
    from wind_grid_envs.sb3 import VecEnvAdapter

    venv = VecEnvAdapter("WindGrid/TwoArea-v0", num_envs=2, seed=0)
    venv.reset()
    n = venv.venv.core.n_steps
    for _ in range(n):
        venv.step_async(np.zeros((2, 2)))
        obs, rew, done, infos = venv.step_wait()
    assert done.all()
    assert all(i["TimeLimit.truncated"] for i in infos)
    assert infos[0]["terminal_observation"].shape == (9,)


@pytest.mark.parametrize("dist", [TWO_AREA_RANDOM, ZHANGDONG_RANDOM])
def test_test_split_never_appears_in_training_samples(dist):
    test = set(dist.split("test"))
    train = dist.split("train")
    assert test and not (test & set(train))
    assert test <= set(dist.all())
    rng = np.random.default_rng(0)
    names_test = {dist.scenario(c).name for c in test}
    for _ in range(3000):
        assert dist.sample(rng, "train").name not in names_test


def test_random_env_test_split_samples_only_the_fixed_list():
    env = gym.make("WindGrid/TwoAreaRandom-v0", split="test").unwrapped
    names = {TWO_AREA_RANDOM.scenario(c).name for c in TWO_AREA_RANDOM.split("test")}
    for s in range(10):
        env.reset(seed=s)
        assert env.scenario.name in names


def test_non_finite_action_raises_naming_the_element():
    env = gym.make("WindGrid/TwoArea-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action\[1\] is nan"):
        env.step(np.array([0.0, np.nan]))


def test_out_of_range_action_is_clipped_and_counted():
    env = gym.make("WindGrid/TwoArea-v0")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([3.0, -0.5]))
    assert info["clipped"] == 1
    assert info["dq_ref_pu"] == pytest.approx(0.1)  # the default dq_max_pu


BAD_KWARGS = [
    ({"nonsense": 1}, TypeError),
    ({"fault_bus": 99}, ValueError),
    ({"fault_duration_s": -0.1}, ValueError),
    ({"fault_bus": 9.7}, ValueError),  # not truncated to bus 9
    ({"fault_bus": True}, ValueError),
    ({"fault_duration_s": True}, ValueError),
    ({"fault_duration_s": "0.1"}, ValueError),
    ({"control_dt": 0.0}, ValueError),
    ({"control_dt": 0.021}, ValueError),
    ({"render_mode": "ansi"}, ValueError),
]


@pytest.mark.parametrize("kwargs,err", BAD_KWARGS)
def test_bad_kwargs_raise_at_make_time(kwargs, err):
    with pytest.raises(err):
        gym.make("WindGrid/TwoArea-v0", **kwargs)


def test_a_changed_fault_duration_keeps_the_fault_resistance_and_its_line_trip():
    from wind_grid_envs.sim.network.events import BusFault, LineTrip

    env = gym.make("WindGrid/Zhangdong-v0", fault_duration_s=0.12)
    fault, trip = env.unwrapped.scenario.events()
    assert fault == BusFault(13, 30.0, 30.12, 0.0, 0.0, "ohm", "1phg") and trip == LineTrip("L12-13a", 30.12)
    moved = gym.make("WindGrid/Zhangdong-v0", fault_bus=12).unwrapped.scenario
    assert [type(e) for e in moved.events()] == [BusFault]  # the tripped line was bus 13's
    assert moved.name.endswith("(fault moved: bus 12, 0.15 s)")
    ev = gym.make("WindGrid/TwoArea-v0", fault_duration_s=0.2).unwrapped.scenario.events()
    assert ev == [BusFault(9, 5.0, 5.2, 0.01, 0.0, "ohm", "3ph")]
    with pytest.raises(ValueError, match="not to 'two_area_random'"):  # each reset draws its own fault
        gym.make("WindGrid/TwoAreaRandom-v0", fault_bus=9)


def test_a_divergence_terminates_with_a_reason_and_finite_observations():
    env = gym.make("WindGrid/TwoArea-v0", fault_bus=9, fault_duration_s=1.5)
    obs, _ = env.reset(seed=0)
    for _ in range(600):
        obs, r, term, trunc, info = env.step(np.zeros(2))
        assert np.all(np.isfinite(obs)) and np.isfinite(r)
        if term or trunc:
            break
    assert term and "loss of synchronism" in info["reason"]


def test_render_returns_an_rgb_frame_of_the_traces():
    env = gym.make("WindGrid/TwoArea-v0", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(40):
        env.step(np.array([0.2, -0.1]))
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8 and frame.std() > 0


def test_parallel_env_is_registered_with_pettingzoo():
    import pettingzoo

    from wind_grid_envs import marl

    assert marl.register()  # PettingZoo 1.27 (the pinned minimum in the dev extra has register/make)
    env = pettingzoo.make("parallel", "WindGrid/TwoArea-v1")
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"wind_farm", "statcom"}
    assert env.unwrapped.env.core.sim.coarse_step_multiple == 2  # -v1: the case's step schedule
    old = pettingzoo.make("parallel", "WindGrid/TwoArea-v0")  # -v0: uniform steps, as first published
    assert old.unwrapped.env.core.sim.coarse_step_multiple == 1


def test_communication_delay_applies_each_action_after_the_set_number_of_steps():
    env = gym.make("WindGrid/TwoArea-v0", delay_steps=2)
    env.reset(seed=0)
    applied = []
    for k in range(6):
        _, _, _, _, info = env.step(np.array([0.1 * (k + 1), 0.0]))
        applied.append(info["dq_ref_pu"] / 0.1)  # the default dq_max_pu
    assert np.allclose(applied, [0.0, 0.0, 0.1, 0.2, 0.3, 0.4])


def test_vector_env_info_equals_the_single_envs_info():
    venv = gym.make_vec("WindGrid/TwoArea-v0", num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    env = gym.make("WindGrid/TwoArea-v0")
    env.reset(seed=0)
    for _ in range(30):
        _, _, _, _, vinfo = venv.step(np.full((2, 2), 0.3))
        _, _, _, _, info = env.step(np.full(2, 0.3))
    for k, v in info.items():
        if k in ("ref", "reason"):
            continue
        assert vinfo[k][0] == pytest.approx(v, rel=1e-12, abs=1e-12), k


def test_reset_scenario_index_picks_the_split_in_order_and_refuses_bad_indices():
    env = gym.make("WindGrid/TwoAreaRandom-v0", split="test")
    names = [env.reset(seed=0, options={"scenario_index": k})[1]["scenario"] for k in range(8)]
    assert names == [TWO_AREA_RANDOM.scenario(c).name for c in TWO_AREA_RANDOM.split("test")]
    for bad in (8, -1, True, 1.0):
        with pytest.raises(ValueError, match="scenario_index"):
            env.reset(options={"scenario_index": bad})
    with pytest.raises(ValueError, match="random envs only"):
        gym.make("WindGrid/TwoArea-v0").reset(options={"scenario_index": 0})


@pytest.mark.parametrize("options", [{"scenario_idx": 3}, {"scenario_index": 0, "seed": 1}])
def test_reset_refuses_unknown_option_keys_by_name(options):
    bad = (set(options) - {"scenario_index"}).pop()
    env = gym.make("WindGrid/TwoAreaRandom-v0", split="test")
    with pytest.raises(ValueError, match=f"'{bad}'"):
        env.reset(options=options)
    venv = gym.make_vec("WindGrid/TwoAreaRandom-v0", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match=f"'{bad}'"):
        venv.reset(options=options)


def test_vector_reset_takes_the_scenario_index_option_as_the_single_env_does():
    venv = gym.make_vec("WindGrid/TwoAreaRandom-v0", num_envs=3, vectorization_mode="vector_entry_point",
                        split="test")  # fmt: skip
    names = [TWO_AREA_RANDOM.scenario(c).name for c in TWO_AREA_RANDOM.split("test")]
    venv.reset(seed=0, options={"scenario_index": 4})
    assert [e.scenario.name for e in venv.envs] == [names[4]] * 3
    obs, _ = venv.reset(seed=0, options={"scenario_index": [2, 0, 7]})
    assert [e.scenario.name for e in venv.envs] == [names[2], names[0], names[7]]
    env = gym.make("WindGrid/TwoAreaRandom-v0", split="test")
    step = venv.step(np.full((3, 2), 0.5))[0]
    for i, k in enumerate((2, 0, 7)):  # sub-env i equals a single env on the same scenario, seeded seed + i
        o, _ = env.reset(seed=i, options={"scenario_index": k})
        assert np.array_equal(o, obs[i])
        assert np.array_equal(env.step(np.full(2, 0.5))[0], step[i])
    with pytest.raises(ValueError, match="scenario_index"):
        venv.reset(options={"scenario_index": [0, 1]})
    with pytest.raises(ValueError, match="scenario_index"):
        venv.reset(options={"scenario_index": 8})


def test_vector_reset_refuses_a_seed_list_of_the_wrong_length():
    venv = gym.make_vec("WindGrid/TwoArea-v0", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="3 seeds for 2 sub-envs"):
        venv.reset(seed=[1, 2, 3])
    obs, _ = venv.reset(seed=[5, 9])
    assert obs.shape == (2, 9)


def _documented_info_keys() -> set[str]:
    doc = wind_grid_envs.envs.WindGridEnv.__doc__
    table = doc.split("## Info")[1].split("##")[0]
    keys = set()
    for line in table.splitlines():
        if line.strip().startswith("| ``"):
            keys |= set(re.findall(r"``(\w+)``", line.split("|")[1]))
    return keys


def test_the_env_docstring_documents_every_info_key_with_its_unit():
    documented = _documented_info_keys()
    seen = set()
    for env_id in ("WindGrid/TwoArea-v0", "WindGrid/Zhangdong-v0", "WindGrid/IEEE39Wind-v0"):
        env = gym.make(env_id)
        _, info = env.reset(seed=0)
        seen |= set(info)
        for _ in range(3):
            seen |= set(env.step(env.action_space.sample())[4])
    env = gym.make("WindGrid/TwoArea-v0", fault_bus=9, fault_duration_s=1.5)  # terminates: "reason"
    env.reset(seed=0)
    while True:
        _, _, term, trunc, info = env.step(np.zeros(2))
        if term or trunc:
            break
    seen |= set(info)
    assert "reason" in seen
    assert seen <= documented, sorted(seen - documented)


def test_the_env_docstring_example_runs():
    import doctest

    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in doctest.DocTestFinder().find(wind_grid_envs.envs.grid_env.WindGridEnv, "WindGridEnv",
                                             globs={}):  # fmt: skip
        if test.examples:
            runner.run(test)
    assert runner.tries >= 5 and runner.failures == 0


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_every_id_registers_max_episode_steps_equal_to_its_episode(env_id):
    spec = gym.spec(env_id)
    env = gym.make(env_id)
    assert spec.max_episode_steps == env.unwrapped.core.n_steps == (425 if "Random" in env_id else 525)
    venv = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point")  # gets max_episode_steps
    assert venv.core.n_steps == spec.max_episode_steps


def test_a_shorter_max_episode_steps_truncates_single_and_vector_env_alike():
    env = gym.make("WindGrid/TwoArea-v0", max_episode_steps=30)
    venv = gym.make_vec("WindGrid/TwoArea-v0", num_envs=1, vectorization_mode="vector_entry_point",
                        max_episode_steps=30)  # fmt: skip
    env.reset(seed=0)
    venv.reset(seed=0)
    for k in range(30):
        _, _, _, trunc, _ = env.step(np.zeros(2))
        _, _, _, vtrunc, _ = venv.step(np.zeros((1, 2)))
        assert trunc == bool(vtrunc[0]) == (k == 29)


def test_pettingzoo_aec_factories_pass_the_api_test():
    from pettingzoo import AECEnv
    from pettingzoo.test import api_test

    from wind_grid_envs import marl

    for factory in (marl.env, marl.raw_env):
        e = factory()
        assert isinstance(e, AECEnv)
        api_test(e, num_cycles=30)
    e = marl.env()
    e.reset(seed=0)
    assert e.agent_selection == "wind_farm" and e.agents == ["wind_farm", "statcom"]


def test_importing_and_registering_the_multi_agent_envs_warns_nothing():
    import subprocess
    import sys

    code = ("import importlib, warnings; warnings.simplefilter('error'); import pettingzoo; "
            "import wind_grid_envs.marl as m; m.register(); importlib.reload(m); m.register(); "
            "print(type(pettingzoo.make('aec', 'WindGrid/TwoAreaWeak-v0')).__name__)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "OrderEnforcingWrapper"


def test_human_render_mode_redraws_a_live_window_every_step():
    import matplotlib

    matplotlib.use("Agg")  # no display here: the same figure code on the off-screen backend
    import matplotlib.pyplot as plt

    env = gym.make("WindGrid/TwoArea-v0", render_mode="human")
    env.reset(seed=0)
    window = env.unwrapped._window
    assert window is not None and plt.fignum_exists(window.fig.number)
    for k in range(3):
        env.step(np.array([0.5, -0.5]))
        assert len(window.lines[0].get_xdata()) == k + 2  # the reset sample and each step
    assert env.render() is None
    assert np.allclose(window.lines[2].get_ydata()[1:], 0.5)
    env.close()
    assert not plt.fignum_exists(window.fig.number)


def test_the_single_and_vector_envs_take_a_scenario_object_and_refuse_one_without_a_name():
    """``WindGridEnv(scenario=Scenario(...))`` and the vector env: an env on a scenario of one's own (the own-grid
    tutorial makes one on an imported MATPOWER case); it equals the registered env of the same scenario."""
    import dataclasses

    from wind_grid_envs.envs.grid_env import WindGridEnv
    from wind_grid_envs.envs.scenarios import PAPER_SCENARIOS

    own = WindGridEnv(scenario=dataclasses.replace(PAPER_SCENARIOS["zhangdong"], name="my Zhangdong"))
    ref = WindGridEnv(scenario="zhangdong")
    a, _ = own.reset(seed=0)
    b, _ = ref.reset(seed=0)
    for _ in range(5):
        step = np.full(own.action_space.shape, 0.3, np.float32)
        a, ra, *_ = own.step(step)
        b, rb, *_ = ref.step(step)
    assert np.array_equal(a, b) and ra == rb
    from wind_grid_envs.envs.vector import WindGridVectorEnv

    venv = WindGridVectorEnv(num_envs=2, scenario=dataclasses.replace(PAPER_SCENARIOS["zhangdong"], name="mine"))
    v, _ = venv.reset(seed=0)
    for _ in range(5):
        v, rv, *_ = venv.step(np.full((2, 1), 0.3, np.float32))
    assert np.array_equal(v[0], b) and rv[0] == rb  # sub-env 0 is the single env of seed 0
    with pytest.raises(ValueError, match="needs a name"):
        WindGridEnv(scenario=dataclasses.replace(PAPER_SCENARIOS["zhangdong"], name=""))
    with pytest.raises(ValueError, match="split applies"):
        WindGridEnv(scenario=PAPER_SCENARIOS["zhangdong"], split="test")


def test_the_one_farm_task_is_the_zhangdong_task_under_neutral_names(tmp_path):
    """A case whose header names ``task = "one_farm"`` (here Zhangdong's own file with that line added) poses the
    Zhangdong task bit for bit, its info keys and metrics named after the farm, not bus 15."""
    from wind_grid_envs.envs.grid_env import WindGridEnv
    from wind_grid_envs.envs.scenarios import Scenario
    from wind_grid_envs.metrics import episode_metrics
    from wind_grid_envs.sim.case import CASES_DIR

    text = (CASES_DIR / "zhangdong.toml").read_text().replace("[case]\n", '[case]\ntask = "one_farm"\n', 1)
    (tmp_path / "zd.toml").write_text(text)
    (tmp_path / "_dfig_1p5mw.toml").write_text((CASES_DIR / "_dfig_1p5mw.toml").read_text())
    own = WindGridEnv(scenario=Scenario(str(tmp_path / "zd.toml"), name="Zhangdong as one farm"))
    ref = WindGridEnv(scenario="zhangdong")
    assert own.kind == "one_farm" and ref.kind == "zhangdong"
    (a, ia), (b, ib) = own.reset(seed=0), ref.reset(seed=0)
    rows_a, rows_b, ra_all, rb_all = [ia], [ib], [], []
    for k in range(60):
        step = np.full(1, 0.5 * np.sin(k / 5), np.float32)
        a, ra, *_, ia = own.step(step)
        b, rb, *_, ib = ref.step(step)
        rows_a.append(ia)
        rows_b.append(ib)
        ra_all.append(ra)
        rb_all.append(rb)
        assert np.array_equal(a, b) and ra == rb
    assert ia["v_farm_bus_pu"] == ib["v_b15_pu"] and ia["i_farm_pu"] == ib["i_b15_pu"] and "v_b15_pu" not in ia
    t_on = own.scenario.events()[0].t_on_s

    def metrics(kind, rows, rewards, keys):
        sig = {key: np.array([r[key] for r in rows]) for key in keys}
        return episode_metrics(kind, [r["t"] for r in rows], sig, [0.0, *rewards], rows[0]["ref"], t_on, t_on + 0.15,
                               True, 0.0)  # fmt: skip

    mine = metrics("one_farm", rows_a, ra_all, ("v_farm_bus_pu", "i_farm_pu", "p_farm_pu", "i_rotor_pu"))
    theirs = metrics("zhangdong", rows_b, rb_all, ("v_b15_pu", "i_b15_pu", "p_b15_pu", "i_rotor_pu"))
    assert mine["v_farm_bus_dev_integral_pu_s"] == theirs["v_b15_dev_integral_pu_s"]
    assert sorted(mine) == sorted(k.replace("v_b15", "v_farm_bus").replace("i_b15", "i_farm")
                                  .replace("p_b15", "p_farm") for k in theirs)  # fmt: skip
