"""The engineer's baselines: the linearisation's input and output matrices against the simulator, the
POD's closed-loop eigenvalues against its target, POD and LQR against PI on the paper's scenarios, the LQR's
handling of the lagged reward terms, the env's oracle option."""

import gymnasium as gym
import numpy as np
import pytest
import scipy.linalg as sla

import wind_grid_envs  # noqa: F401
from agents import LQR, POD, InfoFeed, PIBaseline
from agents.linear_control import (
    closed_loop_mode,
    continuous_closed_loop,
    damping,
    discrete_closed_loop,
    dlqr,
    tustin,
    without_marginal_modes,
    zoh,
)
from agents.lqr import REWARD_ANGLE_WEIGHT, REWARD_LAG_WEIGHTS, reward_output_weights
from agents.pod import action_unit_channels, channel_from_settings, load_settings, observation_layout
from benchmarks.episodes import post_fault_metrics, run_episode
from wind_grid_envs.envs import core
from wind_grid_envs.envs.scenarios import PAPER_SCENARIOS
from wind_grid_envs.sim import Simulation
from wind_grid_envs.sim.studies.modal import linearise

IDS = {"two_area_wind_s1": "WindGrid/TwoArea-v0", "two_area_wind_s2": "WindGrid/TwoAreaWeak-v0",
       "zhangdong": "WindGrid/Zhangdong-v0"}  # fmt: skip


@pytest.mark.parametrize("key", ["two_area_1", "zhangdong"])
def test_input_and_output_matrices_match_a_simulated_input_step(key):
    """x(T) - x0 after holding du for one control interval T is B_d(T) du = int_0^T e^{As} ds B du (ZOH) to
    first order: central differences of the simulator (du = +-1e-4 pu) against the linearisation's B, and the
    measured outputs against C dx. Measured: 1.2e-5 (B) relative at T = 20 ms, the RK4 truncation at h = 2.5 ms,
    so the simulation runs uniform steps of h (the case's step schedule would take 5 ms steps here, where no
    event is near: 2.4e-4, RK4's h^4 truncation 16 times larger, a property of the step and not of the model)."""
    system = PAPER_SCENARIOS[key].system()
    env_like = gym.make("WindGrid/TwoArea-v0" if key == "two_area_1" else "WindGrid/Zhangdong-v0").unwrapped
    spec = env_like.core.spec
    lm = linearise(system, spec)
    assert np.allclose(lm.d, 0.0)
    T, du = 0.02, 1e-4
    _, bd = zoh(lm.a, lm.b, T)
    for k, name in enumerate(lm.input_names):
        xs, ys = [], []
        for sign in (1.0, -1.0):
            sim = Simulation(system, coarse_step_multiple=1, event_window_s=0.0)
            sim.measurement_plan(spec)
            sim.set_inputs(**{("dq_ref" if name.startswith("dq") else "dv_ref"): sign * du})
            sim.advance(T)
            xs.append(sim.x[0, lm.state_index].copy())
            ys.append(sim.measure()[0].copy())
        dx_du = (xs[0] - xs[1]) / (2 * du)
        assert np.linalg.norm(dx_du - bd[:, k]) <= 1e-4 * np.linalg.norm(bd[:, k]), name
        dy_du = (ys[0] - ys[1]) / (2 * du)
        assert np.allclose(dy_du, lm.c @ dx_du, rtol=1e-5, atol=1e-7 * np.abs(dy_du).max()), name


def test_linearisation_is_an_equilibrium_before_the_fault_and_not_after_a_trip():
    env = gym.make("WindGrid/Zhangdong-v0").unwrapped
    assert env.network_count == 3  # pre-fault, fault on, cleared with the 12-13 circuit out
    assert np.abs(env.linear_model(0).f0).max() < 1e-8
    assert np.abs(env.linear_model(2).f0).max() > 1e-4


def _action_unit_channels(case: str, env):
    """The env's linear model and the settings' channels in its action units."""
    lm = env.linear_model()
    return lm, action_unit_channels(case, lm, env.action_limits_pu)


@pytest.mark.parametrize("case", list(IDS))
def test_pod_closed_loop_eigenvalues_meet_the_target_damping(case):
    """The POD as a linear block in feedback with (A, B, C, D): the target mode (followed from the open loop as
    the gains grow) reaches the settings' target in the sampled loop the env runs and >= 15 % in the continuous
    loop, and no mode is unstable."""
    env = gym.make(IDS[case]).unwrapped
    table = load_settings()[case]
    lm, chans = _action_unit_channels(case, env)
    lam0 = complex(*table["mode_open"])
    assert np.min(np.abs(np.linalg.eigvals(lm.a) - lam0)) < 1e-4  # the file's open-loop mode is this plant's
    assert damping(lam0) < 0.15 or case == "two_area_wind_s2"  # Scenario II's mode is at 16.3 % already
    sampled = closed_loop_mode(lm, chans, lam0, env.control_dt)
    continuous = closed_loop_mode(lm, chans, lam0)
    assert damping(sampled) >= table["target_damping"] - 1e-6
    assert damping(sampled) >= 0.15 and damping(continuous) >= 0.15
    zd = np.abs(np.linalg.eigvals(discrete_closed_loop(lm, chans, env.control_dt)))
    zc = np.linalg.eigvals(continuous_closed_loop(lm, chans))
    # the zero modes (angle reference, pitch) stay at 0: within 1e-9, or where LAPACK puts the open loop's own
    # zero modes (numpy 2.4.6 puts Scenario I's PI-only plant's at +1.56e-9; the POD's loop leaves it there)
    zero_noise = max(1e-9, 2.0 * float(np.linalg.eigvals(lm.a).real.max()))
    assert zd.max() < 1 + 1e-9 and zc.real.max() < zero_noise


@pytest.mark.parametrize("case", list(IDS))
def test_tune_pod_reproduces_the_settings_file(case):
    """benchmarks/studies/tune_pod.py's design equals the committed agents/pod_settings.toml (physical units; to 1e-4,
    ten times the Nelder-Mead step tolerance of the refinement, as another BLAS may end it elsewhere in that
    box; on this machine the values agree to the file's 8 digits). Designs are compared as transfer functions:
    K sTW/(1 + sTW) (1 + sT1)(1 + sT3) / ((1 + sT2)(1 + sT4)) is the same with T1, T3 or T2, T4 swapped, and the
    refinement can end on either twin (Zhangdong's did when the state vector was reordered, a rounding-level change
    of the linearisation)."""

    def transfer_function(gain, tw, t1, t2, t3, t4, limit):
        return (gain, tw, *sorted((t1, t3)), *sorted((t2, t4)), limit)

    from benchmarks.studies.tune_pod import tune

    r = tune(case)
    table = load_settings()[case]["channel"]
    assert len(table) == len(r["chans"])
    for ch, (p, j, _i, _s) in zip(table, r["chans"], strict=True):
        lim = r["limits"][j]
        _, _, q = channel_from_settings(ch)
        got = transfer_function(p.gain * lim, p.tw_s, p.t1_s, p.t2_s, p.t3_s, p.t4_s, p.limit * lim)
        want = transfer_function(q.gain, q.tw_s, q.t1_s, q.t2_s, q.t3_s, q.t4_s, q.limit)
        assert np.allclose(got, want, rtol=1e-4, atol=0.0), (got, want)


def _cost(env, controller) -> tuple[float, bool]:
    rec = run_episode(env, controller, {"seed": 0})
    return post_fault_metrics(env.unwrapped.kind, rec)["cost"], rec["stable"]


@pytest.mark.parametrize("case", list(IDS))
def test_pod_and_lqr_beat_pi(case):
    """The benchmark's post-fault cost (eq. (9)/(11) summed after the fault), seed 0: POD and the LQR oracle
    below PI-only. Measured: S-I 41.39 / 36.33 / 36.28, S-II 14.57 / 12.06 / 7.45, Zhangdong 1.275 / 0.807 /
    0.732 (PI / POD / LQR)."""
    env = gym.make(IDS[case])
    pi, pi_ok = _cost(env, PIBaseline(env))
    pod, pod_ok = _cost(env, POD(env))
    fenv = InfoFeed(gym.make(IDS[case], oracle_state=True))
    lqr, lqr_ok = _cost(fenv, LQR(fenv))
    assert pi_ok and pod_ok and lqr_ok
    assert pod < pi and lqr < pi, (pi, pod, lqr)


def test_lqr_lagged_reward_terms_collapse_exactly():
    """Eq. (9)/(11) weights y at t, t-1, t-2 by (1, 0.5, 0.1): the LQR on the state augmented with the two
    delayed outputs (stage cost exactly the reward's) has the gain [K, 0, 0], K the LQR with the collapsed
    weight 1.6 on y_k (the module docstring of agents.lqr says why)."""
    env = gym.make("WindGrid/Zhangdong-v0").unwrapped
    lm = env.linear_model()
    qb, proj = without_marginal_modes(lm.a)
    t = qb.T @ proj
    ad, bd = zoh(t @ lm.a @ qb, t @ lm.b, env.control_dt)
    c = lm.c @ qb
    n, m, p = ad.shape[0], bd.shape[1], c.shape[0]
    r = 0.01 * np.eye(m)
    k, _ = dlqr(ad, bd, c.T @ np.diag(reward_output_weights(lm.output_names)) @ c, r)
    w0, w1, w2 = REWARD_LAG_WEIGHTS
    aa = np.zeros((n + 2 * p, n + 2 * p))
    aa[:n, :n] = ad
    aa[n : n + p, :n] = c  # y_{k} becomes the first delayed output
    aa[n + p :, n : n + p] = np.eye(p)
    ba = np.vstack([bd, np.zeros((2 * p, m))])
    qa = sla.block_diag(w0 * c.T @ c, w1 * np.eye(p), w2 * np.eye(p))
    ka, _ = dlqr(aa, ba, qa, r)
    assert np.allclose(ka[:, :n], k, rtol=1e-6, atol=1e-8 * np.abs(k).max())
    assert np.abs(ka[:, n:]).max() < 1e-8 * np.abs(k).max()


def test_oracle_state_in_info():
    env = gym.make("WindGrid/Zhangdong-v0", oracle_state=True)
    n = len(env.unwrapped.linear_model().state_names)
    _, info = env.reset(seed=0)
    assert info["oracle_state"].shape == (n,) and np.abs(info["oracle_state"]).max() < 1e-12
    nets = [info["oracle_network"]]
    for _ in range(40):  # the episode starts 0.5 s before the fault
        _, _, _, _, info = env.step(np.zeros(1, np.float32))
        nets.append(info["oracle_network"])
    assert nets[0] == 0 and 1 in nets and nets[-1] == 2  # fault on at 30.0 s, cleared (and tripped) at 30.15 s
    assert np.abs(info["oracle_state"]).max() > 1e-3
    plain = gym.make("WindGrid/Zhangdong-v0")
    assert "oracle_state" not in plain.reset(seed=0)[1]
    with pytest.raises(ValueError, match="oracle_state"):
        gym.make("WindGrid/Zhangdong-v0", oracle_state=1)
    with pytest.raises(ValueError, match="single-env option"):
        gym.make_vec("WindGrid/Zhangdong-v0", num_envs=2, vectorization_mode="vector_entry_point", oracle_state=True)
    with pytest.raises(ValueError, match="oracle_state=True"):
        LQR(plain)
    with pytest.raises(ValueError, match="needs the env's info"):
        LQR(gym.make("WindGrid/Zhangdong-v0", oracle_state=True)).step(np.zeros(6))


def test_pod_agent_is_its_tustin_filter_in_the_envs_units():
    """A small step in the observed dP12 gives the action the Tustin discretisation of H(s) gives, divided by
    the action scale; the observation layout and reward weights the baselines assume are the env's."""
    env = gym.make("WindGrid/TwoArea-v0")
    pod = POD(env)
    (inp, out, p), *_ = pod.channels
    assert (inp, out) == ("p12", "dv_ref")
    ad, bd, cd, dd = tustin(*p.state_space(), env.unwrapped.control_dt)
    step = 1e-4  # pu of the unit rating: far inside the output limit
    obs = np.zeros(9, np.float32)
    p12_index, p12_scale = observation_layout("two_area")["p12"]
    obs[p12_index] = step / p12_scale
    x = np.zeros(ad.shape[0])
    y = float(obs[6]) * 0.5
    for _ in range(20):
        expect = (float(cd[0] @ x) + dd[0, 0] * y) / env.unwrapped.action_limits_pu[1]
        x = ad @ x + bd[:, 0] * y
        a = pod.step(obs)
        assert a[0] == 0.0 and a[1] == pytest.approx(expect, rel=1e-5, abs=1e-9)
    assert REWARD_LAG_WEIGHTS == core.LAG_WEIGHTS and REWARD_ANGLE_WEIGHT == core.ANGLE_WEIGHT


def test_pod_and_lqr_save_and_load(tmp_path):
    env = gym.make("WindGrid/Zhangdong-v0")
    pod = POD(env)
    pod.save(tmp_path / "pod.json")
    back = POD.load(tmp_path / "pod.json")
    obs = np.linspace(-1, 1, 6).astype(np.float32)
    assert np.array_equal(pod.step(obs), back.step(obs))
    fenv = InfoFeed(gym.make("WindGrid/Zhangdong-v0", oracle_state=True))
    lqr = LQR(fenv, rho=0.05)
    lqr.save(tmp_path / "lqr.json")
    assert LQR.load(tmp_path / "lqr.json", fenv).rho == 0.05
    with pytest.raises(ValueError, match="no POD settings"):
        POD(env, scenario="kundur_book")


@pytest.mark.parametrize("env_id", ["WindGrid/TwoArea-v0", "WindGrid/TwoAreaWECC-v0", "WindGrid/Zhangdong-v0",
                                    "WindGrid/IEEE39Wind-v0"])  # fmt: skip
def test_the_observation_layout_the_task_publishes_is_the_one_the_env_observes(env_id):
    """Through the fault: each signal's value at t, at the index and scale ``env.unwrapped.task`` publishes, is its
    deviation from the pre-fault reference in ``info`` (what the POD reads)."""
    env = gym.make(env_id)
    task = env.unwrapped.task
    layout = task.observation_layout()
    assert list(layout) == list(task.sig_names) and len(layout) * 3 == env.observation_space.shape[0]
    env.reset(seed=0)
    moved = set()
    for _ in range(int(round(0.7 / env.unwrapped.control_dt))):  # the fault comes 0.5 s after the start
        obs, _, _, _, info = env.step(np.zeros(env.action_space.shape))
        for name, (i, scale) in layout.items():
            dev = info[f"{name}_pu"] - info["ref"][f"{name}_pu"]
            assert obs[i] == pytest.approx(np.clip(dev / scale, -10, 10), rel=1e-5, abs=1e-6), name
            moved |= {name} if abs(dev) > 1e-3 else set()
    assert moved == set(layout)  # the fault moved every signal: the check compared real deviations
