"""Stability studies on the engine: the outcome of a fault, the critical clearing time by bisection, and the
steady-state transfer limit between the areas.

Stability here is the engine's own verdict (:attr:`Simulation.stable`): no loss of synchronism (rotor-angle
spread above the limit, pi by default), no network collapse, no non-finite state and the wind turbines within
their speed range, over the observation window after the fault.

The transfer limit is the largest dispatch of a set of PV units (the slack balancing) for which
:func:`~wind_grid_envs.sim.system.build_system` finds an equilibrium: a power flow, and every machine and converter
in a steady state within its limits (exciter ceilings, governor valve limits, converter ratings).
"""

from __future__ import annotations

import copy
import dataclasses
import math

from ..case import Case, load_case
from ..engine.simulation import Simulation
from ..models.converter_tables import DeviceInitError
from ..network.events import BusFault
from ..network.network import branch_flows
from ..network.powerflow import PowerFlowError, PowerFlowResult
from ..system import InitError, System, build_system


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
        if d <= 0:
            return True  # no fault at all
        return fault_outcome(system, dataclasses.replace(fault, t_off_s=fault.t_on_s + d), observe_s=observe_s)[0]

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


def tie_power_pu(case: Case, pf: PowerFlowResult) -> float:
    """Active power on the in-service tie branches (ends in ``tie_from_area`` and ``tie_to_area``) of a power-flow
    solution, measured at the ``tie_from_area`` end, pu on the system base: the steady-state P12 of the
    trajectories' ``P_tie_area1to2_total``. For a built system: ``tie_power_pu(system.case, system.pf)``."""
    br = pf.branches
    fa = int(case.header.get("tie_from_area", 1))
    ta = int(case.header.get("tie_to_area", 2))
    area = case["bus"]["area"]
    total = 0.0
    for k in range(len(br.ids)):
        ends = (int(area[br.f[k]]), int(area[br.t[k]]))
        if br.in_service[k] and ends in ((fa, ta), (ta, fa)):
            sf, st = branch_flows(br, pf.v, [k])
            total += float((sf[0] if ends[0] == fa else st[0]).real)
    return total


def with_dispatch(case: Case | str, gen_ids, p_pu: float) -> Case:
    """A copy of ``case`` with the active-power set-point of every generator in ``gen_ids`` at ``p_pu``
    (pu on the system base)."""
    c = copy.deepcopy(load_case(case) if isinstance(case, str) else case)
    gen = c["generator"]
    for g in gen_ids:
        gen.columns["p_pu"][gen.index_of(int(g))] = float(p_pu)
    return c


def transfer_limit(case: Case | str, gen_ids, lo_pu: float, hi_pu: float, tol_pu: float = 1e-3):
    """The largest dispatch ``p`` of each generator in ``gen_ids`` (the slack balancing) that still has an
    equilibrium, by bisection.

    :param lo_pu, hi_pu: bracket of the per-generator set-point, pu on the system base: ``lo_pu`` must have an
        equilibrium and ``hi_pu`` none.
    :returns: (p_lo, p_hi, system at p_lo) with ``p_hi - p_lo <= tol_pu``; :func:`tie_power_pu` of that
        system's case and power flow gives the transfer at the limit.
    :raises StabilityStudyError: if the bracket does not bracket the limit.
    """

    case = load_case(case) if isinstance(case, str) else case

    def build(p: float):
        try:
            return build_system(with_dispatch(case, gen_ids, p))
        except (PowerFlowError, InitError, DeviceInitError):
            return None

    if not (lo_pu < hi_pu and tol_pu > 0):
        raise StabilityStudyError(f"need lo_pu < hi_pu and tol_pu > 0, got {lo_pu}, {hi_pu}, {tol_pu}")
    best = build(lo_pu)
    if best is None:
        raise StabilityStudyError(f"no equilibrium at the lower dispatch {lo_pu} pu")
    if build(hi_pu) is not None:
        raise StabilityStudyError(f"still an equilibrium at {hi_pu} pu: raise hi_pu")
    lo, hi = lo_pu, hi_pu
    while hi - lo > tol_pu:
        mid = 0.5 * (lo + hi)
        s = build(mid)
        if s is None:
            hi = mid
        else:
            lo, best = mid, s
    return lo, hi, best


__all__ = [
    "StabilityStudyError",
    "critical_clearing_time",
    "fault_outcome",
    "simulate_fault",
    "tie_power_pu",
    "transfer_limit",
    "with_dispatch",
]
