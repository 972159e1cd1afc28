"""GrHDP, HDP and the PI baseline: the published conventions, the online protocol, checkpoints."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import wind_grid_envs  # noqa: F401
from agents import HDP, POWER_SYSTEM, CheckpointError, GrHDP, PIBaseline, adp_kernel

OBS = spaces.Box(-10, 10, (9,), np.float32)
ACT = spaces.Box(-1, 1, (2,), np.float32)


@pytest.mark.parametrize("cls", [GrHDP, HDP])
def test_eq7_gradients_match_central_finite_differences(cls):
    ag = cls(observation_space=OBS, action_space=ACT, seed=3, init_range=0.8)
    x = np.random.default_rng(0).uniform(-1, 1, 9)
    w = ag.w
    names = ["wc1", "wc2", "wf1", "wf2", "wa1", "wa2"]
    nets6 = (w[n] for n in ("wa1", "wa2", "wf1", "wf2", "wc1", "wc2"))
    grads = dict(zip(names, adp_kernel.grad_j(*nets6, x, ag.uses_reference), strict=True))
    nets = ["wc1", "wc2", "wa1", "wa2"] + (["wf1", "wf2"] if ag.uses_reference else [])
    for name in nets:
        fd = np.zeros_like(w[name])
        for idx in np.ndindex(w[name].shape):
            keep = w[name][idx]
            vals = []
            for d in (1e-6, -1e-6):
                w[name][idx] = keep + d
                vals.append(adp_kernel.evaluate(w["wa1"], w["wa2"], w["wf1"], w["wf2"], w["wc1"], w["wc2"], x,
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


@pytest.mark.parametrize("cls", [GrHDP, HDP])
def test_a_checkpoint_keeps_a_numpy_seed_and_a_float64_action_box(cls, tmp_path):
    act64 = spaces.Box(np.array([-0.1, -0.02]), np.array([0.1, 0.02]), (2,), np.float64)
    ag = cls(observation_space=OBS, action_space=act64, seed=np.arange(3)[1])  # a numpy integer
    _drive(ag, 7)
    ag.save(tmp_path / "agent.ckpt")
    other = cls.load(tmp_path / "agent.ckpt")
    assert other.hp["seed"] == 1 and other.action_space.dtype == np.float64
    assert np.array_equal(_drive(other, 10, seed=9), _drive(ag, 10, seed=9))  # float64 actions, bit for bit
    with pytest.raises(ValueError, match="seed must be an integer"):
        cls(observation_space=OBS, action_space=ACT, seed=1.5)


def test_a_fresh_agent_runs_the_trial_clock_and_forgets_j_after_a_terminal_step():
    """Without reset_trial(), the published per-trial clock still runs from the first step; after a terminated
    transition the next step (a reset env's first observation) only acts: no J(t-1) crosses the boundary."""
    ag = GrHDP(observation_space=OBS, action_space=ACT, seed=0)
    rng = np.random.default_rng(0)
    for _ in range(12):
        ag.step(np.zeros(9), 0.0)
    assert ag.trial_steps == 11 and ag.learning_rates()[0] < 0.3
    ag.step(rng.normal(0, 0.5, 9), -1.0, True)
    w = {k: v.copy() for k, v in ag.w.items()}
    ag.step(rng.normal(0, 0.5, 9), 0.0)  # acts only
    assert all(np.array_equal(w[k], ag.w[k]) for k in w)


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
    text = bytes(blob).replace(b'"version": 2', b'"version": 9')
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


def test_learning_rates_follow_the_published_schedule_and_restart_with_every_trial():
    """He 2012 Sec. 3.2: 0.3, lowered by 0.05 every five time steps to l(f) = 0.001, per trial."""
    ag = GrHDP(observation_space=OBS, action_space=ACT, seed=0)
    rng = np.random.default_rng(0)
    for _trial in range(2):
        ag.reset_trial()
        seen = []
        for _ in range(41):
            ag.step(rng.normal(0, 0.5, 9), -0.1)
            seen.append(ag.learning_rates()[0])  # the rate the next adaptation uses
        # the first step of a trial only acts; after k adaptations the clock stands at k
        assert seen[0] == 0.3 and seen[4] == 0.3 and seen[5] == pytest.approx(0.25) and seen[-1] == 0.001
    assert ag.trial == 2 and ag.num_timesteps == 82


def test_networks_have_no_bias_so_a_zero_state_gives_a_zero_action_and_no_learning():
    """He 2012 eqs. (9)-(12), (17)-(19): no bias terms. At the undisturbed steady state (every deviation 0, r = 0)
    u = 0, s = 0 and J = 0, every error is 0, and nothing adapts: learning waits for the disturbance."""
    for cls in (GrHDP, HDP):
        ag = cls(observation_space=OBS, action_space=ACT, seed=4)
        assert ag.w["wa1"].shape == (6, 9) and ag.w["wc1"].shape == (6, 9 + 2 + (1 if cls is GrHDP else 0))
        before = {k: v.copy() for k, v in ag.w.items()}
        for _ in range(10):
            assert np.array_equal(ag.step(np.zeros(9), 0.0), np.zeros(2, np.float32))
        assert all(np.array_equal(before[k], ag.w[k]) for k in before)
        assert list(ag.last_counts) == [0, 0, 0]


def _one_adaptation(cls, r, **kw):
    ag = cls(observation_space=spaces.Box(-5, 5, (4,)), action_space=spaces.Box(-1, 1, (1,)), seed=1, **kw)
    x = np.array([0.3, -0.2, 0.5, 0.1])
    ag.step(x, 0.0)
    before = {k: v.copy() for k, v in ag.w.items()}
    ag.step(x * 1.1, r, True)
    return ag, before


@pytest.mark.parametrize("cls", [GrHDP, HDP])
def test_the_failure_step_adapts_so_r_minus_one_reaches_the_weights(cls):
    """Si & Wang / He 2012 apply their updates at the failure step like at any other (the earlier code zeroed
    alpha J(t) and thereby the whole update there). r enters GrHDP through the reference net's e_f and HDP
    through the critic's e_c."""
    ag, before = _one_adaptation(cls, -1.0)
    changed = {k for k in before if not np.array_equal(before[k], ag.w[k])}
    assert ({"wf1", "wf2"} if cls is GrHDP else {"wc1", "wc2"}) <= changed, changed
    assert ag.last_counts[0 if cls is GrHDP else 1] > 0
    same, _ = _one_adaptation(cls, 0.0)  # the same step without the failure signal adapts less or not at all
    assert same.last_counts.sum() < ag.last_counts.sum()


def test_thresholds_compare_e_squared_over_two():
    """E = e^2 / 2 against T (He 2012 Table 1 'internal training error threshold'; Si & Wang): an error with
    E just below Tc does not update the critic; just above it does."""
    ag, _ = _one_adaptation(HDP, 0.0, n_action_iters=0)
    x = np.array([0.3, -0.2, 0.5, 0.1]) * 1.1
    from agents import adp_kernel

    w = ag.w
    _, _, j = adp_kernel.evaluate(w["wa1"], w["wa2"], w["wf1"], w["wf2"], w["wc1"], w["wc2"], x, False)
    j_prev = ag._j_prev
    for e_target, expect in ((0.99 * np.sqrt(2 * 0.05), 0), (1.01 * np.sqrt(2 * 0.05), 1)):
        # choose r so that e_c = alpha J(t) - [J(t-1) - r] equals e_target at the current weights
        r = e_target - 0.95 * j + j_prev
        trial = HDP(observation_space=ag.observation_space, action_space=ag.action_space, seed=1, n_action_iters=0)
        trial.w = {k: v.copy() for k, v in w.items()}
        trial._j_prev, trial._started, trial.trial_steps = j_prev, True, 40  # rates at the floor
        trial.step(x, r)
        assert (trial.last_counts[1] > 0) == bool(expect), (e_target, trial.last_counts)


def test_each_net_adapts_only_within_its_own_cycles():
    """Thresholds 0: with the critic's and the action net's cycles off a step moves only the reference net;
    with the reference's off, only the critic and the action net."""
    tol0 = dict(tol_action=0.0, tol_critic=0.0, tol_reference=0.0)
    ag, before = _one_adaptation(GrHDP, -1.0, n_critic_iters=0, n_action_iters=0, **tol0)
    assert {k for k in before if not np.array_equal(before[k], ag.w[k])} == {"wf1", "wf2"}
    ag, before = _one_adaptation(GrHDP, -1.0, n_reference_iters=0, **tol0)
    assert {k for k in before if not np.array_equal(before[k], ag.w[k])} == {"wc1", "wc2", "wa1", "wa2"}


@pytest.mark.parametrize("cooperative", [False, True])
@pytest.mark.parametrize("cls", [GrHDP, HDP])
def test_the_compiled_adaptation_equals_the_numpy_statement_of_the_update(cls, cooperative):
    """benchmarks/studies/perf_agents.py writes the update out with numpy arrays (errors, gradient paths, the order of
    the three nets, the stopping rules, the summation order); the agent's fused kernel must give the same
    weights, bit for bit, step after step."""
    from benchmarks.studies.perf_agents import numpy_adapt

    ag = cls(observation_space=OBS, action_space=ACT, seed=3, cooperative=cooperative, tol_critic=1e-4,
             tol_reference=1e-4, tol_action=1e-5)  # fmt: skip
    hp = ag.hp
    w = {k: v.copy() for k, v in ag.w.items()}
    rng = np.random.default_rng(1)
    xs, rs = rng.normal(0, 0.5, (8, 9)), -np.abs(rng.normal(0, 0.3, 8))
    ag.step(xs[0], 0.0)
    j_prev = ag._j_prev
    for k in range(1, 8):
        lr = ag.learning_rates()
        j_prev, _ = numpy_adapt(w, xs[k], rs[k], j_prev, ag.uses_reference, hp["alpha"], lr,
                                (hp["n_action_iters"], hp["n_reference_iters"], hp["n_critic_iters"]),
                                (hp["tol_action"], hp["tol_reference"], hp["tol_critic"]), cooperative)  # fmt: skip
        ag.step(xs[k], rs[k])
        assert ag.last_counts.sum() > 0
        for n in w:
            np.testing.assert_array_equal(ag.w[n], w[n], err_msg=f"{n} after step {k}")


def _kernel_pair(use_ref, seed):
    rng = np.random.default_rng(seed)
    nx, nh, m = 9, 6, 2
    shapes = [(nh, nx), (m, nh), (nh, nx + m), (1, nh), (nh, nx + m + (1 if use_ref else 0)), (1, nh)]
    w = [np.ascontiguousarray(rng.uniform(-1, 1, sh)) for sh in shapes]
    return w, [a.copy() for a in w], rng


@pytest.mark.parametrize("s_path", [True, False])
@pytest.mark.parametrize("cooperative", [False, True])
@pytest.mark.parametrize("use_ref", [True, False])
@pytest.mark.parametrize("tol", [0.0, 1e-3])
def test_the_compiled_adaptation_is_bit_identical_to_its_numpy_statement(use_ref, cooperative, s_path, tol):
    """agents.adp_fused.adapt_fused (no allocations, partial sums resumed) against agents.adp_core.numpy_adapt,
    the update written one numpy statement per equation: the same J, u, iteration counts and weights, bit for bit,
    over 25 steps, with every option and with thresholds that stop the cycles early as well as at the caps."""
    from agents.adp_core import numpy_adapt
    from agents.adp_fused import adapt_fused, workspace_size

    w_ref, w_new, rng = _kernel_pair(use_ref, seed=7)
    names = ("wa1", "wa2", "wf1", "wf2", "wc1", "wc2")
    work, u = np.empty(workspace_size(9, 2, 6, 6, 6, use_ref)), np.empty(2)
    c_ref, c_new = np.zeros(3, np.int64), np.zeros(3, np.int64)
    lr = (0.3, 0.3, 0.3) if tol else (0.01, 0.01, 0.01)
    j_ref = j_new = 0.1
    for k in range(25):
        x, r = rng.normal(0, 0.5, 9), -abs(rng.normal(0, 1))
        common = (x, r, None, use_ref, 0.95, 0.0, *lr, 150, 100, 120, tol, tol, tol, cooperative, s_path)
        a_new = (*common[:2], j_new, *common[3:])
        wd = dict(zip(names, w_ref, strict=True))
        j_ref, u_ref = numpy_adapt(wd, x, r, j_ref, use_ref, 0.95, (lr[0], lr[1], lr[2]), (150, 100, 120),
                                   (tol, tol, tol), cooperative, s_path, 0.0, c_ref)  # fmt: skip
        w_ref = [wd[n] for n in names]
        j_new = adapt_fused(*w_new, *a_new, c_new, work, u)
        assert j_ref == j_new and np.array_equal(u_ref, u) and np.array_equal(c_ref, c_new), k
        for a, b in zip(w_ref, w_new, strict=True):
            np.testing.assert_array_equal(a, b, err_msg=f"step {k}")


def test_the_fused_adaptation_refuses_a_short_workspace_or_a_mismatched_critic():
    from agents.adp_fused import adapt_fused, workspace_size

    w, _, _ = _kernel_pair(True, seed=0)
    args = (np.zeros(9), -1.0, 0.0, True, 0.95, 0.0, 0.1, 0.1, 0.1, 5, 5, 5, 0.0, 0.0, 0.0, False, True)
    n = workspace_size(9, 2, 6, 6, 6, True)
    with pytest.raises(ValueError, match="workspace_size"):
        adapt_fused(*w, *args, np.zeros(3, np.int64), np.empty(n - 1), np.empty(2))
    with pytest.raises(ValueError, match="critic input"):
        adapt_fused(*w, *args[:3], False, *args[4:], np.zeros(3, np.int64), np.empty(n), np.empty(2))


@pytest.mark.parametrize("cls", [GrHDP, HDP])
def test_load_refuses_an_env_with_other_spaces_by_name(cls, tmp_path):
    ag = cls(observation_space=OBS, action_space=ACT, seed=0)
    p = tmp_path / "a.ckpt"
    ag.save(p)

    class Env:
        observation_space = spaces.Box(-10, 10, (6,), np.float32)
        action_space = ACT

    with pytest.raises(CheckpointError, match=r"observation shape \(9,\).*\(6,\)"):
        cls.load(p, env=Env())
    Env.observation_space, Env.action_space = OBS, spaces.Box(-1, 1, (1,), np.float32)
    with pytest.raises(CheckpointError, match=r"action shape \(2,\)"):
        cls.load(p, env=Env())
    Env.action_space = spaces.Box(-2, 2, (2,), np.float32)
    with pytest.raises(CheckpointError, match="action bounds"):
        cls.load(p, env=Env())
    Env.action_space = ACT
    assert np.array_equal(cls.load(p, env=Env()).predict(np.ones(9))[0], ag.predict(np.ones(9))[0])


@pytest.mark.parametrize("bad", [dict(alpha=1.5), dict(n_hidden=0), dict(init_range=0.0), dict(lr_action=np.nan),
                                 dict(reward_scale=-1.0), dict(n_critic_iters="80")])  # fmt: skip
def test_bad_hyperparameters_are_refused_by_name(bad):
    name = next(iter(bad))
    with pytest.raises((ValueError, TypeError), match=name):
        GrHDP(observation_space=OBS, action_space=ACT, **bad)


def _trial(env, agent, seed):
    """One online trial (benchmarks.episodes.run_episode's loop): per step (t, weights of the action net's first
    hidden unit after the step, the critic's iterations, the learning rate the next step uses), and the cost."""
    obs, _ = env.reset(seed=seed)
    agent.reset_trial()
    reward, term, trunc, rows, cost = 0.0, False, False, [], 0.0
    t_fault = env.unwrapped.core.t_start + 0.5
    while not (term or trunc):
        action = agent.step(obs, reward, term)
        rows.append((env.unwrapped.core.t_start + env.unwrapped.core.k[0] * env.unwrapped.core.dt,
                     agent.w["wa1"][0].copy(), int(agent.last_counts[1]), agent.learning_rates()[0]))  # fmt: skip
        obs, reward, term, trunc, info = env.step(action)
        cost -= reward if info["t"] > t_fault else 0.0
    agent.step(obs, reward, term)
    return rows, cost


@pytest.mark.slow
def test_online_protocol_adapts_only_from_the_fault_and_trial_2_carries_the_weights_with_a_fresh_schedule():
    """Paper Sec. III-C and Fig. 14: before the fault every deviation is 0, so with bias-free nets nothing adapts;
    the weights move from the fault on; trial 2 starts from trial 1's final weights and restarts the schedule."""
    env = gym.make("WindGrid/TwoArea-v0")
    agent = GrHDP(env, seed=1, **POWER_SYSTEM)
    w0 = agent.w["wa1"][0].copy()
    t_fault = env.unwrapped.core.t_start + 0.5
    rows1, _ = _trial(env, agent, 1)
    pre = [w for t, w, _, _ in rows1 if t < t_fault - 1e-9]
    post = [w for t, w, _, _ in rows1 if t > t_fault + 1e-9]
    assert len(pre) == 25 and all(np.array_equal(w, w0) for w in pre)
    assert not np.array_equal(post[-1], w0)
    end1 = {k: v.copy() for k, v in agent.w.items()}
    agent.reset_trial()
    assert agent.learning_rates()[0] == 0.3 and all(np.array_equal(end1[k], agent.w[k]) for k in end1)
    rows2, _ = _trial(env, agent, 1)
    assert np.array_equal(rows2[0][1], end1["wa1"][0])  # no re-initialisation
    moved = [t for t, w, _, _ in rows2 if not np.array_equal(w, end1["wa1"][0])]
    assert moved and moved[0] > t_fault - 1e-9  # trial 2 adapts again after the fault (Fig. 14), not before


def test_with_small_initial_weights_the_critic_never_updates_after_the_fault():
    """One explanation of the ablation (docs/results/adp_ablation.md): with initial weights in +-0.1 (the old
    default) and thresholds on E = e^2 / 2, the power-system errors stay below Tc = 0.05: the critic is inert."""
    env = gym.make("WindGrid/TwoArea-v0")
    rows, _ = _trial(env, GrHDP(env, seed=0, init_range=0.1), 0)
    assert sum(c for _, _, c, _ in rows) == 0


def test_the_pi_baseline_is_the_zero_supplementary_action():
    env = gym.make("WindGrid/TwoArea-v0")
    pi = PIBaseline(env)
    assert np.array_equal(pi.step(np.zeros(9), 0.0), np.zeros(2, np.float32))
    ag = GrHDP(env, seed=0, **POWER_SYSTEM).learn(60)
    assert ag.trial == 1 and ag.num_timesteps >= 59


@pytest.mark.slow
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
