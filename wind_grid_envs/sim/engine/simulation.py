"""Batched time-domain simulation: B systems of one structure, each with its own parameters and events.

>>> from wind_grid_envs.sim import build_system, Simulation, BusFault
>>> sim = Simulation(build_system("kundur_andes"), events=[BusFault(8, 1.0, 1.1)], h=0.002)
>>> traj = sim.run(tf=5.0)          # doctest: +SKIP
>>> traj.column("omega_G1")         # doctest: +SKIP
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from numpy.typing import ArrayLike

from ..models import wecc as wecc_model
from ..models.layout import (
    DP_DQREF,
    DP_SRATIO,
    DS_BETA,
    DS_IR,
    DS_PE,
    DS_QE,
    DS_V,
    DS_VDC,
    DS_WR,
    NDS,
    NS_MACH,
    NSS,
    S_DELTA,
    S_OMEGA,
    SP_DVREF,
    SP_SRATIO,
    SS_P,
    SS_Q,
    SS_V,
    SS_VDC,
    ST_OK,
    STATUS_TEXT,
)  # fmt: skip
from ..models.registry import FAMILIES
from ..network.network import branch_flows
from ..system import System
from . import arena, kernel

#: Default integration step, s. RK4 at 5 ms matches ANDES's 2 ms trapezoid on kundur_andes (tests/).
DEFAULT_STEP_S = 0.005
#: batches at least this large use the threaded kernels by default (see Simulation)
PARALLEL_MIN_BATCH = 16
#: the advance kernels' arguments by name, in order (:meth:`Simulation.kernel_args`; tests/test_compiled_step.py
#: checks them against the kernels' signatures)
KERNEL_ARG_NAMES = ("tab", "fpar", "cpar", "ipar", "rec_t", "rec_x", "rec_v", "rec_i", "rec_topo", "rec_p")
#: the supplementary control inputs (paper Fig. 6) by name: (arena block, parameter column). A reset zeroes
#: every one of them: a wind farm's and a WECC plant's Delta Q_ref, a STATCOM's Delta V_ref
SUPPLEMENTARY_INPUTS = {
    "dfig_dq_ref": ("dfig_params", DP_DQREF),
    "wecc_dq_ref": ("wecc_params", wecc_model.WP_DQREF),
    "statcom_dv_ref": ("statcom_params", SP_DVREF),
}


class SimulationError(RuntimeError):
    """Raised for inconsistent simulation requests (mismatched batch structure, bad step, ...)."""


#: what every system of a batch shares, the compiled kernels' fixed structure: (System attribute, meaning): every
#: family's shared arrays (model codes, bus positions, maps; :attr:`..models.family.Family.arrays`), the loads'
#: buses and the number of buses
STRUCTURE = (
    *((a.name, a.meaning) for f in FAMILIES for a in f.arrays if a.source == "shared"),
    ("nl_a", "voltage-dependent load buses"),
    ("n_bus", "number of buses"),
)


def structure_difference(a: System, b: System) -> str:
    """What of the batch structure (``STRUCTURE``) differs between systems ``a`` and ``b``: "" if nothing."""
    names = [what for attr, what in STRUCTURE if not _same_array(_part(a, attr), _part(b, attr))]
    return ", ".join(names)


def _part(system: System, attr: str):
    return len(system.bus_ids) if attr == "n_bus" else getattr(system, attr)


def _same_array(x, y) -> bool:
    x, y = np.asarray(x), np.asarray(y)
    return x.shape == y.shape and bool(np.array_equal(x, y))


def _check_step(h: float) -> float:
    if isinstance(h, bool) or not isinstance(h, (int, float)) or not math.isfinite(h) or not 0 < h <= 0.1:
        raise SimulationError(f"step h must be a number in (0, 0.1] s, got {h!r}")
    return float(h)


#: the :class:`Simulation` attributes a :class:`Trajectory` reads (copied at the end of each run)
_TRAJECTORY_READS = (
    "systems",
    "zba",
    "gen_on",
    "branch_on",
    "dfig_params",
    "statcom_params",
    "wecc_params",
    "machine_params",
    "exciter_params",
    "pss_params",
    "governor_params",
    "busfreq_params",
    "ieeestp",
    "fam",
    "gen_a",
    "mtype",
    "etype",
    "ptype",
    "gtype",
    "mctl",
    "dfig_a",
    "stat_a",
    "busfreq_a",
    "ieeest_a",
    "ng",
)


@dataclass
class Trajectory:
    """Recorded samples of a batch: ``t`` (n,), per-system states and network solutions.

    Use :meth:`column` / :meth:`columns` for named signals on the system base (ANDES column names).
    """

    sim: SimpleNamespace  # the simulation's networks, systems and parameters at the end of the run
    t: np.ndarray
    x: np.ndarray  # (B, n, nx)
    va: np.ndarray  # (B, n, na) active-bus voltages
    ia: np.ndarray  # (B, n, na) active-bus injected currents
    topo: np.ndarray  # (B, n)
    n_valid: np.ndarray  # (B,) samples recorded before the run stopped

    def bus_voltages(self, b: int = 0) -> np.ndarray:
        """Complex voltages at every bus, (n_valid, n_bus)."""
        zba = self.sim.zba[b]
        n = int(self.n_valid[b])
        out = np.empty((n, zba.shape[1]), complex)
        for i in range(n):
            out[i] = zba[self.topo[b, i]] @ self.ia[b, i]
        return out

    def machine_signals(self, b: int = 0) -> np.ndarray:
        """(n_valid, n_machine, 6): Pe, Qe, vf, tm, Id, Iq on the system base."""
        s = self.sim
        n = int(self.n_valid[b])
        out = np.empty((n, s.ng, 6))
        for i in range(n):
            out[i] = kernel.machine_signals(
                self.x[b, i],
                s.mtype,
                s.etype,
                s.ptype,
                s.gtype,
                s.machine_params[b],
                s.exciter_params[b],
                s.pss_params[b],
                s.governor_params[b],
                s.gen_a,
                self.va[b, i],
                s.fam,
                s.mctl,
            )
            off = s.gen_on[b, self.topo[b, i]] == 0.0
            out[i, off, 0], out[i, off, 1], out[i, off, 4], out[i, off, 5] = 0.0, 0.0, 0.0, 0.0  # tripped
        return out

    def columns(self, b: int = 0) -> dict[str, np.ndarray]:
        """All named signals of system ``b`` (ANDES reference names, 100 MVA system base, rad).

        Only the samples recorded before a loss of stability are returned (``n_valid[b]`` of them).
        """
        s = self.sim
        sys0 = s.systems[b]
        n = int(self.n_valid[b])
        cols: dict[str, np.ndarray] = {"t": self.t[:n].copy()}
        x = self.x[b, :n]
        ms = self.machine_signals(b)[:n]
        for k, mid in enumerate(sys0.machine_ids):
            cols[f"omega_G{mid}"] = x[:, k * NS_MACH + S_OMEGA]
        for k, mid in enumerate(sys0.machine_ids):
            cols[f"delta_G{mid}_rad"] = x[:, k * NS_MACH + S_DELTA]
        for j, name in enumerate(("Pe", "Qe", "vf")):
            for k, mid in enumerate(sys0.machine_ids):
                cols[f"{name}_G{mid}"] = ms[:, k, j]
        v = self.bus_voltages(b)[:n]
        topo = self.topo[b, :n]
        for i, bid in enumerate(sys0.bus_ids):
            cols[f"V_B{bid}"] = np.abs(v[:, i])
        for i, bid in enumerate(sys0.bus_ids):
            cols[f"theta_B{bid}_rad"] = np.angle(v[:, i])
        br = sys0.branches
        p_tot = np.zeros(n)
        q_tot = np.zeros(n)
        fa = int(sys0.case.header.get("tie_from_area", 1))
        area = sys0.case["bus"]["area"]
        for k in sys0.tie_branches:
            on = s.branch_on[b][topo, k]
            sf, st = branch_flows(br, v, [k])
            from_in_a1 = area[br.f[k]] == fa
            sflow = (sf if from_in_a1 else st)[:, 0] * on
            fbus = sys0.bus_ids[br.f[k] if from_in_a1 else br.t[k]]
            tbus = sys0.bus_ids[br.t[k] if from_in_a1 else br.f[k]]
            cols[f"P_{br.ids[k]}_{fbus}to{tbus}"] = sflow.real
            cols[f"Q_{br.ids[k]}_{fbus}to{tbus}"] = sflow.imag
            p_tot += sflow.real
            q_tot += sflow.imag
        if sys0.tie_branches:
            cols["P_tie_area1to2_total"] = p_tot
            cols["Q_tie_area1to2_total"] = q_tot
        pair = sys0.case.header.get("angle_pair")
        if pair:
            k1, k2 = sys0.machine_ids.index(int(pair[0])), sys0.machine_ids.index(int(pair[1]))
            cols[f"delta_G{pair[0]}_G{pair[1]}_rad"] = x[:, k1 * NS_MACH + S_DELTA] - x[:, k2 * NS_MACH + S_DELTA]
        if sys0.dfig_ids or sys0.statcom_ids:
            cols.update(self.device_columns(b))
        if sys0.wecc_ids:
            cols.update(self.wecc_columns(b))
        if sys0.ieeest_ids or sys0.busfreq_ids:
            cols.update(self.control_columns(b))
        return cols

    def control_columns(self, b: int = 0) -> dict[str, np.ndarray]:
        """Each IEEEST's input and output (``sig_IEEEST<id>``, ``vsout_IEEEST<id>``, pu) and each BusFreq's
        measured frequency (``f_BusFreq_B<bus>``, pu), as ANDES's reference files name them."""
        s = self.sim
        sys0 = s.systems[b]
        n = int(self.n_valid[b])
        sig = np.empty((n, len(sys0.ieeest_ids), 2))
        f = np.empty((n, len(sys0.busfreq_ids)))
        for i in range(n):
            sig[i], f[i] = kernel.pss_busfreq_signals(
                self.x[b, i],
                s.mtype,
                s.gtype,
                s.machine_params[b],
                s.governor_params[b],
                s.gen_a,
                s.fam,
                self.va[b, i],
                s.ieeest_a,
                s.ieeestp[b],
                s.busfreq_a,
                s.busfreq_params[b],
                s.mctl,
            )
        cols = {}
        for j, pid in enumerate(sys0.ieeest_ids):
            cols[f"sig_IEEEST{pid}"] = sig[:, j, 0]
            cols[f"vsout_IEEEST{pid}"] = sig[:, j, 1]
        for j in range(len(sys0.busfreq_ids)):
            bus = sys0.bus_ids[sys0.active_bus[sys0.busfreq_a[j]]]
            cols[f"f_BusFreq_B{bus}"] = f[:, j]
        return cols

    def wecc_columns(self, b: int = 0) -> dict[str, np.ndarray]:
        """Signals of every WECC plant, named as the ANDES reference files name them with the plant's REGCA1 id
        as suffix (``Pe_REGCA1_1``, ...): P, Q and currents on the system base; the drive train's speeds (pu),
        shaft torque and twist (pu on the plant base, pu s), pitch (deg), speed reference. ``Iqcmd`` has the
        PSS/E sign (+ = Q injection)."""
        s = self.sim
        sys0 = s.systems[b]
        n = int(self.n_valid[b])
        v = self.bus_voltages(b)[:n]
        x = self.x[b, :n]
        wa = sys0.active_bus[sys0.wecc_a]  # bus positions of each plant's terminal and branch ends
        alg = np.empty(wecc_model.N_ALG)
        cols: dict[str, np.ndarray] = {}
        for j, rid in enumerate(sys0.wecc_ids):
            p = s.wecc_params[b, j]
            o = sys0.wecc_offset(j)
            out = np.empty((n, 5))
            for i in range(n):
                vm, vcomp, pline, qline = wecc_model.plant_inputs(v[i], wa, j, p)
                wecc_model.wecc_algebra(x[i], o, p, vm, vcomp, pline, qline, 1.0, alg)
                out[i] = alg[2], alg[3], alg[4], alg[5], alg[7]
            r = p[wecc_model.WP_SRATIO]
            wt = x[:, o + wecc_model.WS_WT]
            cols[f"Pe_REGCA1_{rid}"] = out[:, 0] * r
            cols[f"Qe_REGCA1_{rid}"] = out[:, 1] * r
            cols[f"V_REGCA1_{rid}"] = np.abs(v[:, wa[j, 0]])
            cols[f"Ipcmd_REECA1_{rid}"] = out[:, 2] * r
            cols[f"Iqcmd_REECA1_{rid}"] = out[:, 3] * r
            cols[f"Pord_REECA1_{rid}"] = x[:, o + wecc_model.WS_PORD] * r
            cols[f"wt_WTDTA1_{rid}"] = wt
            cols[f"wg_WTDTA1_{rid}"] = x[:, o + wecc_model.WS_WG]
            cols[f"Tshaft_WTDTA1_{rid}"] = x[:, o + wecc_model.WS_TSH]
            cols[f"twist_WTDTA1_{rid}"] = x[:, o + wecc_model.WS_TSH] / p[wecc_model.WP_KSHAFT]
            cols[f"Pm_WTARA1_{rid}"] = out[:, 4]
            cols[f"Tm_WTARA1_{rid}"] = out[:, 4] / wt
            cols[f"theta_WTPTA1_{rid}"] = x[:, o + wecc_model.WS_THETA]
            cols[f"wref_WTTQA1_{rid}"] = x[:, o + wecc_model.WS_WREF]
        return cols

    def device_signals(self, b: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(n_valid, n_farm, NDS) farm signals and (n_valid, n_statcom, NSS) STATCOM signals, on device bases."""
        s = self.sim
        sys0 = s.systems[b]
        n = int(self.n_valid[b])
        nd, ns = len(sys0.dfig_ids), len(sys0.statcom_ids)
        out_d = np.empty((n, nd, NDS))
        out_s = np.empty((n, ns, NSS))
        for i in range(n):
            out_d[i], out_s[i] = kernel.device_signals(
                self.x[b, i], s.fam, self.va[b, i], s.dfig_params[b], s.statcom_params[b], s.dfig_a, s.stat_a
            )
        return out_d, out_s

    def device_columns(self, b: int = 0) -> dict[str, np.ndarray]:
        """Wind-farm and STATCOM signals: P, Q, I on the system base; rotor current, speed, pitch, dc voltage on
        the device's own base (pu of its rating)."""
        s = self.sim
        sys0 = s.systems[b]
        sd, ss = self.device_signals(b)
        n = int(self.n_valid[b])
        cols: dict[str, np.ndarray] = {}
        for j, fid in enumerate(sys0.dfig_ids):
            r = s.dfig_params[b, j, DP_SRATIO]
            cols[f"P_W{fid}"] = sd[:, j, DS_PE] * r
            cols[f"Q_W{fid}"] = sd[:, j, DS_QE] * r
            cols[f"V_W{fid}"] = sd[:, j, DS_V]
            cols[f"I_W{fid}"] = np.abs(sd[:, j, DS_PE] + 1j * sd[:, j, DS_QE]) / np.maximum(sd[:, j, DS_V], 1e-6) * r
            cols[f"Ir_W{fid}"] = sd[:, j, DS_IR]
            cols[f"wr_W{fid}"] = sd[:, j, DS_WR]
            cols[f"pitch_W{fid}_deg"] = sd[:, j, DS_BETA]
            cols[f"vdc_W{fid}"] = sd[:, j, DS_VDC]
        for j, sid in enumerate(sys0.statcom_ids):
            r = s.statcom_params[b, j, SP_SRATIO]
            cols[f"P_S{sid}"] = ss[:, j, SS_P] * r
            cols[f"Q_S{sid}"] = ss[:, j, SS_Q] * r
            cols[f"V_S{sid}"] = ss[:, j, SS_V]
            cols[f"vdc_S{sid}"] = ss[:, j, SS_VDC]
        assert all(len(v) == n for v in cols.values())
        return cols

    def column(self, name: str, b: int = 0) -> np.ndarray:
        cols = self.columns(b)
        if name not in cols:
            raise KeyError(f"no signal {name!r}; available: {', '.join(cols)}")
        return cols[name]

    def to_csv(self, path: str | os.PathLike, b: int = 0) -> None:
        """Write system ``b``'s signals to CSV atomically (temporary file, then rename)."""
        cols = self.columns(b)
        names = list(cols)
        data = np.column_stack([cols[c] for c in names])
        tmp = f"{os.fspath(path)}.tmp{os.getpid()}"
        try:
            with open(tmp, "w") as fh:
                fh.write(",".join(names) + "\n")
                np.savetxt(fh, data, delimiter=",", fmt="%.10g")
            os.replace(tmp, path)
        finally:  # no temporary file left behind when the write or the rename fails
            if os.path.exists(tmp):
                os.unlink(tmp)


#: the kernel's codes of the ways to step the fast first-order lags (:func:`.kernel.rk4_step`)
STIFF_STEPS = {"rk4": 0, "exponential": 1}


class Simulation:
    """A batch of systems stepped together by the compiled engine.

    :param systems: one :class:`System` (replicated ``batch`` times) or a sequence of systems of identical
        structure (same machines, models and buses) that may differ in any parameter or operating point.
    :param events: one event list for every system, or a sequence of per-system event lists.
    :param h: integration step, s; default: the case header's ``default_step_s``, else ``DEFAULT_STEP_S``.
    :param coarse_step_multiple: away from events the step is this many ``h`` (an integer >= 1; default: the
        header's ``coarse_step_multiple``, else 1). Steps of ``h`` are taken within ``event_window_s`` after
        every event (fault, clearing, switching), where the converter loops' fast transients live; elsewhere
        the coarse steps end on the grid t0 + k * coarse_step_multiple * h.
    :param event_window_s: length of that fine-step window after each event, s (default: the header's
        ``event_window_s``, else 0).
    :param stiff_step: how the fast first-order linear lags (converter current loops and measurements, exciter
        transducers) are stepped: ``"rk4"`` (with every other state) or ``"exponential"`` (exact for the lag
        itself, ETDRK4 of Cox and Matthews; :mod:`.exponential`, which says what it was measured to give).
        Default: the header's ``stiff_step``, else ``"rk4"``.
    :param batch: number of copies when a single system is given.
    :param angle_limit_rad: rotor-angle spread that counts as loss of synchronism.
    :param max_topologies: room for at least this many network topologies per system (for replace_system).
    :param max_events: likewise for switching instants.
    :param parallel: use the kernels compiled with numba threads. Default (None): only for batches of at least
        ``PARALLEL_MIN_BATCH`` systems. Each system's arithmetic is the same either way, so trajectories are
        bit-identical. Small batches run serially because a threaded call waits for every thread: on a loaded
        machine (a process pool, another job) one descheduled thread stalls each 20 ms env step by milliseconds
        (measured 17 ms instead of 0.25 ms per step with one other busy process on 2 cores).
    """

    def __init__(
        self,
        systems: System | Sequence[System],
        events: Sequence = (),
        h: float | None = None,
        batch: int | None = None,
        angle_limit_rad: float = math.pi,
        parallel: bool | None = None,
        max_topologies: int = 0,
        max_events: int = 0,
        coarse_step_multiple: int | None = None,
        event_window_s: float | None = None,
        stiff_step: str | None = None,
    ):
        if isinstance(systems, System):
            systems = [systems] * (1 if batch is None else int(batch))
        systems = list(systems)
        if not systems:
            raise SimulationError("need at least one system")
        self.systems = systems
        self.B = len(systems)
        s0 = systems[0]
        for i, s in enumerate(systems[1:], start=1):
            differs = structure_difference(s0, s)
            if differs:
                raise SimulationError(
                    f"all systems of a batch must share one structure (machines, models, buses): system {i} "
                    f"differs from system 0 in {differs}"
                )
        if h is None:
            h = float(s0.case.header.get("default_step_s", DEFAULT_STEP_S))
        self.h = _check_step(h)
        hd = s0.case.header
        n_c = hd.get("coarse_step_multiple", 1) if coarse_step_multiple is None else coarse_step_multiple
        if isinstance(n_c, bool) or not isinstance(n_c, (int, np.integer)) or n_c < 1:
            raise SimulationError(f"coarse_step_multiple must be an integer >= 1, got {n_c!r}")
        win = hd.get("event_window_s", 0.0) if event_window_s is None else event_window_s
        if isinstance(win, bool) or not isinstance(win, (int, float, np.integer, np.floating)):
            raise SimulationError(f"event_window_s must be a number of seconds, got {win!r}")
        if not (math.isfinite(float(win)) and float(win) >= 0):
            raise SimulationError(f"event_window_s must be finite and >= 0, got {win!r}")
        self.coarse_step_multiple, self.event_window_s = int(n_c), float(win)
        stiff = hd.get("stiff_step", "rk4") if stiff_step is None else stiff_step
        if stiff not in STIFF_STEPS:
            raise SimulationError(f"stiff_step must be one of {sorted(STIFF_STEPS)}, got {stiff!r}")
        self.stiff_step = stiff
        self.angle_limit = float(angle_limit_rad)
        self.parallel = self.B >= PARALLEL_MIN_BATCH if parallel is None else bool(parallel)
        self.ng = len(s0.machine_ids)
        # every model family's arrays (arena.BLOCKS); the per-network ones come from set_events, which packs all
        for name in arena.SHARED_BLOCKS:
            setattr(self, name, np.ascontiguousarray(getattr(s0, name)))
        for name in arena.SYSTEM_BLOCKS:
            setattr(self, name, np.ascontiguousarray(np.stack([getattr(s, name) for s in systems])))
        # the state (filled by reset), the integration settings and an empty measurement plan, in the arena too
        self.x = np.zeros((self.B, len(s0.x0)))
        self.va = np.zeros((self.B, len(s0.va0)), complex)
        for name in ("t", "t_fail", "t_end"):
            setattr(self, name, np.zeros(self.B))
        for name in ("kstep", "topo", "evp", "status"):
            setattr(self, name, np.zeros(self.B, np.int64))
        self.fconst = np.zeros(4)
        self.fconst[[arena.FC_H, arena.FC_WINDOW, arena.FC_ANG_LIMIT]] = self.h, self.event_window_s, self.angle_limit
        self.iconst = np.zeros(2, np.int64)
        self.iconst[[arena.IC_N_COARSE, arena.IC_STIFF]] = self.coarse_step_multiple, STIFF_STEPS[self.stiff_step]
        self._set_plan(np.zeros((0, 4), np.int64), None)  # no measurements until measurement_plan
        #: the compiled advance and measurement kernels this batch takes (threaded for a large batch), for a
        #: compiled caller (the env step) with :meth:`kernel_args` and :meth:`measure_args`
        self.advance_kernel = kernel.advance_parallel if self.parallel else kernel.advance_serial
        self.measure_kernel = kernel.measure if self.parallel else kernel.measure_serial
        self._norec = None
        self._min_nt, self._min_ne = int(max_topologies), int(max_events)
        self.set_events(events)
        self.reset()

    # -- configuration --------------------------------------------------------------------------------------
    def set_events(self, events: Sequence) -> None:
        """Set the disturbances: one list for all systems or one list per system. Takes effect at reset."""
        events = list(events)
        if events and isinstance(events[0], (list, tuple)):
            if len(events) != self.B:
                raise SimulationError(f"got {len(events)} event lists for a batch of {self.B}")
            per = [list(e) for e in events]
        else:
            per = [events] * self.B
        compiled = [s.topology_matrices(e) for s, e in zip(self.systems, per, strict=True)]
        nt = max(getattr(self, "_min_nt", 0), max(len(c[2]) for c in compiled))
        ne = max(1, getattr(self, "_min_ne", 0), max(len(c[0]) for c in compiled))
        na = len(self.systems[0].active_bus)
        nb = len(self.systems[0].bus_ids)
        self.zaa = np.zeros((self.B, nt, na, na), complex)
        self.zba = np.zeros((self.B, nt, nb, na), complex)
        self.ev_t = np.full((self.B, ne), np.inf)
        self.ev_topo = np.zeros((self.B, ne), np.int64)
        self.ev_n = np.zeros(self.B, np.int64)
        self.branch_on = []
        self.podp = np.zeros((self.B, nt) + self.systems[0].podp.shape)
        self.gen_on = np.ones((self.B, nt, len(self.systems[0].machine_ids)))  # 0: a tripped machine
        for b, (times, after, zaa, zba) in enumerate(compiled):
            for i in range(nt):
                self.zaa[b, i] = zaa[min(i, len(zaa) - 1)]
                self.zba[b, i] = zba[min(i, len(zba) - 1)]
            self.ev_t[b, : len(times)] = times
            self.ev_topo[b, : len(after)] = after
            self.ev_n[b] = len(times)
            _, _, topos = _topologies(self.systems[b], per[b])
            on = np.array([t[1] for t in topos])
            self.branch_on.append(np.vstack([on, np.repeat(on[-1:], nt - len(on), axis=0)]))
            for i in range(nt):
                self.podp[b, i] = self.systems[b].pod_params(self.branch_on[b][i])
            gon = np.array([t[2] for t in topos], float)
            self.gen_on[b] = np.vstack([gon, np.repeat(gon[-1:], nt - len(gon), axis=0)])
        self.events = per
        self.br_on = np.ascontiguousarray(np.stack(self.branch_on).astype(np.int64))  # the measured branches' state
        self._pack()

    def __setstate__(self, state: dict) -> None:
        """After a copy or an unpickling: numpy does not keep views across either, so the family arrays are
        packed again into an arena of their own (as :meth:`_pack` does)."""
        self.__dict__.update(state)
        if "arena" in state:
            self._pack()

    def _pack(self) -> None:
        """Pack every model family's arrays, the state, the integration settings and the measurement plan into
        the arena the kernels take (:mod:`.arena`) and rebind them as its views, so a write through ``self.dfig_params``
        (or any other block) reaches the kernels. Views taken before are stale after: read them from the
        simulation (as the env core does), not from a copy kept across ``set_events`` or ``measurement_plan``."""
        self.arena, views = arena.pack({name: getattr(self, name) for name in arena.BLOCK_NAMES}, self.B)
        for name, v in views.items():
            setattr(self, name, v)

    def set_inputs(self, dq_ref: ArrayLike | None = None, dv_ref: ArrayLike | None = None) -> None:
        """Supplementary control inputs, held until changed (paper Fig. 6).

        :param dq_ref: Delta Q_ref of every wind farm, pu of the farm rating, added to Qs0; scalar, (B,) or
            (B, n_farm).
        :param dv_ref: Delta V_ref of every STATCOM, pu, added to Vs0; scalar, (B,) or (B, n_statcom).
        :raises SimulationError: for a non-finite value or a wrong shape.
        """
        for name, val, arr, col, n in (
            ("dq_ref", dq_ref, self.dfig_params, DP_DQREF, self.dfig_params.shape[1]),
            ("dv_ref", dv_ref, self.statcom_params, SP_DVREF, self.statcom_params.shape[1]),
        ):
            if val is None:
                continue
            if n == 0:
                raise SimulationError(f"{name}: this system has no {'wind farm' if name == 'dq_ref' else 'STATCOM'}")
            v = np.asarray(val, dtype=float)
            if v.ndim == 1 and v.shape[0] == self.B:
                v = v[:, None]
            try:
                v = np.broadcast_to(v, (self.B, n))
            except ValueError:
                raise SimulationError(f"{name}: shape {np.shape(val)} does not fit (B={self.B}, {n})") from None
            if not np.all(np.isfinite(v)):
                raise SimulationError(f"{name} must be finite, got {val!r}")
            arr[:, :, col] = v

    def input_port(self, name: str, device: int = 0) -> tuple[int, int, int]:
        """Where supplementary input ``name`` (a key of :data:`SUPPLEMENTARY_INPUTS`) of device ``device`` (its
        index among the system's farms, WECC plants or STATCOMs) lives: (arena block, row, column), for a compiled
        caller that writes it (the env step; a write to ``arena`` block ``k`` of system ``b`` is
        ``view2(tab, fpar, k, b)[row, column]``). :raises SimulationError: for an unknown name or device."""
        if name not in SUPPLEMENTARY_INPUTS:
            raise SimulationError(f"unknown input {name!r}; inputs: {sorted(SUPPLEMENTARY_INPUTS)}")
        block, col = SUPPLEMENTARY_INPUTS[name]
        n = getattr(self, block).shape[1]
        if isinstance(device, bool) or not isinstance(device, (int, np.integer)) or not 0 <= device < n:
            raise SimulationError(f"input {name!r}: device must be an index in [0, {n}), got {device!r}")
        return arena.BLOCK_NAMES.index(block), int(device), int(col)

    def reset_systems(self, idx: ArrayLike, t0: float | None = None) -> None:
        """Return the systems ``idx`` (indices) to their initial steady state at the batch's start time ``t0``
        (all systems of a batch share one time grid t0 + k h); the other systems are untouched."""
        if t0 is not None and float(t0) != self.t0:
            raise SimulationError(f"systems of one batch share t0 = {self.t0}; got {t0}")
        for b in np.atleast_1d(np.asarray(idx, dtype=np.int64)):
            sysb = self.systems[b]
            self.x[b] = sysb.x0
            self.va[b] = sysb.va0
            self.t[b] = self.t0
            self.kstep[b] = 0
            self.topo[b] = 0
            self.evp[b] = 0
            self.status[b] = 0
            self.t_fail[b] = np.nan
            for block, col in SUPPLEMENTARY_INPUTS.values():
                getattr(self, block)[b, :, col] = 0.0
            while self.evp[b] < self.ev_n[b] and self.ev_t[b, self.evp[b]] < self.t0:
                self.topo[b] = self.ev_topo[b, self.evp[b]]
                self.evp[b] += 1

    def replace_system(self, b: int, system: System, events: Sequence = ()) -> None:
        """Put another system of the same structure (other parameters) and its own events at batch index ``b``
        (takes effect at its next :meth:`reset_systems`)."""
        differs = structure_difference(self.systems[0], system)
        if differs:
            raise SimulationError(f"replace_system: the system's structure differs from the batch's in {differs}")
        times, after, zaa, zba = system.topology_matrices(list(events))
        if len(zaa) > self.zaa.shape[1] or len(times) > self.ev_t.shape[1]:
            raise SimulationError(
                f"replace_system: {len(zaa)} topologies / {len(times)} events exceed the batch's "
                f"{self.zaa.shape[1]} / {self.ev_t.shape[1]} (set max_topologies)"
            )
        self.systems[b] = system
        for name in arena.SYSTEM_BLOCKS:
            getattr(self, name)[b] = getattr(system, name)
        for i in range(len(zaa)):
            self.zaa[b, i] = zaa[i]
            self.zba[b, i] = zba[i]
        self.ev_t[b] = np.inf
        self.ev_t[b, : len(times)] = times
        self.ev_topo[b, : len(after)] = after
        self.ev_n[b] = len(times)
        _, _, topos = _topologies(system, list(events))
        on = np.array([tp[1] for tp in topos])
        nt = self.zaa.shape[1]
        self.branch_on[b] = np.vstack([on, np.repeat(on[-1:], nt - len(on), axis=0)])
        for i in range(nt):
            self.podp[b, i] = system.pod_params(self.branch_on[b][i])
        gon = np.array([tp[2] for tp in topos], float)
        self.gen_on[b] = np.vstack([gon, np.repeat(gon[-1:], nt - len(gon), axis=0)])
        self.br_on[b] = self.branch_on[b]
        self.events[b] = list(events)

    def reset(self, t0: float = 0.0) -> None:
        """Return every system to its initial steady state at time ``t0`` (events before it taken as applied)."""
        self.t0 = float(t0)
        self.fconst[arena.FC_T0] = self.t0
        self.reset_systems(range(self.B))

    # -- stepping -------------------------------------------------------------------------------------------
    def advance(self, t_end: float | ArrayLike, rec_t: np.ndarray | None = None, bufs: tuple | None = None) -> tuple:
        """Integrate every system to ``t_end`` (s; a scalar, or one time per system), recording at ``rec_t`` if
        given (or into ``bufs`` from
        :meth:`_record_buffers`, to record one time grid across several calls). Returns the record buffers."""
        t_arr = self.t_end_target
        try:
            t_arr[:] = t_end  # a scalar or one time per system
        except (ValueError, TypeError):
            raise SimulationError(f"t_end must be a number or {self.B} numbers, got {t_end!r}") from None
        if not math.isfinite(t_arr.sum()):  # a nan or inf anywhere makes the sum non-finite
            raise SimulationError(f"t_end must be finite, got {t_end!r}")
        if bufs is not None:  # go on where the last call stopped, never before the current time
            bufs[-1][:] = np.maximum(bufs[-1], np.searchsorted(bufs[0], self.t - 1e-9 * self.h, side="left"))
        elif rec_t is None:
            bufs = self._no_records()
        else:
            bufs = self._record_buffers(np.ascontiguousarray(rec_t, dtype=float))
            bufs[-1][:] = np.searchsorted(bufs[0], self.t - 1e-9 * self.h, side="left")
        self.advance_kernel(*self.kernel_args(bufs))
        return bufs[1:]  # rec_x, rec_v, rec_i, rec_topo, rec_p

    @property
    def t_end_target(self) -> np.ndarray:
        """Each system's target time of the next advance, s, (B,): the arena's ``t_end`` block, which
        :meth:`advance` fills (a compiled caller such as the env step writes it itself)."""
        return self.t_end

    def kernel_args(self, bufs: tuple | None = None) -> tuple:  # in KERNEL_ARG_NAMES' order
        """The arguments of the advance kernel (:func:`.kernel.advance_serial`) taking every system to its
        ``t_end_target``, recording into ``bufs`` (:meth:`_record_buffers`; default: no records): the arena, which
        the kernel updates in place, and the record buffers."""
        a = self.arena
        return (a.tab, a.fpar, a.cpar, a.ipar, *(self._no_records() if bufs is None else bufs))

    def measure_args(self) -> tuple:
        """The arguments of the measurement kernel (:func:`.kernel.measure_serial`): the arena, which holds the
        plan in force and receives its measurements."""
        a = self.arena
        return (a.tab, a.fpar, a.cpar, a.ipar)

    def _no_records(self) -> tuple:
        if self._norec is None:
            self._norec = self._record_buffers(np.empty(0))
        return self._norec

    def _record_buffers(self, rec_t: np.ndarray):
        nr, nx, na = len(rec_t), self.x.shape[1], self.va.shape[1]
        return (
            rec_t,
            np.full((self.B, nr, nx), np.nan),
            np.full((self.B, nr, na), np.nan + 0j),
            np.full((self.B, nr, na), np.nan + 0j),
            np.zeros((self.B, nr), np.int64),
            np.zeros(self.B, np.int64),
        )

    def run(
        self,
        tf: float,
        record_dt: float | None = None,
        t_eval: np.ndarray | None = None,
        inputs: Sequence[tuple[float, dict]] = (),
        event_samples: bool = False,
    ) -> Trajectory:
        """Simulate from the current state to ``tf`` and record at ``t_eval`` (default: every ``record_dt``, or
        every step).

        :param tf: end time, s; after the current time.
        :param record_dt: sampling interval of the default grid, s (positive; default: the step ``h``).
        :param inputs: schedule of supplementary inputs, ``[(t, {"dq_ref": ..., "dv_ref": ...}), ...]``, each
            applied from time ``t`` on (see :meth:`set_inputs`).
        :param event_samples: also record every event instant of the run a second time, just after the event
            (the network after the switching), as PSS/E channel output does: ``t`` then repeats at those
            instants. A sample *at* an event time otherwise shows the state before the event (ANDES convention),
            so a signal that jumps at the event (a converter current, a bus voltage) has its post-event value
            in no sample, and its peak is missed.
        :raises SimulationError: for a ``tf`` that is not after the current time, a non-positive ``record_dt``,
            or a ``t_eval`` that decreases, is not finite or leaves [current time, ``tf``]. The default grid of a
            run continued from an earlier one starts at its first point at or after the current time.

        A system that loses stability stops; :attr:`status` and :attr:`t_fail` say why and when, and its
        trajectory ends there.
        """
        t_now = float(np.min(self.t))
        if isinstance(tf, bool) or not isinstance(tf, (int, float, np.integer, np.floating)) or not math.isfinite(tf):
            raise SimulationError(f"tf must be a finite number of seconds, got {tf!r}")
        if not tf > t_now:
            raise SimulationError(f"tf = {tf} s must be after the current time {t_now} s")
        if t_eval is None:
            if record_dt is None:
                dt = self.h
            elif isinstance(record_dt, bool) or not math.isfinite(float(record_dt)) or not float(record_dt) > 0:
                raise SimulationError(f"record_dt must be a positive number of seconds, got {record_dt!r}")
            else:
                dt = float(record_dt)
            n = math.floor((tf - self.t0) / dt + 1e-9)  # the grid's last point at or before tf
            k0 = max(0, math.ceil((t_now - self.t0) / dt - 1e-9))  # a continued run: its grid from now on
            t_eval = self.t0 + dt * np.arange(k0, n + 1)
        t_eval = np.asarray(t_eval, dtype=float)
        if not np.all(np.isfinite(t_eval)):
            raise SimulationError("t_eval must hold finite times")
        if np.any(np.diff(t_eval) < 0):
            raise SimulationError("t_eval must be non-decreasing")
        if len(t_eval) and (t_eval[0] < t_now - 1e-9 or t_eval[-1] > tf + 1e-9):
            raise SimulationError(f"t_eval must lie in [{t_now:g}, {tf:g}] s (the current time to tf), got "
                                  f"[{t_eval[0]:g}, {t_eval[-1]:g}]")  # fmt: skip
        # stops in time order: input changes (kind 1) and, when asked, event instants (kind 0, sampled first)
        stops = [(float(t_in), 1, values) for t_in, values in inputs]
        if event_samples:
            times = {float(t) for b in range(self.B) for t in self.ev_t[b, : self.ev_n[b]] if t_now <= t <= tf}
            stops += [(t_ev, 0, None) for t_ev in times]
        bufs = self._record_buffers(np.ascontiguousarray(t_eval))
        post_t, post = [], []
        for t_stop, kind, values in sorted(stops, key=lambda item: item[:2]):
            if t_stop > tf:
                break
            if kind == 0 or t_stop > float(np.min(self.t)):
                self.advance(t_stop, bufs=bufs)  # to t_stop: its grid samples, then any event there
            if kind == 0:  # at the event instant: the event is applied, record the network after it
                post.append(self.advance(t_stop, rec_t=np.array([t_stop])))
                post_t.append(t_stop)
            else:
                self.set_inputs(**values)
        rx, rv, ri, rt, rp = self.advance(tf, bufs=bufs)
        if not post:
            return Trajectory(self._frozen(), t_eval, rx, rv, ri, rt, rp)
        # merge: each post-event sample right after the grid samples at or before its time
        t_all = np.concatenate([t_eval, post_t])
        order = np.lexsort((np.r_[np.zeros(len(t_eval)), np.ones(len(post_t))], t_all))
        valid = np.concatenate([np.arange(len(t_eval))[None, :] < rp[:, None]] + [p[4][:, None] > 0 for p in post],
                               axis=1)[:, order]  # fmt: skip
        n_valid = np.where(valid.all(axis=1), valid.shape[1], np.argmin(valid, axis=1))
        return Trajectory(
            self._frozen(),
            t_all[order],
            np.concatenate([rx] + [p[0] for p in post], axis=1)[:, order],
            np.concatenate([rv] + [p[1] for p in post], axis=1)[:, order],
            np.concatenate([ri] + [p[2] for p in post], axis=1)[:, order],
            np.concatenate([rt] + [p[3] for p in post], axis=1)[:, order],
            n_valid.astype(np.int64),
        )

    def _frozen(self) -> SimpleNamespace:
        """What a :class:`Trajectory` reads of its simulation, copied at the end of the run: the networks in force,
        the systems and their parameters (a later ``set_events``, ``replace_system`` or input change leaves a
        recorded trajectory's signals as they were)."""
        snap = {name: getattr(self, name) for name in _TRAJECTORY_READS}
        for name, v in snap.items():
            if isinstance(v, np.ndarray):
                snap[name] = v.copy()
            elif isinstance(v, list):  # the systems, and branch_on's array per system
                snap[name] = [e.copy() if isinstance(e, np.ndarray) else e for e in v]
        return SimpleNamespace(**snap)

    # -- measurements --------------------------------------------------------------------------------------
    def measurement_plan(self, spec: ArrayLike) -> None:
        """Fix the measurements :meth:`measure` returns: rows (kind, a, b, column), kinds in ``kernel.M_*``."""
        self._set_plan(np.asarray(spec, dtype=np.int64).reshape(-1, 4), self.systems[0].branches)
        self._pack()

    def _set_plan(self, spec: np.ndarray, branches) -> None:
        """The plan's arrays: its rows ``spec`` and the branch data it reads (``branches``; None: none, the
        empty plan a simulation starts with)."""
        self.mspec = np.ascontiguousarray(spec)
        self.meas = np.zeros((self.B, int(spec[:, 3].max()) + 1 if len(spec) else 0))
        for name, dtype in (("f", np.int64), ("t", np.int64), ("yff", complex), ("yft", complex), ("ytf", complex),
                            ("ytt", complex)):  # fmt: skip
            value = np.zeros(0, dtype) if branches is None else np.asarray(getattr(branches, name), dtype)
            setattr(self, f"br_{name}", value)

    @property
    def measurements(self) -> np.ndarray:
        """The planned measurements at the last :meth:`measure`, (B, n_columns): the arena's ``meas`` block."""
        return self.meas

    def measure(self) -> np.ndarray:
        """The planned measurements of every system at its current state, (B, n_columns): ``measurements``,
        reused by every call."""
        self.measure_kernel(*self.measure_args())
        return self.measurements

    # -- status ---------------------------------------------------------------------------------------------
    @property
    def stable(self) -> np.ndarray:
        return self.status == ST_OK

    def status_text(self, b: int = 0) -> str:
        st = int(self.status[b])
        if st == ST_OK:
            return "ok"
        return f"{STATUS_TEXT[st]} at t = {self.t_fail[b]:.4f} s"


def _topologies(system: System, events):
    from ..network.events import compile_events

    return compile_events(events, system.bus_pos, system.branches.ids, system.branches.in_service,
                          system.machine_ids)  # fmt: skip
