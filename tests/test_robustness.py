"""Numerical robustness: faults at every bus of each wind system, with durations up to and past the critical
clearing time, either recover or are reported unstable (never a NaN run); the Scenario I critical clearing time
found by bisection."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wind_grid_envs.sim import BusFault, build_system
from wind_grid_envs.sim.stability import (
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


def test_critical_clearing_time_of_the_scenario_i_fault_by_bisection():
    system = build_system("two_area_wind_s1")
    fault = system.scenario_events[0]  # three-phase at B9, 5.0 s, 0.01 ohm
    lo, hi = critical_clearing_time(system, fault, 0.05, 1.0, tol_s=1e-3)
    print(f"Scenario I critical clearing time: {lo * 1e3:.1f}-{hi * 1e3:.1f} ms")
    assert hi - lo <= 1e-3
    assert fault_outcome(system, dataclasses.replace(fault, t_off_s=fault.t_on_s + lo))[0]
    assert not fault_outcome(system, dataclasses.replace(fault, t_off_s=fault.t_on_s + hi))[0]
    assert lo > fault.t_off_s - fault.t_on_s  # the paper's 100 ms fault is inside the stability region
    with pytest.raises(StabilityStudyError, match="still stable"):
        critical_clearing_time(system, fault, 0.05, 0.1)
