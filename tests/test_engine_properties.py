"""Engine properties: steady flat start, step-size convergence, batch = separate runs, exact event timing."""

import tomllib

import numpy as np
import pytest

from wind_grid_envs.sim import BusFault, LineClose, LineTrip, Simulation, SimulationError, build_system
from wind_grid_envs.sim.case import CASES_DIR, parse_case
from wind_grid_envs.sim.engine.simulation import DEFAULT_STEP_S


@pytest.mark.parametrize(
    "case,variant",
    [
        ("kundur_andes", None),
        ("kundur_book", None),
        ("kundur_book", "manual_excitation"),
        ("kundur_book", "no_pss"),
    ],
)
def test_flat_start_holds_every_state_within_1e6_for_10_s(case, variant):
    system = build_system(case, variant=variant)
    sim = Simulation(system, h=DEFAULT_STEP_S)
    traj = sim.run(10.0, record_dt=0.1)
    drift = np.max(np.abs(traj.x[0] - system.x0[None, :]))
    print(f"{case}/{variant}: max state drift over 10 s = {drift:.2e}")
    assert sim.stable[0]
    assert drift < 1e-6


def _worst_relative_change(case, events, tf, h):
    system = build_system(case)
    t_eval = np.round(np.arange(0.0, tf + 1e-9, 0.01), 10)
    sim_a = Simulation(system, events=events, h=h)
    sim_b = Simulation(system, events=events, h=h / 2)
    a = sim_a.run(tf, t_eval=t_eval).columns()
    b = sim_b.run(tf, t_eval=t_eval).columns()
    assert sim_a.stable[0] and sim_b.stable[0], (sim_a.status_text(), sim_b.status_text())
    worst, name = 0.0, ""
    for k in a:
        if k == "t":
            continue
        span = np.ptp(b[k])
        if span < 1e-9:  # a signal that does not move: compare absolutely
            rel = np.max(np.abs(a[k] - b[k])) / 1e-9
        else:
            rel = np.max(np.abs(a[k] - b[k])) / span
        if rel > worst:
            worst, name = rel, k
    return worst, name


@pytest.mark.parametrize("case,bus", [("kundur_andes", 8), ("kundur_book", 8), ("kundur_book", 7)])
def test_halving_the_default_step_changes_no_signal_by_more_than_half_a_percent(case, bus):
    events = [
        BusFault(bus, 1.0, 1.1, 0.0, 1e-4),
        LineTrip("Line_8" if case == "kundur_andes" else "L8-9a", 1.1),
    ]
    worst, name = _worst_relative_change(case, events, 10.0, DEFAULT_STEP_S)
    print(f"{case} bus {bus}: worst change {worst * 100:.4f} % of range ({name})")
    assert worst < 0.005


def _mutated_book(load_scale):
    raw = tomllib.loads((CASES_DIR / "kundur_book.toml").read_text())
    for row in raw["load"]["rows"]:
        row[2] *= load_scale
    for row in raw["generator"]["rows"]:
        if row[2] == "pv":
            row[3] *= load_scale
    return build_system(parse_case(raw))


def test_batch_of_8_different_faults_and_systems_equals_8_separate_runs():
    base = build_system("kundur_book")
    lighter = _mutated_book(0.9)
    systems = [base, base, lighter, base, lighter, base, base, lighter]
    events = [
        [BusFault(8, 1.0, 1.1)],
        [BusFault(7, 0.5, 0.58, 0.01, 0.0)],
        [BusFault(9, 1.0, 1.05, 0.0, 0.02)],
        [LineTrip("L7-8a", 0.3), LineClose("L7-8a", 1.3)],
        [BusFault(7, 0.2, 0.3), LineTrip("L7-8b", 0.3)],
        [],
        [BusFault(10, 1.234, 1.3017)],
        [BusFault(3, 0.8, 0.9, 5.29, 0.0, "ohm")],
    ]
    t_eval = np.arange(0.0, 3.0001, 0.01)
    batch = Simulation(systems, events=events, h=DEFAULT_STEP_S)
    tb = batch.run(3.0, t_eval=t_eval)
    assert batch.B == 8
    for b in range(8):
        single = Simulation(systems[b], events=events[b], h=DEFAULT_STEP_S)
        ts = single.run(3.0, t_eval=t_eval)
        assert single.stable[0] and batch.stable[b], single.status_text()
        assert np.array_equal(tb.x[b], ts.x[0]), f"system {b} differs"
        assert np.array_equal(tb.va[b], ts.va[0])
    # and the eight runs really are different
    assert len({tb.x[b, -1, 1] for b in range(8)}) == 8


def test_serial_and_threaded_kernels_give_identical_trajectories(andes_system):
    ev = [BusFault(8, 1.0, 1.1)]
    sa = Simulation(andes_system, events=ev, batch=3, parallel=True)
    sb = Simulation(andes_system, events=ev, batch=3, parallel=False)
    a, b = sa.run(3.0), sb.run(3.0)
    assert np.array_equal(a.x, b.x)
    spec = [(0, 7, 0, 0), (2, 0, 2, 1)]  # |V| at bus position 7, delta_1 - delta_3
    sa.measurement_plan(spec)
    sb.measurement_plan(spec)
    assert np.array_equal(sa.measure(), sb.measure())


def test_small_batches_default_to_the_serial_kernels(andes_system):
    """A threaded call waits for all its threads, which stalls small batches on a loaded machine."""
    from wind_grid_envs.sim.engine.simulation import PARALLEL_MIN_BATCH

    assert not Simulation(andes_system).parallel
    assert Simulation(andes_system, batch=PARALLEL_MIN_BATCH).parallel
    assert Simulation(andes_system, batch=2, parallel=True).parallel


def test_events_take_effect_at_their_exact_time_between_grid_points(andes_system):
    """A fault at 1.0013 s with h = 5 ms: the sample at 1.0013 is pre-fault, 1.00131 is faulted."""
    sim = Simulation(andes_system, events=[BusFault(8, 1.0013, 1.1)], h=DEFAULT_STEP_S)
    cols = sim.run(1.2, t_eval=np.array([1.0, 1.0013, 1.00131, 1.0999, 1.1, 1.10001])).columns()
    v8 = cols["V_B8"]
    assert v8[0] > 0.9 and v8[1] > 0.9
    assert v8[2] < 0.01 and v8[3] < 0.01 and v8[4] < 0.01
    assert v8[5] > 0.5


def test_stepping_in_control_intervals_equals_one_long_call(andes_system):
    ev = [BusFault(8, 1.0, 1.1)]
    one = Simulation(andes_system, events=ev)
    one.advance(3.0)
    many = Simulation(andes_system, events=ev)
    for i in range(1, 151):
        many.advance(0.02 * i)
    assert np.array_equal(one.x, many.x)


def _gencls_case():
    """kundur_andes with every GENROU replaced by a classical machine (same M, ra, x'd), no exciter."""
    raw = tomllib.loads((CASES_DIR / "kundur_andes.toml").read_text())
    g = raw.pop("genrou")
    raw.pop("exdc2")
    cols = g["columns"]
    keep = ["id", "gen", "sn_mva", "vn_kv", "M", "D", "ra", "xd1"]
    raw["gencls"] = {
        "source": g["source"],
        "units": {k: v for k, v in g["units"].items() if k in keep},
        "columns": keep,
        "rows": [[r[cols.index(k)] for k in keep] for r in g["rows"]],
    }
    return build_system(parse_case(raw))


def test_gencls_machines_hold_steady_state_and_swing_after_a_fault():
    system = _gencls_case()
    # the machine family's 6 slots each (delta, omega used) and the governor family's 2 (TGOV1's, the widest model
    # of the case): the case keeps TGOV1
    assert system.n_states == 4 * 6 + 4 * 2 and int(system.state_mask.sum()) == 4 * 2 + 4 * 2
    flat = Simulation(system).run(5.0, record_dt=0.1)
    assert np.max(np.abs(flat.x[0] - system.x0)) < 1e-6
    sim = Simulation(system, events=[BusFault(8, 1.0, 1.05)])
    cols = sim.run(5.0).columns()
    assert sim.stable[0]
    assert np.ptp(cols["omega_G1"]) > 1e-3
    from wind_grid_envs.sim.studies.modal import modal_analysis

    modes = modal_analysis(system)
    em = modes.electromechanical()
    assert len(em) == 3 and 0.4 < modes.freq_hz[em[0]] < 0.9


@pytest.mark.parametrize("variant", ["manual_excitation", "no_pss"])
def test_replace_system_refuses_other_control_models(variant):
    sim = Simulation(build_system("kundur_book"))
    with pytest.raises(SimulationError, match="structure.*(exciter|PSS)"):
        sim.replace_system(0, build_system("kundur_book", variant=variant))
    with pytest.raises(SimulationError, match="structure"):  # as a batch is refused at construction
        Simulation([build_system("kundur_book"), build_system("kundur_book", variant=variant)])
