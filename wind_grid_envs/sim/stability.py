"""Transient-stability studies on the engine: the outcome of a fault, and the critical clearing time by bisection.

Stability here is the engine's own verdict (:attr:`Simulation.stable`): no loss of synchronism (rotor-angle
spread above the limit, pi by default), no network collapse, no non-finite state and the wind turbines within
their speed range, over the observation window after the fault.
"""

from __future__ import annotations

import dataclasses
import math

from .events import BusFault
from .simulation import Simulation
from .system import System


def e_time(event) -> float:
    """The first switching instant of an event, s."""
    return float(getattr(event, "t_on_s", getattr(event, "t_s", math.inf)))


class StabilityStudyError(ValueError):
    """The bisection bracket does not bracket the stability boundary."""


def simulate_fault(system: System, fault: BusFault, extra_events=(), observe_s: float = 5.0) -> Simulation:
    """Simulate ``fault`` (and ``extra_events``) from 0.5 s before the first event (the start is an equilibrium)
    until ``observe_s`` after clearing; returns the simulation at that time (or where it stopped, if unstable)."""
    sim = Simulation(system, events=[fault, *extra_events])
    sim.reset(max(0.0, min([fault.t_on_s, *(e_time(e) for e in extra_events)]) - 0.5))
    sim.advance((fault.t_off_s if math.isfinite(fault.t_off_s) else fault.t_on_s) + observe_s)
    return sim


def fault_outcome(system: System, fault: BusFault, extra_events=(), observe_s: float = 5.0) -> tuple[bool, str]:
    """(stable, status text) of :func:`simulate_fault`."""
    sim = simulate_fault(system, fault, extra_events, observe_s)
    return bool(sim.stable[0]), sim.status_text()


def critical_clearing_time(
    system: System,
    fault: BusFault,
    lo_s: float = 0.0,
    hi_s: float = 1.0,
    tol_s: float = 1e-3,
    observe_s: float = 5.0,
) -> tuple[float, float]:
    """Bracket of the critical clearing time of ``fault`` (its duration t_off - t_on, s) by bisection.

    :param lo_s, hi_s: initial bracket of the fault duration: ``lo_s`` must be stable, ``hi_s`` unstable.
    :param tol_s: width of the returned bracket.
    :param observe_s: window after clearing over which the system must stay stable.
    :returns: (the longest stable duration found, the shortest unstable one), ``hi - lo <= tol_s``.
    :raises StabilityStudyError: if ``lo_s`` is unstable or ``hi_s`` stable.
    """
    if not (0.0 <= lo_s < hi_s and tol_s > 0):
        raise StabilityStudyError(f"need 0 <= lo_s < hi_s and tol_s > 0, got {lo_s}, {hi_s}, {tol_s}")

    def stable(d: float) -> bool:
        f = dataclasses.replace(fault, t_off_s=fault.t_on_s + d)
        return fault_outcome(system, f, observe_s=observe_s)[0] if d > 0 else True

    if not stable(lo_s):
        raise StabilityStudyError(f"a {lo_s} s fault is already unstable")
    if stable(hi_s):
        raise StabilityStudyError(f"a {hi_s} s fault is still stable: raise hi_s")
    lo, hi = lo_s, hi_s
    while hi - lo > tol_s:
        mid = 0.5 * (lo + hi)
        if stable(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi


__all__ = ["StabilityStudyError", "critical_clearing_time", "fault_outcome", "simulate_fault"]
