"""WindGrid/IEEE39Wind-v0 and its random family, the per-farm PettingZoo env."""

import gymnasium as gym
import numpy as np
import pytest

import wind_grid_envs  # noqa: F401  (registers the ids)
from wind_grid_envs.envs.core import reward_from_info
from wind_grid_envs.envs.scenarios import IEEE39_WIND_RANDOM
from wind_grid_envs.sim.models.layout import SP_SRATIO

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


def test_pettingzoo_env_refuses_malformed_actions_and_seeds_each_agents_space_on_its_own():
    from wind_grid_envs import marl

    env = marl.ieee39_parallel_env()
    env.reset(seed=0)
    ok = {a: np.zeros(1, np.float32) for a in env.agents}
    with pytest.raises(ValueError, match="agent 'farm_1': an action is one value"):
        env.step(ok | {"farm_1": np.array([0.5, -7.0, 3.0])})
    with pytest.raises(ValueError, match="one action per agent"):
        env.step(ok | {"farm_4": np.ones(1)})
    with pytest.raises(ValueError, match="one action per agent"):
        env.step({"farm_1": np.zeros(1)})
    with pytest.raises(KeyError, match="no agent 'nobody'"):
        env.observation_space("nobody")
    a1, a2 = env.action_space("farm_1"), env.action_space("farm_2")
    assert a1 is not a2 and a1 is env.action_space("farm_1")
    a1.seed(1)
    a2.seed(2)
    first = a1.sample()
    a1.seed(1)
    assert np.array_equal(a1.sample(), first)  # farm_2's seed did not reseed farm_1's space


@pytest.mark.slow
def test_pod_design_for_the_three_farms_reproduces_the_settings_and_damps_the_inter_area_mode():
    """benchmarks/studies/tune_pod.py's three channels (dP_G10 -> each farm's Delta Q_ref, one at a time with the others
    in place) equal agents/pod_settings.toml [ieee39], and the sampled closed loop takes the 0.649 Hz mode from
    17.8 % to 25 %."""
    from agents.linear_control import closed_loop_mode, damping
    from agents.pod import action_unit_channels, channel_from_settings, load_settings
    from benchmarks.studies.tune_pod import tune

    r = tune("ieee39")
    table = load_settings()["ieee39"]
    assert [ch["output"] for ch in table["channel"]] == ["dq_ref_w1", "dq_ref_w2", "dq_ref_w3"]
    for ch, (p, j, _i, _s) in zip(table["channel"], r["chans"], strict=True):
        _, _, q = channel_from_settings(ch)
        lim = r["limits"][j]
        assert np.allclose((p.gain * lim, p.t1_s, p.t2_s, p.limit * lim), (q.gain, q.t1_s, q.t2_s, q.limit), rtol=1e-4)
    env = gym.make(ID).unwrapped
    lm = env.linear_model()
    chans = action_unit_channels("ieee39", lm, env.action_limits_pu)
    lam0 = complex(*table["mode_open"])
    assert abs(damping(lam0) - 0.178) < 0.001
    assert damping(closed_loop_mode(lm, chans, lam0, env.control_dt)) >= 0.25 - 1e-6


def test_independent_grhdp_learners_run_the_episode_and_report_the_wide_area_metrics(tmp_path):
    """One GrHDP per farm (agents/independent.py) through the benchmark's job runner: trial 2 of the online
    protocol is reported, with the ieee39_wind metrics."""
    from benchmarks.jobs import Job, run_job

    res = run_job(Job("grhdp", "ieee39-wind", 0), tmp_path)
    m = res["metrics"]
    assert res["kind"] == "ieee39_wind" and m["stable"] and np.isfinite(m["cost"])
    for key in ("p_tie_peak_dev_pu", "p_g10_mode_damping", "delta_max_swing_rad", "v_farm_min_fault_pu",
                "i_rotor_peak_pu"):  # fmt: skip
        assert np.isfinite(m[key]), key
    assert res["steps_before"] == 525  # trial 1's steps
    again = run_job(Job("grhdp", "ieee39-wind", 0), tmp_path / "again")
    assert again["metrics"]["cost"] == m["cost"]  # deterministic for a seed


# -- the optional STATCOM ----------------------------------
def test_the_optional_statcom_adds_a_last_action_that_moves_its_reactive_power():
    from gymnasium.utils.env_checker import check_env

    env = gym.make(ID, statcom=True)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space.shape == (4,) and env.observation_space.shape == (24,)  # observation unchanged
    base = _episode(env, lambda k: np.zeros(4, np.float32), steps=10)
    push = _episode(env, lambda k: np.array([0.0, 0.0, 0.0, 1.0], np.float32), steps=10)
    assert abs(base[0][2]["q_statcom_mvar"]) < 0.01  # Vs0 is bus 16's power-flow voltage: it starts at Q = 0
    assert base[0][2]["v_statcom_pu"] == pytest.approx(1.047328, abs=1e-5)
    info0, info1 = base[-1][2], push[-1][2]
    assert info1["dv_ref_pu"] == pytest.approx(0.02) and info1["dq_ref_w1_pu"] == 0.0
    # +0.02 pu on V_ref of a 200 MVA STATCOM with a 0.03 droop at a 11 GVA bus: about 77 MVAr (measured)
    assert info1["q_statcom_mvar"] - info0["q_statcom_mvar"] > 50.0
    assert abs(info1["q_w1_mvar"] - info0["q_w1_mvar"]) < 5.0


def test_the_statcom_env_rides_through_every_test_fault_under_pi_control():
    env = gym.make(RANDOM_ID, statcom=True, split="test")
    for i in range(len(IEEE39_WIND_RANDOM.test)):
        env.reset(seed=0, options={"scenario_index": i})
        q = []
        while True:
            _, _, term, trunc, info = env.step(np.zeros(4, np.float32))
            q.append(info["q_statcom_mvar"])
            if term or trunc:
                break
        assert trunc and not term, (i, info.get("reason"))
        assert np.ptp(q) > 20.0  # the STATCOM takes part in every fault


def test_statcom_option_is_refused_where_there_is_no_such_variant():
    with pytest.raises(ValueError, match="statcom=True applies to the IEEE 39-bus"):
        gym.make("WindGrid/TwoArea-v0", statcom=True)
    with pytest.raises(ValueError, match="statcom must be True or False"):
        gym.make(ID, statcom=1)
    from wind_grid_envs import marl

    with pytest.raises(ValueError, match="one agent per farm"):
        marl.ieee39_parallel_env(statcom=True)


def test_the_render_draws_every_farms_action_and_the_statcoms():
    from matplotlib.figure import Figure

    from wind_grid_envs.envs.render import _draw

    env = gym.make(ID, statcom=True, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.array([0.25, 0.0, 0.5, -1.0]))
    assert env.unwrapped._trace[-1][3:] == (0.25, 0.0, 0.5, -1.0)  # all three farms' dQref and the STATCOM's
    assert env.render().shape == (384, 512, 3)
    fig = Figure()
    _draw(fig, env.unwrapped._trace, env.unwrapped.task, "t")
    labels = [t.get_text() for t in fig.axes[2].get_legend().get_texts()]
    assert labels == ["dq_ref_w1", "dq_ref_w2", "dq_ref_w3", "dv_ref"]


def test_a_pod_channel_to_the_statcom_drives_its_action_not_farm_2s():
    from agents.linear_control import PODParams
    from agents.pod import POD

    ch = [("p_g10", "dv_ref", PODParams(1.0, 10.0, 0.1, 0.1, 0.1, 0.1, 0.01))]
    pod = POD(gym.make(ID, statcom=True), channels=ch)
    assert pod._plan[0][2] == 3  # the STATCOM's Delta V_ref, after the three farms'
    with pytest.raises(ValueError, match="'dv_ref': this env has 3 action element"):
        POD(gym.make(ID), channels=ch)  # no STATCOM


def test_a_moved_fault_keeps_the_wind_variant():
    env = gym.make(ID, fault_bus=15, fault_duration_s=0.08)
    obs, info = env.reset(seed=0)
    assert obs.shape == (24,) and "bus 15, 0.08 s" in info["scenario"]
    assert env.unwrapped.scenario.events()[0].bus == 15


def test_a_statcom_small_for_its_bus_initialises_with_secant_steps():
    """At bus 16 (Thevenin reactance 0.0089 pu on 100 MVA) a 100 MVA STATCOM's droop (0.03 pu on its rating) is 3.4
    times the bus's reactance on its base: the plain fixed point of its voltage set-point diverges (measured: the
    residual grew 2.2-fold per iteration); the secant steps find it."""
    from wind_grid_envs.sim.case import load_case
    from wind_grid_envs.sim.system import build_system

    case = load_case("ieee39", variant="wind_statcom")
    case["statcom"].columns["s_mva"][:] = 100.0
    case["statcom"].columns["c_uf"][:] = 33330.0
    s = build_system(case)  # checks that x0 is an equilibrium
    p = s.bus_pos[16]
    assert abs(s.pf.s_gen[p].imag) < 1e-4  # holds its bus at Vs0 with (nearly) no reactive power
    assert abs(abs(s.pf.v[p]) - 1.047328) < 1e-5


def test_a_statcom_set_above_its_bus_voltage_initialises_within_its_current_limit():
    """The joint iteration's first iterate holds the bus at Vs0 (all the reactive power that needs); only the
    converged point, on the droop line, is held to the current limit."""
    from wind_grid_envs.sim.case import load_case
    from wind_grid_envs.sim.models.statcom import DeviceInitError
    from wind_grid_envs.sim.system import build_system

    case = load_case("ieee39", variant="wind_statcom")
    case["statcom"].columns["vs0_pu"][:] = 1.08
    s = build_system(case)
    p = s.bus_pos[16]
    iq = s.pf.s_gen[p].imag / s.statcom_params[0, SP_SRATIO] / abs(s.pf.v[p])
    assert 0.6 < iq < 0.995 and abs(abs(s.pf.v[p]) - (1.08 - 0.03 * iq)) < 1e-9  # measured 0.681 pu, V 1.0596
    case["statcom"].columns["vs0_pu"][:] = 1.2  # beyond what it can hold
    with pytest.raises(DeviceInitError, match="steady reactive current"):
        build_system(case)


def test_a_variant_extends_another_and_a_cycle_is_refused():
    import tomllib

    from wind_grid_envs.sim.case import CASES_DIR, CaseError, load_case, parse_case

    wind, ws = load_case("ieee39", variant="wind"), load_case("ieee39", variant="wind_statcom")
    for t in ("bus", "line", "dfig", "generator"):
        assert len(ws[t]) == len(wind[t])
    assert ws.has("statcom") and not wind.has("statcom")
    raw = tomllib.loads((CASES_DIR / "ieee39.toml").read_text())
    raw |= tomllib.loads((CASES_DIR / "_dfig_1p5mw.toml").read_text())
    raw["variants"]["wind"]["extends"] = "wind_statcom"
    with pytest.raises(CaseError, match="extends itself"):
        parse_case(raw, variant="wind_statcom")


def test_a_variant_appending_to_a_table_keeps_what_the_variant_it_extends_set_there():
    import copy
    import tomllib

    from wind_grid_envs.sim.case import CASES_DIR, CaseError, parse_case

    raw = tomllib.loads((CASES_DIR / "ieee39.toml").read_text())
    raw |= tomllib.loads((CASES_DIR / "_dfig_1p5mw.toml").read_text())
    twin = list(next(r for r in raw["line"]["rows"] if r[0] == "Line_2"))
    twin[0] = "Line_2b"  # a parallel circuit
    raw["variants"]["stiff"] = {"set": [["line", "Line_2", "x_pu", 0.5]]}
    raw["variants"]["stiff_twin"] = {"extends": "stiff", "append": {"line": {"rows": [twin]}}}
    line = parse_case(copy.deepcopy(raw), variant="stiff_twin")["line"]
    assert line["x_pu"][line.index_of("Line_2")] == 0.5 and len(line) == 47
    assert line["x_pu"][line.index_of("Line_2b")] == twin[raw["line"]["columns"].index("x_pu")]
    # an appended row repeating an id, a misspelt key and a 'remove' that is not a list are refused by name
    line_2 = next(r for r in raw["line"]["rows"] if r[0] == "Line_2")
    raw["variants"]["again"] = {"append": {"line": {"rows": [line_2]}}}
    raw["variants"]["typo"] = {"extend": "stiff"}
    raw["variants"]["rm"] = {"remove": "dfig"}
    for variant, message in (("again", "repeat id"), ("typo", "unknown key\\(s\\) \\['extend'\\]"),
                             ("rm", "'remove' must be a list")):  # fmt: skip
        with pytest.raises(CaseError, match=message):
            parse_case(copy.deepcopy(raw), variant=variant)


def test_the_statcom_placement_study_puts_the_largest_residue_at_the_case_files_bus():
    from benchmarks.studies import ieee39_statcom_placement as study

    rows = {r["bus"]: r for r in study.main(["--buses", "16,26"])}
    assert rows[16]["residue"] > rows[26]["residue"]  # measured 5.5e-4 and 4.1e-4 pu speed / s
    assert all(0.6 < r["f_hz"] < 0.7 and r["zeta"] > 0.1 for r in rows.values())
