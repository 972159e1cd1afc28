"""Synchronous machines and their controls on the Python side: parameter assembly from the case tables
(``genrou``/``gencls``, ``exdc2``/``ieeex1``, ``st_tgr``, ``pss_leadlag``, ``tgov1``/``tgov1n``; an ``ieeest`` row
marks its machine's PSS code, the PSS itself is a family of its own, :mod:`.ieeest`) into the packed arrays of
:mod:`.layout`, the steady-state initialisation from the power flow, and the state names. The compiled machine
equations are in :mod:`.machines`; each control is a device family of its own, whose module holds its table
schema, equations, row assembly, steady state and state names: :mod:`.exciters`, :mod:`.pss`, :mod:`.governors`
(this module runs them per machine).

Machine and control data are converted from their own base to the system base as PSS/E and ANDES do:
impedances by (V_n^2 / S_n) / (V_b^2 / S_b), powers and inertia (M = 2H) by S_n / S_b, droop R by S_b / S_n.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..case import Case, CaseError
from . import exciters, governors, machines
from . import pss as pss_family
from .layout import (
    EP_KF1,
    EP_TA,
    EP_TB,
    EP_TC,
    EP_TE,
    EP_TF1,
    EP_TR,
    ET_EXDC2,
    ET_IEEEX1,
    ET_NONE,
    GP_R,
    GP_T1,
    GP_T2,
    GP_T3,
    GT_TGOV1,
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
    MP_YIM,
    MP_YRE,
    MT_GENCLS,
    MT_GENROU,
    NEP,
    NGP,
    NMP,
    NPP,
    NS_MACH,
    NS_PSS,
    PP_T1,
    PP_T2,
    PP_T3,
    PP_T4,
    PP_TW,
    PT_IEEEST,
    PT_LEADLAG,
    S_DELTA,
    S_E1D,
    S_E1Q,
    S_E2D,
    S_E2Q,
    S_OMEGA,
)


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
    lead = np.where((etype == ET_EXDC2) | (etype == ET_IEEEX1), ep[..., EP_TC], ep[..., EP_TA])
    ep[..., EP_LLR] = lead * inv(ep[..., EP_TB])
    ep[..., EP_KF1TF1] = ep[..., EP_KF1] * inv(ep[..., EP_TF1])
    pp[..., PP_ITW], pp[..., PP_IT2], pp[..., PP_IT4] = inv(pp[..., PP_TW]), inv(pp[..., PP_T2]), inv(pp[..., PP_T4])
    pp[..., PP_R12] = pp[..., PP_T1] * pp[..., PP_IT2]
    pp[..., PP_R34] = pp[..., PP_T3] * pp[..., PP_IT4]
    gp[..., GP_IR], gp[..., GP_IT1], gp[..., GP_IT3] = inv(gp[..., GP_R]), inv(gp[..., GP_T1]), inv(gp[..., GP_T3])
    gp[..., GP_R23] = gp[..., GP_T2] * gp[..., GP_IT3]


@dataclass
class MachineSet:
    """The synchronous machines of a case in engine order (by id), with their model codes and packed parameters
    (system base) and their buses (positions)."""

    rows: list  # (id, machine model code, case row), by id
    mtype: np.ndarray
    etype: np.ndarray
    ptype: np.ndarray
    gtype: np.ndarray
    mp: np.ndarray
    ep: np.ndarray
    pp: np.ndarray
    gp: np.ndarray
    machine_bus: np.ndarray

    @property
    def ids(self) -> list[int]:
        return [r[0] for r in self.rows]

    @property
    def mctl(self) -> np.ndarray:
        """The control map (ng, 3) int64 (:data:`.layout.MC_EXC` ...): each machine's device index in the
        exciter, lead-lag PSS and governor families (devices numbered in machine order), -1 for none."""
        has = np.stack([self.etype != ET_NONE, self.ptype == PT_LEADLAG, self.gtype == GT_TGOV1], axis=1)
        return np.where(has, np.cumsum(has, axis=0) - 1, -1).astype(np.int64)


#: cases whose published xl > xd2 has been warned of in this process
_XL_WARNED: set[str] = set()


def machine_parameters(case: Case, gen_bus: dict) -> MachineSet:
    """Every machine and its exciter, PSS and governor from the case tables, on the system base; the derived
    columns filled (:func:`derive_parameters`). ``gen_bus``: the bus position of each generator id.
    ``CaseError`` names a missing machine, a control referring to no machine, or inconsistent reactances."""
    base = case.base_mva
    vn_bus = case["bus"]["vn_kv"]
    gen = case["generator"]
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
    ieeex1 = _table_rows(case, "ieeex1")
    sttgr = _table_rows(case, "st_tgr")
    pss = _table_rows(case, "pss_leadlag")
    ieeest = _table_rows(case, "ieeest")
    tgov1, tgov1n = _table_rows(case, "tgov1"), _table_rows(case, "tgov1n")
    tgov = tgov1 | tgov1n  # TGOV1N: TGOV1 with Pref after the gain
    for a, b, what in (
        (exdc2, ieeex1, "exciter"),
        (exdc2, sttgr, "exciter"),
        (ieeex1, sttgr, "exciter"),
        (pss, ieeest, "PSS"),
        (tgov1, tgov1n, "governor"),
    ):
        both = sorted(set(a) & set(b))
        if both:
            raise CaseError(f"case {case.name!r}: machine {both[0]} has two {what}s")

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
    xl_above = []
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
            if not r["xd2"] < r["xd1"] < r["xd"] or not r["xl"] < r["xd1"]:
                raise CaseError(f"{where}: needs xd2 < xd1 < xd and xl < xd1, got xl {r['xl']}, xd2 {r['xd2']}, "
                                f"xd1 {r['xd1']}, xd {r['xd']}")  # fmt: skip
            if not r["xq2"] < r["xq1"] < r["xq"] or not r["xl"] < r["xq1"]:
                raise CaseError(f"{where}: needs xq2 < xq1 < xq and xl < xq1, got xl {r['xl']}, xq2 {r['xq2']}, "
                                f"xq1 {r['xq1']}, xq {r['xq']}")  # fmt: skip
            if not r["xl"] < r["xd2"]:
                # the equations hold; the leakage above x''d is implausible but published so (the IEEE 39-bus
                # dynamic data as ANDES and PSS/E carry it), and ANDES warns only (its GENROU InitChecker xl <= xd2)
                xl_above.append(mid)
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
            exciters.exciter_row("exdc2", exdc2[mid], k, etype, ep)
        elif mid in ieeex1:
            exciters.exciter_row("ieeex1", ieeex1[mid], k, etype, ep)
        elif mid in sttgr:
            exciters.exciter_row("st_tgr", sttgr[mid], k, etype, ep)
        if mid in pss:
            pss_family.pss_row(pss[mid], k, ptype, pp)
        if mid in ieeest:
            ptype[k] = PT_IEEEST
        if mid in tgov:
            governors.governor_row(tgov[mid], k, ps, gtype, gp)
    for tname, rowsd in (("exdc2", exdc2), ("ieeex1", ieeex1), ("st_tgr", sttgr), ("pss_leadlag", pss),
                         ("ieeest", ieeest), ("tgov1", tgov)):  # fmt: skip
        for mid in rowsd:
            if mid not in machined:
                raise CaseError(f"case {case.name!r}: [{tname}] refers to machine {mid}, which does not exist")

    if xl_above and case.name not in _XL_WARNED:  # once per case and process (a random env builds many)
        _XL_WARNED.add(case.name)
        warnings.warn(f"case {case.name!r}: genrou {', '.join(map(str, xl_above))}: xl is not below xd2 (kept, as "
                      "ANDES and PSS/E do: the equations hold)", stacklevel=3)  # fmt: skip
    derive_parameters(mtype, etype, ptype, gtype, mp, ep, pp, gp)

    # machines take the whole generation at their bus (a WECC plant's generator has its converter instead)
    mbus_set = set(machine_bus.tolist())
    plant_gens = {int(g) for g in case["regca1"]["gen"]} if case.has("regca1") else set()
    for i in range(len(gen)):
        if gen_bus[int(gen["id"][i])] not in mbus_set and int(gen["id"][i]) not in plant_gens:
            raise CaseError(f"case {case.name!r}: generator {int(gen['id'][i])} has no dynamic machine")
    return MachineSet(rows, mtype, etype, ptype, gtype, mp, ep, pp, gp, machine_bus)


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
        # rounding in E'' is amplified by the Norton admittance 1/(ra + j x''d): with the 39-bus machines' small
        # x''d on the system base (2.2e-4 pu for GENROU_10) it keeps the residual above 1e-14
        res = np.max(np.abs(resid(u)))
        if res > 1e-14 * max(1.0, abs(it), abs(complex(mp[MP_YRE], mp[MP_YIM])) * abs(v)):
            raise InitError(f"GENROU initialisation did not converge (residual {res:.3g})")
    return u[:5], u[5]


def machine_steady_state(case: Case, ms: MachineSet, pf) -> np.ndarray:
    """The machines' and their controls' initial states from the power flow ``pf``: the machine family's slots,
    then the exciters', PSSs' and governors' (the families' order, :func:`.layout.family_table`); sets the
    references that hold them there (exciter V_ref, field voltage, mechanical torque, governor P_ref) and
    refills the derived columns. ``InitError`` names a machine whose control output is outside its limits."""
    ng = len(ms.rows)
    mtype, etype, gtype, mp, ep, gp, machine_bus = ms.mtype, ms.etype, ms.gtype, ms.mp, ms.ep, ms.gp, ms.machine_bus
    x0 = np.zeros(ng * NS_MACH)
    x_exc, x_pss, x_gov = [], [], []
    for k, (mid, _mt, _r) in enumerate(ms.rows):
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
        if etype[k] != ET_NONE:
            x_exc.append(exciters.exciter_steady_state(etype[k], ep[k], vf0, abs(v), where))
        if ms.ptype[k] == PT_LEADLAG:
            x_pss.append(np.zeros(NS_PSS))
        mp[k, MP_VF0] = vf0
        mp[k, MP_TM0] = tm0
        if gtype[k] == GT_TGOV1:
            x_gov.append(governors.governor_steady_state(gp[k], tm0, where))
    derive_parameters(mtype, etype, ms.ptype, gtype, mp, ep, ms.pp, gp)
    return np.concatenate([x0, *x_exc, *x_pss, *x_gov])


def machine_state_names(ms: MachineSet) -> tuple[list[str], np.ndarray]:
    """Names of the machines' and their controls' states (``<state>_G<id>``, in :func:`machine_steady_state`'s
    order) and which of them their models use."""
    mtype = ms.mtype
    names, mask = [], []
    slot_names = ("delta", "omega", "e1q", "e1d", "e2d", "e2q")
    for k, (mid, _mt, _r) in enumerate(ms.rows):
        names += [f"{n}_G{mid}" for n in slot_names]
        used = np.ones(NS_MACH, bool)
        if mtype[k] == MT_GENCLS:
            used[S_E1Q:] = False  # constant EMF, no sub-transient circuits
        mask.append(used)
    per_family = [[], [], []]
    for k, (mid, _mt, _r) in enumerate(ms.rows):
        if ms.etype[k] != ET_NONE:
            per_family[0].append(exciters.exciter_state_names(ms.etype[k], ms.ep[k], mid))
        if ms.ptype[k] == PT_LEADLAG:
            per_family[1].append(pss_family.pss_state_names(mid))
        if ms.gtype[k] == GT_TGOV1:
            per_family[2].append(governors.governor_state_names(mid))
    for fam in per_family:
        for n, m in fam:
            names += n
            mask.append(m)
    return names, np.concatenate(mask) if mask else np.zeros(0, bool)
