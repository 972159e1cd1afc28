"""Assembly of a case into engine arrays, and the steady-state initialisation from the power flow.

Machine and control data are converted from their own base to the system base as PSS/E and ANDES do:
impedances by (V_n^2 / S_n) / (V_b^2 / S_b), powers and inertia (M = 2H) by S_n / S_b, droop R by S_b / S_n.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from . import kernel, machines
from . import pod as pod_model
from .case import Case, CaseError, load_case
from .devices import cp_optimum, device_tables, dfig_steady_state, statcom_steady_state
from .events import compile_events
from .layout import (
    DP_C1,
    DP_C6,
    DP_KOPT,
    DP_OMB_R,
    DP_PMAX,
    DP_QREF,
    DP_SRATIO,
    DP_VW,
    DP_YIM,
    DP_YRE,
    DS_PE,
    DS_QE,
    EP_KA,
    EP_KE,
    EP_KF1,
    EP_SATA,
    EP_SATB,
    EP_TA,
    EP_TB,
    EP_TC,
    EP_TE,
    EP_TF1,
    EP_TR,
    EP_VREF,
    EP_VRMAX,
    EP_VRMIN,
    ET_EXDC2,
    ET_ST_TGR,
    GP_DT,
    GP_PREF,
    GP_R,
    GP_T1,
    GP_T2,
    GP_T3,
    GP_VMAX,
    GP_VMIN,
    GP_WREF,
    GT_TGOV1,
    LP_PI,
    LP_PP,
    LP_QI,
    LP_QP,
    LP_V0,
    LP_VBRK,
    MP_D,
    MP_GD1,
    MP_GD2,
    MP_GQ1,
    MP_GQ2,
    MP_GQD,
    MP_M,
    MP_RA,
    MP_SATA,
    MP_SATB,
    MP_TD10,
    MP_TD20,
    MP_TM0,
    MP_TQ10,
    MP_TQ20,
    MP_VF0,
    MP_WB,
    MP_XD,
    MP_XD1,
    MP_XD2,
    MP_XL,
    MP_XQ,
    MP_XQ1,
    MP_XQ2,
    MT_GENCLS,
    MT_GENROU,
    NDP,
    NEP,
    NGP,
    NLP,
    NMP,
    NPODA,
    NPODP,
    NPP,
    NS_DFIG,
    NS_MACH,
    NS_POD,
    NS_STAT,
    PD_U0,
    POD_MAX_TIE,
    POD_STATE_NAMES,
    PP_K,
    PP_MAX,
    PP_MIN,
    PP_T1,
    PP_T2,
    PP_T3,
    PP_T4,
    PP_TW,
    PT_LEADLAG,
    S_DELTA,
    S_E1D,
    S_E1Q,
    S_E2D,
    S_E2Q,
    S_EXDC2_LA,
    S_EXDC2_LL,
    S_EXDC2_LS,
    S_EXDC2_VP,
    S_EXDC2_W,
    S_GOV_LAG,
    S_GOV_LL,
    S_OMEGA,
    S_PSS_L1,
    S_PSS_L2,
    S_PSS_W,
    S_ST_LL,
    S_ST_VM,
    SP_DROOP,
    SP_SRATIO,
    SP_VREF0,
)
from .network import Branches, bus_positions
from .powerflow import PowerFlowResult, solve_power_flow


class InitError(RuntimeError):
    """The case has no consistent steady state (e.g. a control output outside its limits)."""


def quad_saturation(e1: float, se1: float, e2: float, se2: float) -> tuple[float, float]:
    """Coefficients (A, B) of the PSS/E quadratic saturation Se(x) = B (x - A)^2 / x through (e1, se1), (e2, se2).

    As ANDES 2.0 ``ExcQuadSat``: a = sqrt(se1 e1 / (se2 e2)), A = e2 - (e1 - e2)/(a - 1),
    B = se2 e2 (a - 1)^2 / (e1 - e2)^2; se1 = 0 or se2 = 0 disables saturation (B = 0).
    """
    if se2 == 0.0:
        e2, se2 = e2 + 2.0, se2 + 2.0
    a = math.sqrt(se1 * e1 / (se2 * e2)) if e2 * se2 != 0 else 0.0
    if a == 0.0:
        return (e2 - (e1 - e2) / (a - 1.0)), 0.0
    if abs(a - 1.0) < 1e-12 or e1 == e2:
        raise CaseError(f"saturation points ({e1}, {se1}) and ({e2}, {se2}) give no quadratic curve")
    return e2 - (e1 - e2) / (a - 1.0), se2 * e2 * (a - 1.0) ** 2 / (e1 - e2) ** 2


def derive_parameters(mtype, etype, ptype, gtype, mp, ep, pp, gp) -> None:
    """Fill the derived parameter columns (Norton admittance, reciprocals, lead-lag ratios) in place.

    Arrays may carry a leading batch axis. Call again after changing any base parameter.
    """
    from .layout import (
        EP_ITA,
        EP_ITB,
        EP_ITE,
        EP_ITF1,
        EP_ITR,
        EP_KF1TF1,
        EP_LLR,
        GP_IR,
        GP_IT1,
        GP_IT3,
        GP_R23,
        MP_IM,
        MP_ITD10,
        MP_ITD20,
        MP_ITQ10,
        MP_ITQ20,
        MP_YIM,
        MP_YRE,
        PP_IT2,
        PP_IT4,
        PP_ITW,
        PP_R12,
        PP_R34,
    )

    def inv(a):
        return np.divide(1.0, a, out=np.zeros_like(a), where=a != 0)

    is_rou = mtype == MT_GENROU
    y = 1.0 / (mp[..., MP_RA] + 1j * np.where(is_rou, mp[..., MP_XD2], mp[..., MP_XD1]))
    mp[..., MP_YRE], mp[..., MP_YIM] = y.real, y.imag
    for src, dst in ((MP_TD10, MP_ITD10), (MP_TD20, MP_ITD20), (MP_TQ10, MP_ITQ10), (MP_TQ20, MP_ITQ20), (MP_M, MP_IM)):
        mp[..., dst] = inv(mp[..., src])
    for src, dst in ((EP_TR, EP_ITR), (EP_TA, EP_ITA), (EP_TB, EP_ITB), (EP_TE, EP_ITE), (EP_TF1, EP_ITF1)):
        ep[..., dst] = inv(ep[..., src])
    lead = np.where(etype == ET_EXDC2, ep[..., EP_TC], ep[..., EP_TA])
    ep[..., EP_LLR] = lead * inv(ep[..., EP_TB])
    ep[..., EP_KF1TF1] = ep[..., EP_KF1] * inv(ep[..., EP_TF1])
    pp[..., PP_ITW], pp[..., PP_IT2], pp[..., PP_IT4] = inv(pp[..., PP_TW]), inv(pp[..., PP_T2]), inv(pp[..., PP_T4])
    pp[..., PP_R12] = pp[..., PP_T1] * pp[..., PP_IT2]
    pp[..., PP_R34] = pp[..., PP_T3] * pp[..., PP_IT4]
    gp[..., GP_IR], gp[..., GP_IT1], gp[..., GP_IT3] = inv(gp[..., GP_R]), inv(gp[..., GP_T1]), inv(gp[..., GP_T3])
    gp[..., GP_R23] = gp[..., GP_T2] * gp[..., GP_IT3]


@dataclass
class System:
    """One case, assembled and initialised: engine arrays for a single system (batch axis added later).

    Attributes a user or an env may read: ``machine_ids``, ``machine_bus``, ``bus_ids``, ``x0`` (initial state),
    ``pf`` (power-flow result), ``active_bus`` (bus positions the engine solves directly).
    """

    case: Case
    pf: PowerFlowResult
    branches: Branches
    bus_ids: list[int]
    bus_pos: dict[int, int]
    machine_ids: list[int]
    machine_bus: np.ndarray  # bus position of each machine
    mtype: np.ndarray
    etype: np.ndarray
    ptype: np.ndarray
    gtype: np.ndarray
    mp: np.ndarray
    ep: np.ndarray
    pp: np.ndarray
    gp: np.ndarray
    active_bus: np.ndarray  # bus positions
    gen_a: np.ndarray  # active-bus index of each machine
    nl_a: np.ndarray  # active-bus index of each voltage-dependent load
    nlp: np.ndarray
    y_base: np.ndarray  # dynamic Y (branches + shunts + impedance loads + machine Norton admittances)
    x0: np.ndarray
    va0: np.ndarray
    state_names: list[str] = field(default_factory=list)
    state_mask: np.ndarray | None = None
    tie_branches: list[int] = field(default_factory=list)
    dp: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # wind-farm parameters (n_farm, NDP)
    sp: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # STATCOM parameters (n_statcom, NSP)
    dfig_a: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    stat_a: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    dfig_ids: list[int] = field(default_factory=list)
    statcom_ids: list[int] = field(default_factory=list)
    dfig_bus: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    stat_bus: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    #: POD devices (:mod:`.pod`): case ids, integer table (n_pod, NPODA), parameters in the pre-disturbance network
    #: (n_pod, NPODP), branch index of each tie term (n_pod, POD_MAX_TIE; -1 none)
    pod_ids: list[int] = field(default_factory=list)
    pod_a: np.ndarray = field(default_factory=lambda: np.zeros((0, NPODA), np.int64))
    podp: np.ndarray = field(default_factory=lambda: np.zeros((0, NPODP)))
    pod_tie: np.ndarray = field(default_factory=lambda: np.zeros((0, POD_MAX_TIE), np.int64))

    def pod_params(self, branch_on: np.ndarray) -> np.ndarray:
        """The POD parameters (n_pod, NPODP) in a network with branch statuses ``branch_on`` (a circuit that is
        out drops out of a tie-power input)."""
        return pod_model.topology_params(self.podp, self.pod_tie, np.asarray(branch_on, bool))

    @property
    def scenario_events(self) -> list:
        """The disturbance the case file declares ([event] table): the paper's scenario for the wind cases."""
        from .events import events_from_case

        return events_from_case(self.case)

    @property
    def machine_offset(self) -> int:
        return len(self.machine_ids) * NS_MACH

    def dfig_offset(self, j: int) -> int:
        return self.machine_offset + j * NS_DFIG

    def statcom_offset(self, j: int) -> int:
        return self.machine_offset + len(self.dfig_ids) * NS_DFIG + j * NS_STAT

    def pod_offset(self, i: int) -> int:
        return self.statcom_offset(len(self.statcom_ids)) + i * NS_POD

    @property
    def n_states(self) -> int:
        return self.x0.shape[0]

    def y_with(self, faults: Sequence, branch_on: np.ndarray) -> np.ndarray:
        """Dynamic admittance matrix for a topology: branch statuses and fault shunts applied."""
        y = self.y_base.copy()
        br = self.branches
        for k in range(len(br)):
            if br.in_service[k] and not branch_on[k]:
                sign = -1.0
            elif not br.in_service[k] and branch_on[k]:
                sign = 1.0
            else:
                continue
            i, j = br.f[k], br.t[k]
            y[i, i] += sign * br.yff[k]
            y[i, j] += sign * br.yft[k]
            y[j, i] += sign * br.ytf[k]
            y[j, j] += sign * br.ytt[k]
        for pos, f in faults:
            vn = float(self.case["bus"]["vn_kv"][pos])
            if f.kind == "1phg":
                z2, z0 = self.sequence_impedances(pos)
                y[pos, pos] += 1.0 / (z2 + z0 + 3.0 * f.impedance_pu(vn, self.case.base_mva))
            else:
                y[pos, pos] += f.admittance_pu(vn, self.case.base_mva)
        return y

    def sequence_impedances(self, pos: int) -> tuple[complex, complex]:
        """Negative- and zero-sequence Thevenin impedances (Z2, Z0) at bus position ``pos``, pu.

        Z2: the pre-disturbance positive-sequence dynamic network (machines behind x''d, farms behind X',
        impedance loads), the usual approximation Z2 = Z1'' (Kundur 1994, section 13.4; Grainger & Stevenson
        1994, ch. 12). Z0: lines with z0 = k z1 and b0 = kb b1 (case header ``zero_seq_line_ratio`` k, default 3,
        ``zero_seq_charging_ratio`` kb, default 0.6), every transformer YNd grounded on its higher-voltage side
        (a shunt of its leakage impedance there), machines and loads without a zero-sequence path. A bus with no
        path to ground gets Z0 of 1e6 pu (no fault current).
        """
        cache = self.__dict__.setdefault("_seq_cache", {})
        if pos in cache:
            return cache[pos]
        z2 = np.linalg.inv(self.y_base)[pos, pos]
        k = float(self.case.header.get("zero_seq_line_ratio", 3.0))
        kb = float(self.case.header.get("zero_seq_charging_ratio", 0.6))
        n = len(self.bus_ids)
        y0 = np.zeros((n, n), complex)
        vn = self.case["bus"]["vn_kv"]
        for t in ("line", "transformer"):
            if not self.case.has(t):
                continue
            tb = self.case[t]
            for i in range(len(tb)):
                if not tb["in_service"][i]:
                    continue
                a, b = self.bus_pos[int(tb["from_bus"][i])], self.bus_pos[int(tb["to_bus"][i])]
                z1 = complex(tb["r_pu"][i], tb["x_pu"][i])
                if t == "line":
                    ys = 1.0 / (k * z1)
                    bc = 1j * kb * tb["b_pu"][i] / 2
                    y0[a, a] += ys + bc
                    y0[b, b] += ys + bc
                    y0[a, b] -= ys
                    y0[b, a] -= ys
                else:
                    hv = a if vn[a] >= vn[b] else b
                    y0[hv, hv] += 1.0 / z1
        y0[np.diag_indices(n)] += 1e-6
        z0 = np.linalg.inv(y0)[pos, pos]
        cache[pos] = (complex(z2), complex(z0))
        return cache[pos]

    def topology_matrices(self, events: Sequence) -> tuple:
        """(times, topo_after, Zaa list, Z[:, active] list) for an event list."""
        times, after, topos = compile_events(events, self.bus_pos, self.branches.ids, self.branches.in_service)
        zaa, zba = [], []
        for faults, on in topos:
            y = self.y_with(faults, on)
            try:
                z = np.linalg.inv(y)
            except np.linalg.LinAlgError:
                raise InitError("a topology of the event list leaves the network singular (an island?)") from None
            zba.append(z[:, self.active_bus])
            zaa.append(z[np.ix_(self.active_bus, self.active_bus)])
        return times, after, zaa, zba

    def derivs(self, x: np.ndarray, zaa: np.ndarray | None = None, podp: np.ndarray | None = None,
               va: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
        """dx/dt at state ``x`` in the pre-disturbance topology (or the given ``zaa`` and POD parameters ``podp``
        of another one); ``va`` (active-bus voltages), if given, is the warm start and receives the solution."""
        if zaa is None:
            zaa = self._zaa0
        if podp is None:
            podp = self.podp
        dx, ok = kernel.eval_derivs(
            x,
            self.mtype,
            self.etype,
            self.ptype,
            self.gtype,
            self.mp,
            self.ep,
            self.pp,
            self.gp,
            self.gen_a,
            zaa,
            self.nl_a,
            self.nlp,
            self.va0.copy() if va is None else va,
            self.dp,
            self.sp,
            self.dfig_a,
            self.stat_a,
            self.pod_a,
            np.ascontiguousarray(podp),
        )
        if not ok:
            raise InitError("network solution failed")
        return dx

    def network_solution(self, x: np.ndarray) -> np.ndarray:
        """Active-bus voltages of the network solved at state ``x`` (pre-disturbance topology)."""
        va = self.va0.copy()
        self.derivs(x, va=va)
        return va


def _table_rows(case: Case, name: str):
    if not case.has(name):
        return {}
    tb = case[name]
    return {int(tb["machine"][i]): tb.row(i) for i in range(len(tb))}


def _genrou_init(mtype, mp, v: complex, s: complex):
    """Steady state of one machine from its terminal voltage and power (Newton on the GENROU equations)."""
    it = np.conj(s / v)
    if mtype == MT_GENCLS:
        e = v + complex(mp[MP_RA], mp[MP_XD1]) * it
        return np.array([np.angle(e), abs(e)]), None
    ra, xq, xd, xd1, xq1, xl = (mp[MP_RA], mp[MP_XQ], mp[MP_XD], mp[MP_XD1], mp[MP_XQ1], mp[MP_XL])
    d0 = np.angle(v + complex(ra, xq) * it)
    rot = complex(math.sin(d0), math.cos(d0))
    vdq, idq = v * rot, it * rot
    i_d, i_q = idq.real, idq.imag
    e1q = idq.imag * 0 + vdq.imag + ra * i_q + xd1 * i_d
    e1d = (xq - xq1) * i_q
    u = np.array([d0, e1q, e1d, e1q - (xd1 - xl) * i_d, e1d + (xq1 - xl) * i_q, e1q + (xd - xd1) * i_d])
    x = np.zeros(NS_MACH)
    out = np.empty(10)

    def resid(u):
        x[S_DELTA], x[S_E1Q], x[S_E1D], x[S_E2D], x[S_E2Q] = u[:5]
        machines.genrou_eval(x, 0, 0, mtype, mp.reshape(1, -1), v, u[5], math.sin(u[0]), math.cos(u[0]), out)
        inet = complex(out[0], out[1]) * complex(math.sin(u[0]), -math.cos(u[0]))
        return np.array([out[5], out[6], out[7], out[8], inet.real - it.real, inet.imag - it.imag])

    for _ in range(30):
        r = resid(u)
        if np.max(np.abs(r)) < 1e-14:
            break
        jac = np.empty((6, 6))
        for j in range(6):
            du = np.zeros(6)
            du[j] = 1e-7
            jac[:, j] = (resid(u + du) - resid(u - du)) / 2e-7
        u = u - np.linalg.solve(jac, r)
    else:
        raise InitError(f"GENROU initialisation did not converge (residual {np.max(np.abs(resid(u))):.3g})")
    return u[:5], u[5]


def build_system(case: Case | str, variant: str | None = None) -> System:
    """Assemble and initialise ``case`` (a :class:`Case` or a case name)."""
    if isinstance(case, str):
        case = load_case(case, variant=variant)
    base = case.base_mva
    bus_pos = bus_positions(case)
    farms, stats, dp, sp = device_tables(case)
    pf, x_farm, x_stat = _device_power_flow(case, bus_pos, farms, stats, dp, sp)
    bus_ids = [int(b) for b in case["bus"]["id"]]
    vn_bus = case["bus"]["vn_kv"]
    gen = case["generator"]
    gen_bus = {int(gen["id"][i]): bus_pos[int(gen["bus"][i])] for i in range(len(gen))}

    rows = []  # (id, mtype, row)
    for tname, mt in (("genrou", MT_GENROU), ("gencls", MT_GENCLS)):
        if case.has(tname):
            tb = case[tname]
            rows += [(int(tb["id"][i]), mt, tb.row(i)) for i in range(len(tb))]
    if not rows:
        raise CaseError(f"case {case.name!r}: no synchronous machine ([genrou] or [gencls])")
    rows.sort(key=lambda r: r[0])
    ng = len(rows)
    machined = {r[0]: k for k, r in enumerate(rows)}
    exdc2 = _table_rows(case, "exdc2")
    sttgr = _table_rows(case, "st_tgr")
    pss = _table_rows(case, "pss_leadlag")
    tgov = _table_rows(case, "tgov1")

    mtype = np.zeros(ng, np.int64)
    etype = np.zeros(ng, np.int64)
    ptype = np.zeros(ng, np.int64)
    gtype = np.zeros(ng, np.int64)
    mp = np.zeros((ng, NMP))
    ep = np.zeros((ng, NEP))
    pp = np.zeros((ng, NPP))
    gp = np.zeros((ng, NGP))
    machine_bus = np.zeros(ng, np.int64)
    wb = 2 * math.pi * case.freq_hz
    for k, (mid, mt, r) in enumerate(rows):
        b = gen_bus[int(r["gen"])]
        machine_bus[k] = b
        zs = (r["vn_kv"] ** 2 / r["sn_mva"]) / (vn_bus[b] ** 2 / base)
        ps = r["sn_mva"] / base
        mtype[k] = mt
        mp[k, MP_M] = r["M"] * ps
        mp[k, MP_D] = r["D"] * ps
        mp[k, MP_RA] = r["ra"] * zs
        mp[k, MP_XD1] = r["xd1"] * zs
        mp[k, MP_WB] = wb
        if mt == MT_GENROU:
            for col, idx in (
                ("xl", MP_XL),
                ("xd", MP_XD),
                ("xq", MP_XQ),
                ("xq1", MP_XQ1),
                ("xd2", MP_XD2),
                ("xq2", MP_XQ2),
            ):
                mp[k, idx] = r[col] * zs
            for col, idx in (("Td10", MP_TD10), ("Td20", MP_TD20), ("Tq10", MP_TQ10), ("Tq20", MP_TQ20)):
                mp[k, idx] = r[col]
            where = f"case {case.name!r}: genrou {mid}"
            if abs(r["xd2"] - r["xq2"]) > 1e-12:
                raise CaseError(f"{where}: xd2 must equal xq2 (GENROU with x''d = x''q), got {r['xd2']}, {r['xq2']}")
            if not r["xl"] < r["xd2"] < r["xd1"] < r["xd"]:
                raise CaseError(f"{where}: needs xl < xd2 < xd1 < xd, got {r['xl']}, {r['xd2']}, {r['xd1']}, {r['xd']}")
            if not r["xl"] < r["xq2"] < r["xq1"] < r["xq"]:
                raise CaseError(f"{where}: needs xl < xq2 < xq1 < xq, got {r['xl']}, {r['xq2']}, {r['xq1']}, {r['xq']}")
            if not r["Td20"] < r["Td10"] or not r["Tq20"] < r["Tq10"]:
                raise CaseError(f"{where}: sub-transient time constants must be below the transient ones")
            xl, xd, xq, xd1, xq1, xd2 = (mp[k, i] for i in (MP_XL, MP_XD, MP_XQ, MP_XD1, MP_XQ1, MP_XD2))
            mp[k, MP_GD1] = (xd2 - xl) / (xd1 - xl)
            mp[k, MP_GQ1] = (xd2 - xl) / (xq1 - xl)
            mp[k, MP_GD2] = (xd1 - xd2) / (xd1 - xl) ** 2
            mp[k, MP_GQ2] = (xq1 - xd2) / (xq1 - xl) ** 2
            mp[k, MP_GQD] = (xq - xl) / (xd - xl)
            s12 = r["S12"] if r["S12"] != 0 else 1.0
            mp[k, MP_SATA], mp[k, MP_SATB] = quad_saturation(1.0, r["S10"], 1.2, s12)
        if mid in exdc2:
            e = exdc2[mid]
            etype[k] = ET_EXDC2
            for col, idx in (
                ("TR", EP_TR),
                ("TA", EP_TA),
                ("TC", EP_TC),
                ("TB", EP_TB),
                ("TE", EP_TE),
                ("TF1", EP_TF1),
                ("KF1", EP_KF1),
                ("KA", EP_KA),
                ("KE", EP_KE),
                ("VRMAX", EP_VRMAX),
                ("VRMIN", EP_VRMIN),
            ):
                ep[k, idx] = e[col]
            ep[k, EP_SATA], ep[k, EP_SATB] = quad_saturation(e["E1"], e["SE1"], e["E2"], e["SE2"])
        elif mid in sttgr:
            e = sttgr[mid]
            etype[k] = ET_ST_TGR
            ep[k, EP_KA], ep[k, EP_TR], ep[k, EP_TB] = e["KA"], e["TR"], e["TB"]
            ep[k, EP_TA] = e["TA"] if e["TA"] > 0 else e["TB"]  # TA = 0: no transient gain reduction
            ep[k, EP_VRMAX], ep[k, EP_VRMIN] = e["EFD_MAX"], e["EFD_MIN"]
        if mid in pss:
            s = pss[mid]
            ptype[k] = PT_LEADLAG
            for col, idx in (
                ("KSTAB", PP_K),
                ("TW", PP_TW),
                ("T1", PP_T1),
                ("T2", PP_T2),
                ("T3", PP_T3),
                ("T4", PP_T4),
                ("VS_MAX", PP_MAX),
                ("VS_MIN", PP_MIN),
            ):
                pp[k, idx] = s[col]
        if mid in tgov:
            g = tgov[mid]
            gtype[k] = GT_TGOV1
            gp[k, GP_R] = g["R"] / ps
            gp[k, GP_VMAX], gp[k, GP_VMIN], gp[k, GP_DT] = g["VMAX"] * ps, g["VMIN"] * ps, g["Dt"] * ps
            gp[k, GP_T1], gp[k, GP_T2], gp[k, GP_T3] = g["T1"], g["T2"], g["T3"]
            gp[k, GP_WREF] = 1.0
    for tname, rowsd in (("exdc2", exdc2), ("st_tgr", sttgr), ("pss_leadlag", pss), ("tgov1", tgov)):
        for mid in rowsd:
            if mid not in machined:
                raise CaseError(f"case {case.name!r}: [{tname}] refers to machine {mid}, which does not exist")

    derive_parameters(mtype, etype, ptype, gtype, mp, ep, pp, gp)

    # machines take the whole generation at their bus
    mbus_set = set(machine_bus.tolist())
    for i in range(len(gen)):
        if gen_bus[int(gen["id"][i])] not in mbus_set:
            raise CaseError(f"case {case.name!r}: generator {int(gen['id'][i])} has no dynamic machine")

    # loads: constant-impedance part into Y, the rest as voltage-dependent injections
    n = len(bus_ids)
    y_load = np.zeros(n, complex)
    nl_bus, nl_par = [], []
    v_brk = case_header_value(case, "load_v_brk_pu", 0.5)
    if isinstance(v_brk, bool) or not isinstance(v_brk, (int, float)) or not 0.0 < v_brk <= 1.0:
        raise CaseError(f"case {case.name!r}: [case] load_v_brk_pu must be in (0, 1], got {v_brk!r}")
    v_brk = float(v_brk)
    if case.has("load"):
        ld = case["load"]
        for i in range(len(ld)):
            b = bus_pos[int(ld["bus"][i])]
            v0 = abs(pf.v[b])
            p, q = ld["p_pu"][i], ld["q_pu"][i]
            y_load[b] += complex(ld["p_z"][i] * p, -ld["q_z"][i] * q) / v0**2
            if ld["p_i"][i] or ld["q_i"][i] or ld["p_p"][i] or ld["q_p"][i]:
                if b not in nl_bus:  # one voltage-dependent injection per bus, summing its load rows
                    nl_bus.append(b)
                    nl_par.append(np.zeros(NLP))
                lp = nl_par[nl_bus.index(b)]
                lp[LP_PI] += ld["p_i"][i] * p
                lp[LP_QI] += ld["q_i"][i] * q
                lp[LP_PP] += ld["p_p"][i] * p
                lp[LP_QP] += ld["q_p"][i] * q
                lp[LP_V0], lp[LP_VBRK] = v0, v_brk
    dfig_bus = np.array([bus_pos[int(r["bus"])] for r, _ in farms], np.int64)
    stat_bus = np.array([bus_pos[int(r["bus"])] for r, _ in stats], np.int64)
    # tie: branches whose ends lie in different areas, measured at the from-area end
    tie = []
    fa = int(case_header_value(case, "tie_from_area", 1))
    ta = int(case_header_value(case, "tie_to_area", 2))
    area = case["bus"]["area"]
    for k in range(len(pf.branches)):
        af, at = area[pf.branches.f[k]], area[pf.branches.t[k]]
        if (af, at) in ((fa, ta), (ta, fa)):
            tie.append(k)
    active = list(machine_bus)
    for b in list(nl_bus) + list(dfig_bus) + list(stat_bus) + pod_model.pod_buses(case, bus_pos, pf.branches, tie):
        if b not in active:  # the PODs' measured buses are solved directly too (no injection of their own)
            active.append(b)
    active_bus = np.array(active, np.int64)
    gen_a = np.array([active.index(b) for b in machine_bus], np.int64)
    nl_a = np.array([active.index(b) for b in nl_bus], np.int64)
    dfig_a = np.array([active.index(b) for b in dfig_bus], np.int64)
    stat_a = np.array([active.index(b) for b in stat_bus], np.int64)
    nlp = np.array(nl_par, dtype=float).reshape(len(nl_par), NLP)

    y_base = pf.ybus.copy()
    y_base[np.diag_indices(n)] += y_load
    for k in range(ng):
        b = machine_bus[k]
        y_base[b, b] += machines.machine_y(k, mtype[k], mp)
    for j, b in enumerate(dfig_bus):
        y_base[b, b] += complex(dp[j, DP_YRE], dp[j, DP_YIM]) * dp[j, DP_SRATIO]

    # steady state of every machine and control
    x0 = np.zeros(ng * NS_MACH)
    for k, (mid, _mt, _r) in enumerate(rows):
        o = k * NS_MACH
        b = machine_bus[k]
        v = pf.v[b]
        s = pf.s_gen[b]
        where = f"case {case.name!r}: machine {mid}"
        u, vf0 = _genrou_init(mtype[k], mp[k], v, s)
        x0[o + S_OMEGA] = 1.0
        if mtype[k] == MT_GENCLS:
            x0[o + S_DELTA], x0[o + S_E1Q] = u
            vf0 = 0.0
        else:
            x0[o + S_DELTA], x0[o + S_E1Q], x0[o + S_E1D], x0[o + S_E2D], x0[o + S_E2Q] = u
        buf = np.empty(10)
        machines.genrou_eval(x0, o, k, mtype[k], mp, v, vf0, math.sin(x0[o]), math.cos(x0[o]), buf)
        tm0 = buf[4]
        vm = abs(v)
        if etype[k] == ET_EXDC2:
            a, bsat = ep[k, EP_SATA], ep[k, EP_SATB]
            se0 = bsat * (vf0 - a) ** 2 / vf0 if (vf0 > a and bsat != 0) else 0.0
            vr0 = (ep[k, EP_KE] + se0) * vf0
            if not ep[k, EP_VRMIN] <= vr0 <= ep[k, EP_VRMAX]:
                raise InitError(f"{where}: EXDC2 regulator output {vr0:.4f} outside [VRMIN, VRMAX]")
            x0[o + S_EXDC2_VP] = vf0
            x0[o + S_EXDC2_LS] = vm
            x0[o + S_EXDC2_LL] = vr0 / ep[k, EP_KA]
            x0[o + S_EXDC2_LA] = vr0
            x0[o + S_EXDC2_W] = vf0
            ep[k, EP_VREF] = vm + vr0 / ep[k, EP_KA]
        elif etype[k] == ET_ST_TGR:
            if not ep[k, EP_VRMIN] <= vf0 <= ep[k, EP_VRMAX]:
                raise InitError(f"{where}: field voltage {vf0:.4f} outside [EFD_MIN, EFD_MAX]")
            x0[o + S_ST_VM] = vm
            x0[o + S_ST_LL] = vf0 / ep[k, EP_KA]
            ep[k, EP_VREF] = vm + vf0 / ep[k, EP_KA]
        mp[k, MP_VF0] = vf0
        mp[k, MP_TM0] = tm0
        if gtype[k] == GT_TGOV1:
            if not gp[k, GP_VMIN] <= tm0 <= gp[k, GP_VMAX]:
                raise InitError(f"{where}: TGOV1 initial valve position {tm0:.4f} outside [VMIN, VMAX]")
            x0[o + S_GOV_LAG] = tm0
            x0[o + S_GOV_LL] = tm0
            gp[k, GP_PREF] = tm0
    derive_parameters(mtype, etype, ptype, gtype, mp, ep, pp, gp)
    names, mask = [], np.zeros(ng * NS_MACH, bool)
    slot_names = {
        S_DELTA: "delta",
        S_OMEGA: "omega",
        S_E1Q: "e1q",
        S_E1D: "e1d",
        S_E2D: "e2d",
        S_E2Q: "e2q",
    }
    for k, (mid, _mt, _r) in enumerate(rows):
        o = k * NS_MACH
        used = [S_DELTA, S_OMEGA] + ([S_E1Q, S_E1D, S_E2D, S_E2Q] if mtype[k] == MT_GENROU else [])
        labels = dict(slot_names)
        if etype[k] == ET_EXDC2:
            used += [S_EXDC2_VP, S_EXDC2_LS, S_EXDC2_LL, S_EXDC2_LA, S_EXDC2_W]
            labels.update(
                {
                    S_EXDC2_VP: "exdc2_vp",
                    S_EXDC2_LS: "exdc2_ls",
                    S_EXDC2_LL: "exdc2_ll",
                    S_EXDC2_LA: "exdc2_la",
                    S_EXDC2_W: "exdc2_w",
                }
            )
        elif etype[k] == ET_ST_TGR:
            used += [S_ST_VM, S_ST_LL]
            labels.update({S_ST_VM: "exc_vm", S_ST_LL: "exc_tgr"})
        if ptype[k] == PT_LEADLAG:
            used += [S_PSS_W, S_PSS_L1, S_PSS_L2]
            labels.update({S_PSS_W: "pss_w", S_PSS_L1: "pss_ll1", S_PSS_L2: "pss_ll2"})
        if gtype[k] == GT_TGOV1:
            used += [S_GOV_LAG, S_GOV_LL]
            labels.update({S_GOV_LAG: "gov_lag", S_GOV_LL: "gov_ll"})
        for s in range(NS_MACH):
            names.append(f"{labels.get(s, f'unused{s}')}_G{mid}")
        for s in used:
            mask[o + s] = True
        if mtype[k] == MT_GENCLS:
            mask[o + S_E1Q] = False  # constant EMF

    from .layout import DFIG_STATE_NAMES, STAT_STATE_NAMES

    x0 = np.concatenate([x0, *x_farm, *x_stat]) if (x_farm or x_stat) else x0
    for r, _ in farms:
        names += [f"{n}_W{int(r['id'])}" for n in DFIG_STATE_NAMES]
    for r, _ in stats:
        names += [f"{n}_S{int(r['id'])}" for n in STAT_STATE_NAMES]
    mask = np.concatenate([mask, np.ones(len(x0) - len(mask), bool)])

    dfig_ids = [int(r["id"]) for r, _ in farms]
    statcom_ids = [int(r["id"]) for r, _ in stats]
    pod_ids, pod_a, podp, pod_tie = pod_model.pod_arrays(case, active, dfig_ids, statcom_ids, dfig_a, pf.branches,
                                                         tie)  # fmt: skip
    if pod_ids:
        x0 = np.concatenate([x0, np.zeros(len(pod_ids) * NS_POD)])  # washout output 0 at the steady state
        for i, pid in enumerate(pod_ids):
            names += [f"{n}_P{pid}" for n in POD_STATE_NAMES]
            ll1, ll2 = pod_model.uses_stage(podp[i])
            mask = np.concatenate([mask, [True, ll1, ll2]])  # a bypassed stage's state stays at 0

    system = System(
        case,
        pf,
        pf.branches,
        bus_ids,
        bus_pos,
        [r[0] for r in rows],
        machine_bus,
        mtype,
        etype,
        ptype,
        gtype,
        mp,
        ep,
        pp,
        gp,
        active_bus,
        gen_a,
        nl_a,
        nlp,
        y_base,
        x0,
        pf.v[active_bus].astype(complex),
        names,
        mask,
        tie,
        dp,
        sp,
        dfig_a,
        stat_a,
        dfig_ids,
        statcom_ids,
        dfig_bus,
        stat_bus,
        pod_ids,
        pod_a,
        podp,
        pod_tie,
    )
    _, _, zaa, _ = system.topology_matrices([])
    system._zaa0 = zaa[0]
    if pod_ids:  # each POD's input at the steady state, from the network solution at x0
        va = system.network_solution(x0)
        nd = len(dfig_ids)
        podp[:, PD_U0] = pod_model.pod_inputs(x0, va, pod_a, podp, np.ascontiguousarray(dp.reshape(nd, NDP)),
                                              dfig_a, ng)  # fmt: skip
    dx = system.derivs(x0)
    worst = int(np.argmax(np.abs(dx)))
    if abs(dx[worst]) > 1e-8:
        raise InitError(
            f"case {case.name!r}: initial state is not an equilibrium: d{names[worst]}/dt = {dx[worst]:.3g}"
        )
    return system


def _device_power_flow(case, bus_pos, farms, stats, dp, sp):
    """Power flow consistent with the devices' own steady states.

    A farm injects the P_e and Q_e of its MPPT steady state at the power-flow voltage; a STATCOM bus is voltage
    controlled at V = Vs0 - X_droop i_q (its droop characteristic with the reference at Vs0). Iterates the power
    flow and the device steady states to a fixed point.
    """
    if not farms and not stats:
        return solve_power_flow(case), [], []
    dfig_bus = [bus_pos[int(r["bus"])] for r, _ in farms]
    stat_bus = [bus_pos[int(r["bus"])] for r, _ in stats]
    pq_farm = [0j] * len(farms)
    for j in range(len(farms)):  # lossless MPPT guess
        lam, _ = cp_optimum(tuple(dp[j, DP_C1 : DP_C6 + 1]))
        wr = lam * dp[j, DP_VW] / dp[j, DP_OMB_R]
        pq_farm[j] = complex(min(dp[j, DP_KOPT] * wr**3, dp[j, DP_PMAX]), dp[j, DP_QREF])
    vset = [sp[j, SP_VREF0] for j in range(len(stats))]
    x_farm, x_stat = [], []
    farm_q_sys = [0.0] * len(stats)  # farm reactive injection sharing each STATCOM's bus
    for _ in range(50):
        extra_pq: dict[int, complex] = {}
        for j, b in enumerate(dfig_bus):
            extra_pq[b] = extra_pq.get(b, 0j) + pq_farm[j] * dp[j, DP_SRATIO]
        extra_pv: dict[int, tuple[float, float]] = {}
        for j, b in enumerate(stat_bus):
            p_b = extra_pq.pop(b, 0j)
            if b in extra_pv:
                raise CaseError(f"case {case.name!r}: two STATCOMs on one bus")
            extra_pv[b] = (p_b.real, vset[j])
            farm_q_sys[j] = p_b.imag
        pf = solve_power_flow(case, extra_pq=extra_pq, extra_pv=extra_pv)
        change = 0.0
        x_farm = []
        for j, b in enumerate(dfig_bus):
            x, sig = dfig_steady_state(dp[j], pf.v[b], f"case {case.name!r}: wind farm {int(farms[j][0]['id'])}")
            new = complex(sig[DS_PE], sig[DS_QE])
            change = max(change, abs(new - pq_farm[j]))
            pq_farm[j] = new
            x_farm.append(x)
        x_stat = []
        for j, b in enumerate(stat_bus):
            q_sys = pf.s_gen[b].imag - farm_q_sys[j]
            q_own = q_sys / sp[j, SP_SRATIO]
            vm = abs(pf.v[b])
            new_v = sp[j, SP_VREF0] - sp[j, SP_DROOP] * q_own / vm
            change = max(change, abs(new_v - vset[j]))
            vset[j] = new_v
            x_stat.append(
                statcom_steady_state(
                    sp[j], pf.v[b], q_own, f"case {case.name!r}: STATCOM {int(stats[j][0]['id'])}", False
                )
            )
        if change < 1e-12:
            for j, b in enumerate(stat_bus):
                q_own = (pf.s_gen[b].imag - farm_q_sys[j]) / sp[j, SP_SRATIO]
                statcom_steady_state(sp[j], pf.v[b], q_own, f"case {case.name!r}: STATCOM {int(stats[j][0]['id'])}")
            return pf, x_farm, x_stat
    raise InitError(f"case {case.name!r}: power flow and device steady states did not converge together")


def case_header_value(case: Case, key: str, default):
    """A scalar from the case's [case] header (e.g. ``tie_from_area``), or ``default``."""
    return case.header.get(key, default)
