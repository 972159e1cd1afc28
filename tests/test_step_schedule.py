"""The step schedule: fine RK4 steps within a window after every event, coarse ones elsewhere."""

import numpy as np
import pytest

from benchmarks.studies.step_schedule import CHOSEN, random_inputs, scenario, worst_change
from wind_grid_envs.sim import BusFault, LineTrip, Simulation, SimulationError, build_system

WIND_CASES = ["two_area_wind_s1", "two_area_wind_s2", "zhangdong"]
#: the schedule measured by benchmarks/studies/step_schedule.py to keep every check below 0.5 % on every wind case
COARSE, WINDOW_S = CHOSEN


def _run(system, ev, t0, t_eval, h, n, window, inputs=()):
    sim = Simulation(system, events=ev, h=h, coarse_step_multiple=n, event_window_s=window)
    sim.reset(t0)
    cols = sim.run(float(t_eval[-1]), t_eval=t_eval, inputs=inputs).columns()
    assert sim.stable[0]
    return cols


@pytest.mark.parametrize("case", WIND_CASES)
def test_halving_every_step_of_the_schedule_changes_no_signal_by_more_than_half_a_percent(case):
    system, ev, t0, t_eval = scenario(case)
    h = Simulation(system).h
    a = _run(system, ev, t0, t_eval, h, COARSE, WINDOW_S)
    b = _run(system, ev, t0, t_eval, h / 2, COARSE, WINDOW_S)
    worst, name = worst_change(a, b)
    print(f"{case}: {COARSE} x {h * 1e3} ms outside {WINDOW_S} s windows, halved: {worst * 100:.3f} % ({name})")
    assert worst < 0.005


@pytest.mark.parametrize("case", ["two_area_wind_s2", "zhangdong"])
def test_under_random_control_inputs_the_schedule_stays_within_half_a_percent_of_a_fine_uniform_run(case):
    """An agent's piecewise-constant actions are not events: their transients run on the coarse step."""
    system, ev, t0, t_eval = scenario(case)
    h = Simulation(system).h
    inputs = random_inputs(system, ev, float(t_eval[-1]))
    a = _run(system, ev, t0, t_eval, h, COARSE, WINDOW_S, inputs)
    ref = _run(system, ev, t0, t_eval, h / 4, 1, 0.0, inputs)
    worst, name = worst_change(a, ref)
    print(f"{case} with random inputs: {worst * 100:.3f} % ({name})")
    assert worst < 0.005


def test_a_window_covering_the_whole_run_is_the_uniform_fine_step_bit_for_bit():
    """Started at the fault, every step lies in a 100 s window: the schedule is then the uniform stepping."""
    system, ev, _, _ = scenario("two_area_wind_s1")
    t_on = ev[0].t_on_s
    t_eval = np.round(np.arange(t_on, t_on + 2.0, 0.01), 10)
    h = Simulation(system).h
    uniform = _run(system, ev, t_on, t_eval, h, 1, 0.0)
    covered = _run(system, ev, t_on, t_eval, h, 4, 100.0)
    for k in uniform:
        np.testing.assert_array_equal(covered[k], uniform[k], err_msg=k)
    default = Simulation(system, events=ev)
    assert (default.coarse_step_multiple, default.event_window_s) == (2, 0.1)  # the wind cases' default schedule
    other = Simulation(build_system("kundur_andes"))  # the validation cases keep uniform steps
    assert (other.coarse_step_multiple, other.event_window_s) == (1, 0.0)


def test_coarse_steps_end_on_the_coarse_grid_so_a_batch_member_with_other_events_does_not_change_the_others():
    system = build_system("two_area_wind_s1")
    ev_a = [BusFault(7, 1.0, 1.1)]
    ev_b = [BusFault(9, 1.013, 1.087), LineTrip("L8-9a", 1.5)]
    kw = dict(h=0.0025, coarse_step_multiple=4, event_window_s=0.1)
    alone = Simulation(system, events=ev_a, **kw)
    alone.reset()
    a = alone.run(3.0, record_dt=0.01).columns()
    both = Simulation([system, system], events=[ev_a, ev_b], **kw)
    both.reset()
    traj = both.run(3.0, record_dt=0.01)
    for k in a:
        np.testing.assert_array_equal(traj.columns(0)[k], a[k], err_msg=k)
    assert np.max(np.abs(traj.columns(1)["omega_G1"] - a["omega_G1"])) > 1e-4  # the other member did differ


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(coarse_step_multiple=0), "coarse_step_multiple"),
        (dict(coarse_step_multiple=2.5), "coarse_step_multiple"),
        (dict(coarse_step_multiple=True), "coarse_step_multiple"),
        (dict(event_window_s=-0.1), "event_window_s"),
        (dict(event_window_s=float("nan")), "event_window_s"),
        (dict(event_window_s="0.1"), "event_window_s"),
    ],
)
def test_a_bad_schedule_is_refused_by_name(kw, field):
    with pytest.raises(SimulationError, match=field):
        Simulation(build_system("two_area_wind_s1"), **kw)


def _episode(env_id, **kw):
    import gymnasium as gym

    import wind_grid_envs  # noqa: F401

    env = gym.make(env_id, **kw)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(1)
    out, cost = [obs], 0.0
    while True:
        obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        out.append(obs)
        cost -= r
        if term or trunc:
            return np.array(out), cost


def test_an_env_with_the_schedule_sees_the_uniform_envs_observations_and_cost_under_random_actions():
    uniform, c_uniform = _episode("WindGrid/TwoAreaWeak-v0")
    scheduled, c_scheduled = _episode("WindGrid/TwoAreaWeak-v0", coarse_step_multiple=COARSE, event_window_s=WINDOW_S)
    assert uniform.shape == scheduled.shape
    assert np.max(np.abs(scheduled - uniform)) < 0.005 * np.ptp(uniform)
    assert c_scheduled == pytest.approx(c_uniform, rel=1e-3)


def test_the_native_vector_env_inherits_the_schedule():
    import gymnasium as gym

    import wind_grid_envs  # noqa: F401

    venv = gym.make_vec("WindGrid/TwoArea-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        coarse_step_multiple=COARSE, event_window_s=WINDOW_S)  # fmt: skip
    assert (venv.unwrapped.core.sim.coarse_step_multiple, venv.unwrapped.core.sim.event_window_s) == (COARSE, WINDOW_S)
