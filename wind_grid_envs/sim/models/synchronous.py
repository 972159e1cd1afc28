"""Synchronous machines and their controls on the Python side: parameter assembly from the case tables
(``genrou``/``gencls`` here; the controls' tables are declared by their families, :mod:`.exciters`, :mod:`.pss`,
:mod:`.governors`, and an ``ieeest`` row marks its machine's PSS code, the IEEEST itself a family of its own,
:mod:`.ieeest`) into the machine-indexed arrays, the steady-state initialisation from the power flow, and the
state names. The compiled machine equations are in :mod:`.machines`. This module runs every control family
declared in :data:`CONTROL_FAMILIES` the same way, from its :class:`.family.MachineControl`: its rows, its one
device per machine, its derived columns, steady state and state names.

Machine and control data are converted from their own base to the system base as PSS/E and ANDES do:
impedances by (V_n^2 / S_n) / (V_b^2 / S_b), powers and inertia (M = 2H) by S_n / S_b, droop R by S_b / S_n.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import exciters, governors, ieeest, machines, pss
from .blocks import quad_saturation, reciprocal
from .family import REF_GENERATOR, ArraySpec, Family, TableSpec
from .layout import (
    MP_D,
    MP_GD1,
    MP_GD2,
    MP_GQ1,
    MP_GQ2,
    MP_GQD,
    MP_IM,
    MP_ITD10,
    MP_ITD20,
    MP_ITQ10,
    MP_ITQ20,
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
    NMP,
    NS_MACH,
    S_DELTA,
    S_E1D,
    S_E1Q,
    S_E2D,
    S_E2Q,
    S_OMEGA,
)
from .schema import FLOAT, INT, REQUIRED, CaseError, InitError

if TYPE_CHECKING:
    from ..case import Case

__all__ = ["CONTROL_FAMILIES", "FAMILY", "InitError", "MachineSet", "machine_parameters", "quad_saturation"]

#: the machines' control families, in state order (each one device per machine that has one)
CONTROL_FAMILIES: tuple[Family, ...] = (exciters.FAMILY, pss.FAMILY, governors.FAMILY)


def control_widths(codes: dict[str, np.ndarray]) -> dict[str, int]:
    """Each control family's width in a system whose machines have the model ``codes`` (attribute -> codes): the
    widest model there (:attr:`.family.MachineControl.model_width`), else the family's own."""
    out = {}
    for fam in CONTROL_FAMILIES:
        c = fam.control
        if c.model_width is None:
            out[fam.name] = fam.width
        else:
            used = [c.model_width[int(k)] for k in codes[c.codes] if c.has_device(int(k))]
            out[fam.name] = max(used, default=fam.width)
    return out


#: the families whose tables only mark a control code of their machine (IEEEST: the PSS code)
_MARKING_FAMILIES: tuple[Family, ...] = (ieeest.FAMILY,)

_GEN = {"gen": REF_GENERATOR}
#: [genrou] (PSS/E GENROU, on the machine's base: sn_mva, vn_kv; M = 2H in s, reactances in pu, time constants s)
GENROU_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "gen": (INT, REQUIRED, "any"),
    "sn_mva": (FLOAT, REQUIRED, "pos"),
    "vn_kv": (FLOAT, REQUIRED, "pos"),
    "M": (FLOAT, REQUIRED, "pos"),
    "D": (FLOAT, 0.0, "nonneg"),
    "ra": (FLOAT, 0.0, "nonneg"),
    "xl": (FLOAT, REQUIRED, "nonneg"),
    "xd": (FLOAT, REQUIRED, "pos"),
    "xq": (FLOAT, REQUIRED, "pos"),
    "xd1": (FLOAT, REQUIRED, "pos"),
    "xq1": (FLOAT, REQUIRED, "pos"),
    "xd2": (FLOAT, REQUIRED, "pos"),
    "xq2": (FLOAT, REQUIRED, "pos"),
    "Td10": (FLOAT, REQUIRED, "pos"),
    "Td20": (FLOAT, REQUIRED, "pos"),
    "Tq10": (FLOAT, REQUIRED, "pos"),
    "Tq20": (FLOAT, REQUIRED, "pos"),
    "S10": (FLOAT, 0.0, "nonneg"),
    "S12": (FLOAT, 0.0, "nonneg"),
}
#: [gencls] (the classical model: constant EMF behind x'd)
GENCLS_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "gen": (INT, REQUIRED, "any"),
    "sn_mva": (FLOAT, REQUIRED, "pos"),
    "vn_kv": (FLOAT, REQUIRED, "pos"),
    "M": (FLOAT, REQUIRED, "pos"),
    "D": (FLOAT, 0.0, "nonneg"),
    "ra": (FLOAT, 0.0, "nonneg"),
    "xd1": (FLOAT, REQUIRED, "pos"),
}


def _check_machines(case) -> None:
    """Machine ids are unique across [genrou] and [gencls], and a generator has at most one machine."""
    ids, gens = [], []
    for t in ("genrou", "gencls"):
        if case.has(t):
            ids += case[t]["id"].tolist()
            gens += case[t]["gen"].tolist()
    if len(set(ids)) != len(ids):
        raise CaseError(f"case {case.name!r}: tables [genrou]/[gencls]: duplicate machine id")
    if len(set(gens)) != len(gens):
        raise CaseError(f"case {case.name!r}: tables [genrou]/[gencls]: two machines on one generator")


#: the machine family's declaration (:mod:`.family`)
FAMILY = Family(
    "machine",
    NS_MACH,
    tables={"genrou": TableSpec(GENROU_SCHEMA, _GEN, MT_GENROU), "gencls": TableSpec(GENCLS_SCHEMA, _GEN, MT_GENCLS)},
    check=_check_machines,
    arrays=(
        ArraySpec("mtype", "i", "shared", 1, "each machine's model code (layout.MT_*)"),
        ArraySpec("gen_a", "i", "shared", 1, "each machine's active-bus position"),
        ArraySpec(
            "mctl",
            "i",
            "shared",
            2,
            "each machine's device in the exciter, PSS and governor families (ng, 3; layout.MC_*, -1 none)",
            columns=3,
        ),  # fmt: skip
        ArraySpec("machine_params", "f", "system", 2, "machine parameters (ng, layout.NMP), system base", columns=NMP),
        ArraySpec(
            "gen_on",
            "f",
            "network",
            2,
            "per network, each machine 1.0 connected, 0.0 tripped (n_topology, ng)",
            in_system=False,
        ),  # fmt: skip
    ),
)


def derive_parameters(ms: MachineSet) -> None:
    """Fill the derived parameter columns of the machines (Norton admittance, reciprocals) and of every control
    family (its ``derive``) in place. Arrays may carry a leading batch axis. Call again after changing any base
    parameter."""
    derive_machine_parameters(ms.mtype, ms.machine_params)
    for fam in CONTROL_FAMILIES:
        c = fam.control
        c.derive(getattr(ms, c.codes), getattr(ms, c.params))


def derive_machine_parameters(mtype: np.ndarray, mp: np.ndarray) -> None:
    """The machines' derived columns: Norton admittance 1/(ra + j x''d) (GENROU; x'd for GENCLS), the reciprocals
    of the time constants and of M; any leading axes."""
    is_rou = mtype == MT_GENROU
    y = 1.0 / (mp[..., MP_RA] + 1j * np.where(is_rou, mp[..., MP_XD2], mp[..., MP_XD1]))
    mp[..., MP_YRE], mp[..., MP_YIM] = y.real, y.imag
    for src, dst in ((MP_TD10, MP_ITD10), (MP_TD20, MP_ITD20), (MP_TQ10, MP_ITQ10), (MP_TQ20, MP_ITQ20), (MP_M, MP_IM)):
        mp[..., dst] = reciprocal(mp[..., src])


@dataclass
class MachineSet:
    """The synchronous machines of a case in engine order (by id), with their model codes and packed parameters
    (system base) and their buses (positions)."""

    rows: list  # (id, machine model code, case row), by id
    mtype: np.ndarray
    etype: np.ndarray
    ptype: np.ndarray
    gtype: np.ndarray
    machine_params: np.ndarray
    exciter_params: np.ndarray
    pss_params: np.ndarray
    governor_params: np.ndarray
    machine_bus: np.ndarray

    @property
    def ids(self) -> list[int]:
        return [r[0] for r in self.rows]

    @property
    def control_widths(self) -> dict[str, int]:
        """Each control family's width among these machines (:func:`control_widths`)."""
        return control_widths({fam.control.codes: getattr(self, fam.control.codes) for fam in CONTROL_FAMILIES})

    @property
    def mctl(self) -> np.ndarray:
        """The control map (ng, n_control) int64 (:data:`.layout.MC_EXC` ...): each machine's device index in each
        control family (devices numbered in machine order), -1 for none."""
        has = np.zeros((len(self.rows), len(CONTROL_FAMILIES)), bool)
        for fam in CONTROL_FAMILIES:
            c = fam.control
            has[:, c.column] = [c.has_device(int(code)) for code in getattr(self, c.codes)]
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
    # each control family's rows by machine (the case loader checked the references and one device per machine)
    control_rows = [[(t, spec, _table_rows(case, t)) for t, spec in fam.tables.items()] for fam in CONTROL_FAMILIES]
    marks = [(spec.marks, _table_rows(case, t)) for fam in _MARKING_FAMILIES for t, spec in fam.tables.items()]
    mtype = np.zeros(ng, np.int64)
    mp = np.zeros((ng, NMP))
    codes = {fam.control.codes: np.zeros(ng, np.int64) for fam in CONTROL_FAMILIES}
    params = {fam.control.params: np.zeros((ng, fam.control.n_params)) for fam in CONTROL_FAMILIES}
    machine_bus = np.zeros(ng, np.int64)
    wb = 2 * math.pi * case.freq_hz
    xl_above = []
    ctx = {"index": {r[0]: k for k, r in enumerate(rows)}, "sn_mva": {r[0]: float(r[2]["sn_mva"]) for r in rows},
           "base_mva": base}  # fmt: skip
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
            # x'q = xq (no q-axis transient flux change, published so in the WECC 179-bus GENROU data) is allowed:
            # the equations hold with it, as ANDES and PSS/E accept it
            if not r["xq2"] < r["xq1"] <= r["xq"] or not r["xl"] < r["xq1"]:
                raise CaseError(f"{where}: needs xq2 < xq1 <= xq and xl < xq1, got xl {r['xl']}, xq2 {r['xq2']}, "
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
        for fam, tables in zip(CONTROL_FAMILIES, control_rows, strict=True):
            c = fam.control
            for _t, spec, by_machine in tables:
                if mid in by_machine:
                    codes[c.codes][k] = spec.code
                    spec.assemble(by_machine[mid], k, ps, codes[c.codes], params[c.params], ctx)
        for (attr, code), by_machine in marks:
            if mid in by_machine:
                codes[attr][k] = code

    if xl_above and case.name not in _XL_WARNED:  # once per case and process (a random env builds many)
        _XL_WARNED.add(case.name)
        warnings.warn(f"case {case.name!r}: genrou {', '.join(map(str, xl_above))}: xl is not below xd2 (kept, as "
                      "ANDES and PSS/E do: the equations hold)", stacklevel=3)  # fmt: skip
    ms = MachineSet(
        rows,
        mtype,
        codes["etype"],
        codes["ptype"],
        codes["gtype"],
        mp,
        params["exciter_params"],
        params["pss_params"],
        params["governor_params"],
        machine_bus,
    )
    derive_parameters(ms)

    # each generator has one machine (a WECC plant's generator has its converter instead)
    plant_gens = {int(g) for g in case["regca1"]["gen"]} if case.has("regca1") else set()
    of_gen: dict[int, int] = {}
    for mid, _mt, r in rows:
        g = int(r["gen"])
        if g in of_gen:
            raise CaseError(f"case {case.name!r}: generator {g} has two machines, {of_gen[g]} and {mid}")
        of_gen[g] = mid
    for i in range(len(gen)):
        if int(gen["id"][i]) not in of_gen and int(gen["id"][i]) not in plant_gens:
            raise CaseError(f"case {case.name!r}: generator {int(gen['id'][i])} has no dynamic machine")
    return ms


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
    mtype, mp, machine_bus = ms.mtype, ms.machine_params, ms.machine_bus
    x0 = np.zeros(ng * NS_MACH)
    x_ctl: list[list[np.ndarray]] = [[] for _ in CONTROL_FAMILIES]
    ops: list[dict] = []
    for k, (mid, _mt, row) in enumerate(ms.rows):
        o = k * NS_MACH
        v = pf.v[machine_bus[k]]
        s = pf.s_unit[int(row["gen"])]  # several machines may share the bus (powerflow.dispatch)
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
        mp[k, MP_VF0] = vf0
        mp[k, MP_TM0] = tm0
        ops.append({"vf0": vf0, "tm0": tm0, "vt": abs(v), "v": complex(v), "i": complex(np.conj(s / v)),
                    "where": where, "ps": float(row["sn_mva"]) / case.base_mva})  # fmt: skip
    tm0_of = mp[:, MP_TM0].copy()  # every machine's, for a control driving two machines (IEEEG1)
    for k, op in enumerate(ops):
        for fam, xs in zip(CONTROL_FAMILIES, x_ctl, strict=True):
            c = fam.control
            code = int(getattr(ms, c.codes)[k])
            if c.has_device(code):
                xs.append(c.steady_state(code, getattr(ms, c.params)[k], op | {"tm0_of": tm0_of}, op["where"]))
    derive_parameters(ms)
    w = ms.control_widths
    return np.concatenate([x0, *(x[: w[fam.name]] for fam, xs in zip(CONTROL_FAMILIES, x_ctl, strict=True)
                                 for x in xs)])  # fmt: skip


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
    widths = ms.control_widths
    per_family: list[list] = [[] for _ in CONTROL_FAMILIES]
    for k, (mid, _mt, _r) in enumerate(ms.rows):
        for fam, named in zip(CONTROL_FAMILIES, per_family, strict=True):
            c = fam.control
            code = int(getattr(ms, c.codes)[k])
            if c.has_device(code):
                n, m = c.state_names(code, getattr(ms, c.params)[k], mid)
                named.append((n[: widths[fam.name]], m[: widths[fam.name]]))
    for fam in per_family:
        for n, m in fam:
            names += n
            mask.append(m)
    return names, np.concatenate(mask) if mask else np.zeros(0, bool)
