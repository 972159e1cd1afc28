"""Numerical robustness: faults at every bus of each wind system, with durations up to and past the critical
clearing time, either recover or are reported unstable (never a NaN run); the Scenario I critical clearing time
found by bisection, and Scenario II's against it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wind_grid_envs.sim import BusFault, build_system
from wind_grid_envs.sim.studies.stability import (
    StabilityStudyError,
    critical_clearing_time,
    fault_outcome,
    simulate_fault,
)

DURATIONS_S = (0.05, 0.15, 0.3, 0.6)


@pytest.mark.parametrize("case", ["two_area_wind_s1", "two_area_wind_s2", "zhangdong", "kundur_andes", "kundur_book"])
def test_a_fault_at_every_bus_recovers_or_is_reported_unstable(case):
    system = build_system(case)
    t_on = 1.0
    outcomes = {}
    for bus in system.bus_ids:
        for kind in ("3ph", "1phg"):
            for d in DURATIONS_S:
                f = BusFault(bus, t_on, t_on + d, r=0.01, x=0.0, unit="ohm", kind=kind)
                sim = simulate_fault(system, f, observe_s=3.0)  # from 0.5 s to 3 s after clearing
                if sim.stable[0]:
                    assert np.all(np.isfinite(sim.x)), (bus, kind, d)
                    assert np.all(np.isfinite(sim.va)), (bus, kind, d)
                else:
                    text = sim.status_text()
                    assert " at t = " in text and sim.t_fail[0] >= t_on, (bus, kind, d, text)
                outcomes[(bus, kind, d)] = bool(sim.stable[0])
    n_stable = sum(outcomes.values())
    print(f"{case}: {n_stable} of {len(outcomes)} faults stable")
    # both outcomes occur: short remote faults recover, and the stability boundary is inside the sweep
    assert 0 < n_stable < len(outcomes)
    # a longer fault at the same bus is never more stable than a shorter one (3ph, the severe kind)
    for bus in system.bus_ids:
        seq = [outcomes[(bus, "3ph", d)] for d in DURATIONS_S]
        assert seq == sorted(seq, reverse=True), (bus, seq)


@pytest.fixture(scope="module")
def s1_cct():
    """(system, fault, bracket) of the Scenario I fault's critical clearing time, bisection to 1 ms."""
    system = build_system("two_area_wind_s1")
    fault = system.scenario_events[0]  # three-phase at B9, 5.0 s, 0.01 ohm
    return system, fault, critical_clearing_time(system, fault, 0.05, 1.0, tol_s=1e-3)


def test_critical_clearing_time_of_the_scenario_i_fault_by_bisection(s1_cct):
    system, fault, (lo, hi) = s1_cct
    print(f"Scenario I critical clearing time: {lo * 1e3:.1f}-{hi * 1e3:.1f} ms")
    assert hi - lo <= 1e-3
    assert fault_outcome(system, dataclasses.replace(fault, t_off_s=fault.t_on_s + lo))[0]
    assert not fault_outcome(system, dataclasses.replace(fault, t_off_s=fault.t_on_s + hi))[0]
    assert lo > fault.t_off_s - fault.t_on_s  # the paper's 100 ms fault is inside the stability region
    with pytest.raises(StabilityStudyError, match="still stable"):
        critical_clearing_time(system, fault, 0.05, 0.1)
    lo0, hi0 = critical_clearing_time(system, fault, 0.0, 1.0, tol_s=0.05)  # a bracket from "no fault at all"
    assert lo0 <= lo < hi <= hi0 and hi0 - lo0 <= 0.05


def test_scenario_ii_critical_clearing_times_against_scenario_i(s1_cct):
    """Critical clearing times (bisection to 1 ms) of the three-phase 0.01 ohm fault, PI only: Scenario II's are
    shorter than Scenario I's for the same fault location (B9, Scenario I's, and B8, Scenario II's); the paper's
    100 ms Scenario II fault is inside the stability region; and, as its case notes say, Scenario II's own fault
    at B8 has a longer critical clearing time than Scenario I's own fault at B9."""
    s1, f1, (s1_b9_lo, s1_b9_hi) = s1_cct
    s2 = build_system("two_area_wind_s2")
    f2 = s2.scenario_events[0]  # three-phase at B8, 1.5 s, 0.01 ohm
    s2_b8 = critical_clearing_time(s2, f2, 0.1, 1.0, tol_s=1e-3)
    s2_b9 = critical_clearing_time(s2, dataclasses.replace(f2, bus=9), 0.05, 1.0, tol_s=1e-3)
    s1_b8 = critical_clearing_time(s1, dataclasses.replace(f1, bus=8), 0.1, 3.0, tol_s=1e-3)
    print(
        f"critical clearing times, Scenario II vs I: B9 {s2_b9[0] * 1e3:.1f}-{s2_b9[1] * 1e3:.1f} ms vs "
        f"{s1_b9_lo * 1e3:.1f}-{s1_b9_hi * 1e3:.1f} ms; B8 {s2_b8[0] * 1e3:.1f}-{s2_b8[1] * 1e3:.1f} ms vs "
        f"{s1_b8[0] * 1e3:.1f}-{s1_b8[1] * 1e3:.1f} ms"
    )
    assert s2_b9[1] < s1_b9_lo and s2_b8[1] < s1_b8[0]  # shorter at either location
    assert s2_b8[0] > f2.t_off_s - f2.t_on_s  # the paper's 100 ms fault near B8 is survived
    assert s2_b8[0] > s1_b9_hi  # own fault against own fault: longer (case notes)
