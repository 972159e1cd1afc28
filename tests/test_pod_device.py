"""The POD as a device of the case file (``[pod_leadlag]``, ``wind_grid_envs/sim/models/pod.py``): the paper
cases' ``pod`` variants hold their flat start, their linearisation has the closed-loop modes that
``agents.linear_control`` predicts from the PI-only plant and the POD's transfer function, the Scenario I fault
with the device matches the env with ``agents.POD`` acting up to the sampling, the tie-power input follows a trip,
and malformed tables are refused by name."""

from __future__ import annotations

import copy
import tomllib
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

import wind_grid_envs  # noqa: F401  (registers the ids)
from agents import POD, PIBaseline
from agents.linear_control import closed_loop_mode, continuous_closed_loop
from agents.pod import action_unit_channels, load_settings
from benchmarks.episodes import post_fault_metrics, run_episode
from wind_grid_envs.envs import scenarios
from wind_grid_envs.sim import CaseError, LineTrip, Simulation, build_system
from wind_grid_envs.sim.case import CASES_DIR, parse_case
from wind_grid_envs.sim.engine import kernel
from wind_grid_envs.sim.models.layout import NDP, PD_TIE0, PD_U0
from wind_grid_envs.sim.models.pod import pod_inputs
from wind_grid_envs.sim.studies.modal import linearise

IDS = {"two_area_wind_s1": "WindGrid/TwoArea-v0", "two_area_wind_s2": "WindGrid/TwoAreaWeak-v0",
       "zhangdong": "WindGrid/Zhangdong-v0"}  # fmt: skip
SCENARIO_KEY = {"two_area_wind_s1": "two_area_1", "two_area_wind_s2": "two_area_2", "zhangdong": "zhangdong"}


def _raw(name: str) -> dict:
    """A case file as parse_case takes it (its included parameter sets merged in, as load_case does)."""
    p = CASES_DIR / f"{name}.toml"
    raw = tomllib.loads(p.read_text())
    for inc in raw["case"].get("include", []):
        for key, val in tomllib.loads((p.parent / inc).read_text()).items():
            raw.setdefault(key, {}).update(val)
    return raw


@pytest.mark.parametrize("case", list(IDS))
def test_flat_start_with_the_pod_holds_every_state_for_10_s(case):
    """Measured drift: 8e-14 (S1), 1.3e-12 (S2), 2.8e-12 (Zhangdong): the level of the cases without the POD."""
    system = build_system(case, variant="pod")
    assert system.pod_ids and system.state_names[-3].startswith("pod_w_P")
    sim = Simulation(system)
    traj = sim.run(10.0, record_dt=0.5)
    drift = np.max(np.abs(traj.x[0] - system.x0[None, :]))
    print(f"{case}/pod: max state drift over 10 s = {drift:.2e}")
    assert sim.stable[0]
    assert drift < 1e-10
    assert np.all(system.x0[system.pod_offset(0) :] == 0.0)  # every POD state starts at 0 (washout output 0)


@pytest.mark.parametrize("case", list(IDS))
def test_pod_input_at_the_steady_state_is_the_envs_reference_signal(case):
    """u0 of each POD row is the env's pre-fault value of the signal agents.POD reads (P12 in pu of one unit's
    rating, the bus-15 voltage, the farm power in pu of its rating)."""
    system = build_system(case, variant="pod")
    env = gym.make(IDS[case])
    _, info = env.reset(seed=0)
    names = {"p_tie": "p12_pu", "v_bus": "v_b15_pu", "p_farm": "p_b15_pu"}
    for i, kind in enumerate(system.case["pod_leadlag"]["input"]):
        assert abs(system.podp[i, PD_U0] - info["ref"][names[kind]]) < 1e-9, kind


@pytest.mark.parametrize("case", list(IDS))
def test_linearisation_with_the_pod_device_has_the_predicted_closed_loop_modes(case):
    """modal.linearise of the ``pod`` variant against agents.linear_control's continuous closed loop of the env's
    PI-only LinearModel with the POD's H(s) (benchmarks/studies/tune_pod.py's 'closed-loop modes (continuous ...)'):
    two central-difference linearisations of the same equations (relative step 1e-6, so rounding errors of
    about 1e-16 / 1e-6 = 1e-10 in the matrix entries). Measured: the target mode within 1.4e-11 (S1), 1.3e-10
    (S2), 3.0e-11 (Zhangdong) relative; every mode within 1.2e-9 of max(|lambda|, 1)."""
    env = gym.make(IDS[case]).unwrapped
    lm = env.linear_model()
    chans = action_unit_channels(case, lm, env.action_limits_pu)
    re, im = load_settings()[case]["mode_open"]
    eig_open = np.linalg.eigvals(lm.a)
    lam_open = eig_open[np.argmin(np.abs(eig_open - complex(re, im)))]
    lam_pred = closed_loop_mode(lm, chans, lam_open)
    pred = np.linalg.eigvals(continuous_closed_loop(lm, chans))
    dev = np.linalg.eigvals(linearise(build_system(case, variant="pod")).a)
    assert len(dev) == len(pred)  # the POD's used states are the closed loop's controller states
    lam_dev = dev[np.argmin(np.abs(dev - lam_pred))]
    rel = abs(lam_dev - lam_pred) / abs(lam_pred)
    worst = max(np.min(np.abs(dev - e)) / max(abs(e), 1.0) for e in pred)
    print(f"{case}: open {lam_open:.4f}, predicted {lam_pred:.6f}, device {lam_dev:.6f}, rel {rel:.1e}, "
          f"every mode {worst:.1e}")  # fmt: skip
    assert rel < 1e-8
    assert worst < 1e-7
    assert -lam_pred.real / abs(lam_pred) > -lam_open.real / abs(lam_open) + 0.04  # the POD damps the target mode


def _episode(case: str, controller, control_dt: float, device: bool) -> dict:
    steps = int(round(525 * 0.02 / control_dt))
    key = SCENARIO_KEY[case]
    base = scenarios.PAPER_SCENARIOS[key]
    if device:
        scenarios.PAPER_SCENARIOS[key] = replace(base, variant="pod")
    try:
        env = gym.make(IDS[case], control_dt=control_dt, max_episode_steps=steps)
        return run_episode(env, controller(env), {"seed": 0})
    finally:
        scenarios.PAPER_SCENARIOS[key] = base


def test_scenario_1_with_the_pod_device_matches_the_pod_agent_up_to_the_sampling():
    """Scenario I's fault, the plant with the POD device and zero actions (PI-only agent) against the plain plant
    with agents.POD acting (Tustin at the control interval, output held): the post-fault dP12 and cost agree, and
    the difference shrinks in proportion to the control interval (a first-order sampling effect: the held output
    lags by about half an interval). Measured max |dP12 difference| (pu of a unit's rating, range 0.556): 5.3e-3
    at 20 ms, 2.9e-3 at 10 ms (1.0e-3 at 5 ms); cost 36.33 (agent) vs 36.53 (device), -0.54 %; without any POD
    the plant differs from the device run by 3.9e-2, 7x more."""
    diffs = {}
    for dt in (0.02, 0.01):
        agent = _episode("two_area_wind_s1", POD, dt, device=False)
        device = _episode("two_area_wind_s1", PIBaseline, dt, device=True)
        assert agent["stable"] and device["stable"]
        post = agent["t"] > agent["fault_on_s"] + 1e-9
        ya, yd = agent["signals"]["p12_pu"][post], device["signals"]["p12_pu"][post]
        diffs[dt] = float(np.max(np.abs(ya - yd)))
        if dt == 0.02:
            pi = _episode("two_area_wind_s1", PIBaseline, dt, device=False)
            y_pi = pi["signals"]["p12_pu"][post]
            ca, cd = post_fault_metrics("two_area", agent)["cost"], post_fault_metrics("two_area", device)["cost"]
            cp = post_fault_metrics("two_area", pi)["cost"]
            print(f"dt 20 ms: max |dP12 diff| {diffs[dt]:.2e} of range {np.ptp(yd):.3f}; cost agent {ca:.3f}, "
                  f"device {cd:.3f}, PI {cp:.3f}")  # fmt: skip
            assert diffs[dt] < 0.015 * np.ptp(yd)
            assert abs(ca - cd) < 0.01 * cd
            assert cd < 0.95 * cp  # the device damps as the agent does
            assert float(np.max(np.abs(y_pi - yd))) > 5 * diffs[dt]
    print(f"max |dP12 diff|: 20 ms {diffs[0.02]:.2e}, 10 ms {diffs[0.01]:.2e}")
    assert diffs[0.01] < 0.65 * diffs[0.02]


def test_tie_power_input_drops_a_tripped_circuit_as_the_measurement_does():
    """The kernel's tie power (circuit-end voltages and pi admittances of the network in force) against the
    measurement path (kernel.measure, the env's P12) after one tie circuit trips."""
    system = build_system("two_area_wind_s1", variant="pod")
    trip = system.branches.ids[system.tie_branches[0]]
    sim = Simulation(system, events=[LineTrip(trip, 0.5)])
    spec = []
    for k in system.tie_branches:
        from_in_1 = system.case["bus"]["area"][system.branches.f[k]] == 1
        spec.append([kernel.M_PBRANCH_FROM if from_in_1 else kernel.M_PBRANCH_TO, k, 0, 0])
    sim.measurement_plan(spec)
    sim.advance(1.0)
    assert sim.topo[0] == 1
    p_meas = sim.measure()[0, 0] * system.case.base_mva / system.case["pod_leadlag"]["input_base_mva"][0]
    dp = np.ascontiguousarray(sim.dfig_params[0].reshape(-1, NDP))
    u = pod_inputs(sim.x[0], sim.va[0], sim.pod_a, sim.podp[0, 1], dp, sim.dfig_a, sim.systems[0].dfig_offset(0))
    assert abs(u[0] - p_meas) < 1e-12
    assert abs(u[0] - system.podp[0, PD_U0]) > 1e-3  # the flow moved after the trip
    assert np.all(sim.podp[0, 1, 0, PD_TIE0 : PD_TIE0 + 4] == 0.0)  # the tripped circuit's admittances are out


def _pod_raw(case: str = "two_area_wind_s1"):
    raw = _raw(case)
    return raw, raw["variants"]["pod"]["add"]["pod_leadlag"]


def _set(tb: dict, col: str, value, row: int = 0) -> None:
    tb["rows"][row][tb["columns"].index(col)] = value


def _drop(tb: dict, col: str) -> None:
    i = tb["columns"].index(col)
    tb["columns"].pop(i)
    for r in tb["rows"]:
        r.pop(i)


@pytest.mark.parametrize("mutate,field", [
    (lambda tb: _drop(tb, "T2"), "T2"),
    (lambda tb: _set(tb, "TW", -1.0), "TW"),
    (lambda tb: _set(tb, "TW", 0.0), "TW"),
    (lambda tb: _set(tb, "T3", -0.1), "T3"),
    (lambda tb: _set(tb, "T2", 0.0), "T2"),
    (lambda tb: _set(tb, "input", "omega"), "input"),
    (lambda tb: _set(tb, "output", "dp_ref"), "output"),
    (lambda tb: _set(tb, "output_id", 7), "output_id"),
    (lambda tb: _set(tb, "input_base_mva", 0.0), "input_base_mva"),
    (lambda tb: _set(tb, "input_id", 3), "input_id"),
    (lambda tb: _set(tb, "limit_pu", -0.02), "limit_pu"),
])  # fmt: skip
def test_a_bad_pod_table_is_refused_naming_the_field(mutate, field):
    raw, tb = _pod_raw()
    mutate(tb)
    with pytest.raises(CaseError, match=rf"\[pod_leadlag\].*'{field}'"):
        parse_case(raw, variant="pod")


def test_a_bad_zhangdong_pod_row_names_its_field():
    raw, tb = _pod_raw("zhangdong")
    _set(tb, "input_id", 99, row=1)  # p_farm of a farm that does not exist
    with pytest.raises(CaseError, match=r"\[pod_leadlag\] row 1 .*'input_id'.*farm"):
        parse_case(raw, variant="pod")
    raw, tb = _pod_raw("zhangdong")
    _set(tb, "input_id", 99, row=0)  # v_bus of a bus that does not exist
    with pytest.raises(CaseError, match=r"\[pod_leadlag\] row 0 .*'input_id'.*bus"):
        parse_case(raw, variant="pod")


def test_a_variant_cannot_add_a_table_the_case_has():
    raw, tb = _pod_raw()
    raw["variants"]["pod"]["add"]["statcom"] = copy.deepcopy(raw["statcom"])
    with pytest.raises(CaseError, match=r"adds table \[statcom\]"):
        parse_case(raw, variant="pod")
