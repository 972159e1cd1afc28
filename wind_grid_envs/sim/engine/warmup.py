"""Compile every engine kernel once (``wind-grid-sim warmup``).

The kernels are compiled by numba on their first call, 105 s in all from a cold cache on the 2-core project machine
(measured 2026-12-23), and the machine code is cached on disk beside the sources (``__pycache__``), so the next
process starts in about a second.
:func:`warmup` makes each compiled entry point run once on a small batch of one wind case: the serial and the
threaded stepping (with an event inside a step and recording), the measurements, the trajectory's machine and
device signals, the linearisation and the POD inputs (the case's POD table, empty or not). Every case gives the
kernels arguments of the same types, so one case compiles them for all.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ..models.layout import DS_IR, DS_PE, NDP
from ..models.pod import pod_inputs
from ..network.events import BusFault
from ..studies.modal import modal_analysis
from ..system import build_system
from . import kernel
from .simulation import Simulation


def warmup(case: str = "two_area_wind_s1", report: Callable[[str, float], None] | None = None) -> dict[str, float]:
    """Run every compiled entry point of the engine once; returns the wall time of each part, s.

    :param case: the case to run (any shipped case compiles every kernel; the default has every device family).
    :param report: called with (part, seconds) after each part, e.g. to print progress.
    """
    system = build_system(case)
    bus = int(system.bus_ids[-1])
    times: dict[str, float] = {}

    def part(name: str, fn: Callable[[], object]) -> None:
        t0 = time.perf_counter()
        fn()
        times[name] = time.perf_counter() - t0
        if report is not None:
            report(name, times[name])

    def stepping(parallel: bool) -> None:
        sim = Simulation(system, events=[BusFault(bus, 0.0101, 0.0201)], batch=2, parallel=parallel)
        plan = [[kernel.M_VBUS, 0, 0, 0], [kernel.M_ANGLE_DIFF, 0, len(system.machine_ids) - 1, 1]]
        if system.dfig_ids:
            plan += [[kernel.M_FARM, 0, DS_PE, 2], [kernel.M_FARM, 0, DS_IR, 3]]
        sim.measurement_plan(plan)
        sim.measure()
        traj = sim.run(0.03, record_dt=0.004, event_samples=True)
        traj.columns()  # machine and device signals

    part("serial stepping, recording, measurements, signals", lambda: stepping(False))
    part("threaded stepping and measurements", lambda: stepping(True))
    part("linearisation", lambda: modal_analysis(system))
    dp = np.ascontiguousarray(system.dfig_params.reshape(len(system.dfig_ids), NDP))
    o_dfig = system.dfig_offset(0)
    part("POD inputs", lambda: pod_inputs(system.x0, system.va0, system.pod_a, system.podp, dp, system.dfig_a, o_dfig))
    return times


__all__ = ["warmup"]
