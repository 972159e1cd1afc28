"""The WECC type-3 chain as one device of the engine's device table: the seven blocks' equations in evaluation order,
the discrete memory's update, the signals, and the Python side (parameters, case tables, steady state).

The blocks (one module each): :mod:`.regca1`, :mod:`.reeca1`, :mod:`.repca1`, :mod:`.wtdta1`, :mod:`.wtara1`,
:mod:`.wtpta1`, :mod:`.wttqa1`; the layout in :mod:`.indices`. One evaluation: REGCA1's output currents at the
terminal voltage, REPCA1's outputs, REECA1's current commands, WTTQA1's torque (Pref = T_e w_g), WTARA1's
mechanical power, then every block's derivatives.
"""

from __future__ import annotations

import math

import numpy as np

from ...jit import njit
from ..schema import FLOAT, INT, REQUIRED, STR
from . import reeca1, regca1, repca1, wtara1, wtdta1, wtpta1, wttqa1
from .indices import (
    NS_WECC,
    NWP,
    NWS,
    WM_DIP,
    WM_EHLD,
    WM_HLD,
    WM_HLD2,
    WM_IPMAXH,
    WP_DAMP,
    WP_DSHAFT,
    WP_FREEZE,
    WP_H2G,
    WP_H2T,
    WP_IMAX,
    WP_IP_OFFSET,
    WP_KC,
    WP_KHV,
    WP_KINK_TOL,
    WP_KSHAFT,
    WP_LINE_R,
    WP_LINE_X,
    WP_PE0,
    WP_PLINE0,
    WP_PREF0,
    WP_QFLAG,
    WP_QLINE0,
    WP_QREF0,
    WP_RC,
    WP_SRATIO,
    WP_TEMAX,
    WP_THETA0,
    WP_THMAX,
    WP_THMIN,
    WP_VCFLAG,
    WP_VFLAG,
    WP_VOLIM,
    WP_VREF1,
    WP_VREF_PC,
    WP_W0,
    WP_WREF0,
    WP_XC,
    WS_EPF,
    WS_EPIV,
    WS_EPRF,
    WS_EQF,
    WS_EVF,
    WS_IP,
    WS_IQ,
    WS_PORD,
    WS_PPF,
    WS_PQF,
    WS_PVF,
    WS_QPF,
    WS_QPI,
    WS_THETA,
    WS_TPIC,
    WS_TPIW,
    WS_TSH,
    WS_VLV,
    WS_WG,
    WS_WREF,
    WS_WT,
)
from .reeca1 import reeca1_clamp, reeca1_commands, reeca1_derivs, reeca1_update
from .regca1 import lvg_gain, regca1_clamp, regca1_currents, regca1_derivs
from .repca1 import plant_inputs, repca1_derivs, repca1_outputs, repca1_update
from .wtara1 import aero_power
from .wtdta1 import wtdta1_derivs
from .wtpta1 import wtpta1_clamp, wtpta1_derivs
from .wttqa1 import torque_command, wttqa1_clamp, wttqa1_derivs


@njit
def wecc_algebra(x, o, p, vm, vcomp, pline, qline, f_pu, out):
    """The chain's algebraic variables at one instant (terminal voltage magnitude ``vm``, REPCA1's inputs
    ``vcomp``, ``pline``, ``qline``, the frequency ``f_pu``); ``out`` receives (Ipout, Iqout, Pe, Qe, Ipcmd,
    Iqcmd, Pref, Pm, dip, Ipmax, enf, Qext, zf, then the PIs' inputs and back-calculation terms), plant base."""
    tol = p[WP_KINK_TOL]
    ipout, iqout = regca1_currents(x, o, p, vm)
    pe = ipout * vm
    qe = iqout * vm
    enf, zf, pq_track, qext, pext = repca1_outputs(x, o, p, vm, tol)
    dip, qcmd, piq_u, piq_track, piv_u, piv_track, iqcmd, ipmax, ipcmd = reeca1_commands(x, o, p, vm, qe, qext, tol)
    pref = torque_command(x, o, p, pe) * x[o + WS_WG] + pext
    pm = aero_power(x, o, p)
    out[0] = ipout
    out[1] = iqout
    out[2] = pe
    out[3] = qe
    out[4] = ipcmd
    out[5] = iqcmd
    out[6] = pref
    out[7] = pm
    out[8] = dip
    out[9] = ipmax
    out[10] = enf
    out[11] = qext
    out[12] = zf
    out[13] = pq_track
    out[14] = qcmd
    out[15] = piq_u
    out[16] = piq_track
    out[17] = piv_u
    out[18] = piv_track


#: signals of :func:`wecc_signal` (the measurement kind ``kernel.M_WECC``), plant base: terminal voltage, P, Q, the
#: converter current's magnitude, the generator speed, the active and reactive current commands
WSIG_V, WSIG_PE, WSIG_QE, WSIG_I, WSIG_WG, WSIG_IPCMD, WSIG_IQCMD = range(7)


@njit
def wecc_signal(x, o, p, va, wecc_a, j, sig, alg):
    """Signal ``sig`` (WSIG_*) of plant ``j`` at state ``x`` and active-bus voltages ``va``; ``alg`` is scratch."""
    vm, vcomp, pline, qline = plant_inputs(va, wecc_a, j, p)
    if sig == WSIG_V:
        return vm
    if sig == WSIG_WG:
        return x[o + WS_WG]
    wecc_algebra(x, o, p, vm, vcomp, pline, qline, 1.0, alg)
    if sig == WSIG_PE:
        return alg[2]
    if sig == WSIG_QE:
        return alg[3]
    if sig == WSIG_I:
        return math.hypot(alg[0], alg[1])
    if sig == WSIG_IPCMD:
        return alg[4]
    return alg[5]


@njit
def wecc_eval(x, o, p, vm, vcomp, pline, qline, f_pu, dx, alg):
    """Derivatives of the chain's continuous states (``dx[o:o + NWS]``); the memory slots get 0."""
    wecc_algebra(x, o, p, vm, vcomp, pline, qline, f_pu, alg)
    tol = p[WP_KINK_TOL]
    pe = alg[2]
    regca1_derivs(x, o, p, vm, alg[4], alg[5], dx)
    reeca1_derivs(x, o, p, vm, pe, alg[6], alg[8], alg[14], alg[15], alg[16], alg[17], alg[18], dx)
    repca1_derivs(x, o, p, vm, vcomp, qline, pline, f_pu, alg[10], alg[12], alg[13], tol, dx)
    wtdta1_derivs(x, o, p, alg[7], pe, dx)
    wtpta1_derivs(x, o, p, alg[6], tol, dx)
    wttqa1_derivs(x, o, p, pe, dx)
    for k in range(NWS, NS_WECC):
        dx[o + k] = 0.0


@njit
def wecc_clamp(x, o, p):
    """Hold the non-windup states inside their limits after a step (the limits of :func:`wecc_eval`)."""
    regca1_clamp(x, o, p)
    reeca1_clamp(x, o, p)
    wtpta1_clamp(x, o, p)
    wttqa1_clamp(x, o, p)


@njit
def wecc_update(x, o, p, dt, alg):
    """Discrete memory after an accepted step of ``dt`` s (``alg`` from :func:`wecc_algebra` at its end): REECA1's
    hold timers and held Ipmax (:func:`.reeca1.reeca1_update`), REPCA1's held error (:func:`.repca1.repca1_update`).
    """
    reeca1_update(x, o, p, dt, alg[8], alg[9])
    repca1_update(x, o, alg[12], alg[10])


# --- parameters and steady state ---------------------------------------------------------------------------------
#: each model's case-table columns (PSS/E / ANDES names) -> parameter columns, from the block modules
PARAM_COLUMNS = {"REGCA1": regca1.COLUMNS, "REECA1": reeca1.COLUMNS, "REPCA1": repca1.COLUMNS,
                 "WTARA1": wtara1.COLUMNS, "WTPTA1": wtpta1.COLUMNS, "WTTQA1": wttqa1.COLUMNS}  # fmt: skip

#: defaults of columns a table may leave out (the PSS/E defaults, as ANDES documents them)
PARAM_DEFAULTS = {("REGCA1", "Lvplsw"): 1.0, ("REPCA1", "PLflag"): 1.0}


#: a column's check in the case tables: time constants > 0, flags 0/1, everything else any finite number
_POS = {"Tg", "Tfltr", "Trv", "Tp", "Tiq", "Tpord", "Twref", "H", "Imax"}
_BOOL = {"Lvplsw", "PFFLAG", "VFLAG", "QFLAG", "PFLAG", "PQFLAG", "VCFlag", "RefFlag", "Fflag", "PLflag", "Tflag"}
#: the plant's link column in each table after the converter's (ANDES's names: which device a row belongs to)
LINKS = {"reeca1": "reg", "repca1": "ree", "wtdta1": "ree", "wtara1": "rego", "wtpta1": "rea", "wttqa1": "rep"}
#: PARAM_COLUMNS's model of each case table
TABLE_MODEL = {"regca1": "REGCA1", "reeca1": "REECA1", "repca1": "REPCA1", "wtara1": "WTARA1", "wtpta1": "WTPTA1",
               "wttqa1": "WTTQA1"}  # fmt: skip
#: WTDTA1 as ANDES 2.0 reads it (total inertia, turbine fraction, first torsional frequency)
WTDTA1_COLUMNS = wtdta1.COLUMNS


def _schema(model: str, extra: dict) -> dict:
    out = {"id": (INT, REQUIRED, "any")} | extra
    for col in PARAM_COLUMNS[model]:
        check = "pos" if col in _POS else ("bool" if col in _BOOL else "any")
        out[col] = (FLOAT, PARAM_DEFAULTS.get((model, col), REQUIRED), check)
    return out


#: the case file's WECC tables, one row per device (PSS/E / ANDES column names; values on the plant base)
TABLE_SCHEMAS = {
    "regca1": _schema("REGCA1", {"bus": (INT, REQUIRED, "any"), "gen": (INT, REQUIRED, "any"),
                                 "sn_mva": (FLOAT, REQUIRED, "pos")}),
    "reeca1": _schema("REECA1", {"reg": (INT, REQUIRED, "any")}),
    "repca1": _schema("REPCA1", {"ree": (INT, REQUIRED, "any"), "line": (STR, REQUIRED, "any"),
                                 "line_drop_from_branch": (FLOAT, 0.0, "bool")}),
    "wtdta1": {"id": (INT, REQUIRED, "any"), "ree": (INT, REQUIRED, "any"), "H": (FLOAT, REQUIRED, "pos"),
               "Htfrac": (FLOAT, REQUIRED, "frac"), "Freq1": (FLOAT, REQUIRED, "pos"),
               "Dshaft": (FLOAT, REQUIRED, "nonneg"), "DAMP": (FLOAT, REQUIRED, "nonneg"),
               "w0": (FLOAT, REQUIRED, "pos")},
    "wtara1": _schema("WTARA1", {"rego": (INT, REQUIRED, "any")}),
    "wtpta1": _schema("WTPTA1", {"rea": (INT, REQUIRED, "any")}),
    "wttqa1": _schema("WTTQA1", {"rep": (INT, REQUIRED, "any")}),
}  # fmt: skip
TABLE_SCHEMAS["repca1"]["Rc"] = (FLOAT, 0.0, "any")
TABLE_SCHEMAS["repca1"]["Xc"] = (FLOAT, 0.0, "any")


def wecc_parameters(
    tables: dict[str, dict[str, float]], drive_train: dict[str, float], where: str = "wecc"
) -> np.ndarray:
    """Parameter row of one chain from its seven tables (``tables[model][column]``, plant base) and the drive
    train's (H, Htfrac, Freq1, Dshaft, DAMP, w0: WTDTA1 as ANDES reads it). The network interface (plant base
    ratio, the measured branch, REPCA1's line-drop impedance when taken from the branch) is
    :func:`chain_parameters`'."""
    p = np.zeros(NWP)
    for model, cols in PARAM_COLUMNS.items():
        row = tables.get(model)
        if row is None:
            raise ValueError(f"{where}: the chain has no {model} table")
        for col, k in cols.items():
            val = row.get(col, PARAM_DEFAULTS.get((model, col)))
            if val is None:
                raise ValueError(f"{where}: {model} has no column {col!r}")
            p[k] = float(val)
    p[WP_H2T], p[WP_H2G], p[WP_KSHAFT], p[WP_DSHAFT], p[WP_DAMP], p[WP_W0] = wtdta1.drive_train_parameters(drive_train)
    p[WP_FREEZE] = 1.0
    bad = [i for i in range(NWP) if not np.isfinite(p[i])]
    if bad:
        raise ValueError(f"{where}: non-finite parameter at columns {bad}")
    return p


def wecc_steady_state(
    p: np.ndarray, s0: complex, vt: complex, i_line: complex, v_line1: complex, where: str = "wecc"
) -> np.ndarray:
    """Initial state of the chain at injection ``s0`` = P + jQ (plant base) and terminal voltage ``vt``;
    ``i_line`` is the measured branch's current leaving ``v_line1`` (its from-bus voltage), system pu. Sets the
    operating point columns of ``p`` (Pe0, Qref0, Pref0, the plant's Vref and line set-points, wref0) and, as
    ANDES does, raises Temax to the initial torque command when that exceeds it."""
    vm = abs(vt)
    p0, q0 = s0.real, s0.imag
    lvg = float(lvg_gain(vm, p))
    if lvg <= 0.0:
        raise ValueError(f"{where}: terminal voltage {vm:.3f} pu is below Lvpnt0: no active current at init")
    if p[WP_KHV] * (vm - p[WP_VOLIM]) > 0.0:
        raise ValueError(f"{where}: terminal voltage {vm:.3f} pu is above Volim = {p[WP_VOLIM]}")
    x = np.zeros(NS_WECC)
    x[WS_IP] = p0 / vm / lvg
    # ANDES's reading when the initial voltage is on LVG's ramp: REGCA1's command is REECA1's plus the constant
    # Ipcmd0 / LVG0 - Ipcmd0, so that the converter starts in equilibrium (Ipout = Ipcmd0)
    p[WP_IP_OFFSET] = p0 / vm / lvg - p0 / vm
    x[WS_IQ] = q0 / vm
    x[WS_VLV] = vm
    x[WS_EVF] = vm
    x[WS_EPF] = p0
    p[WP_PE0] = p0
    p[WP_PREF0] = p0
    if p[WP_QFLAG] > 0.0:
        p[WP_QREF0] = p[WP_VREF1] - vm if p[WP_VFLAG] == 0.0 else q0
        x[WS_EPIV] = q0 / vm
    else:
        p[WP_QREF0] = q0
    x[WS_EQF] = (p[WP_QREF0]) / vm
    x[WS_EPRF] = p0
    x[WS_PORD] = p0
    s_line = v_line1 * np.conj(i_line) / p[WP_SRATIO]  # plant base, as plant_inputs measures it
    vcomp = abs(vt - complex(p[WP_RC], p[WP_XC]) * i_line)
    p[WP_QLINE0] = s_line.imag
    p[WP_PLINE0] = s_line.real
    x[WS_PVF] = vcomp if p[WP_VCFLAG] > 0.0 else s_line.imag * p[WP_KC] + vm
    p[WP_VREF_PC] = x[WS_PVF]
    x[WS_PQF] = s_line.imag
    x[WS_PPF] = s_line.real
    w0 = wttqa1.speed_curve(p, p0)
    x[WS_WT] = w0
    x[WS_WG] = w0
    x[WS_TSH] = p0 / w0
    p[WP_WREF0] = w0
    x[WS_QPF] = p0
    x[WS_WREF] = w0
    x[WS_QPI] = p0 / w0
    if x[WS_QPI] > p[WP_TEMAX]:
        p[WP_TEMAX] = x[WS_QPI]
    if p[WP_THETA0] != 0.0:
        raise ValueError(f"{where}: WTARA1 theta0 != 0 is not supported (ANDES mixes its units)")
    th0 = min(max(0.0, p[WP_THMIN]), p[WP_THMAX])
    x[WS_TPIC] = 0.0
    x[WS_TPIW] = 0.0
    x[WS_THETA] = th0
    x[WM_DIP] = 0.0
    x[WM_HLD] = 0.0
    x[WM_HLD2] = 0.0
    iq = x[WS_EQF]
    x[WM_IPMAXH] = np.sqrt(max(p[WP_IMAX] ** 2 - iq * iq, 0.0))
    x[WM_EHLD] = 0.0
    return x


def plant_tables(case) -> list[dict[str, dict]]:
    """The case's WECC plants: per REGCA1 row, its chain's rows ``{table: row dict}`` (the seven tables), found
    through the link columns (:data:`LINKS`). A chain with a missing or doubled member raises ``CaseError``."""
    from ..schema import CaseError

    if not case.has("regca1"):
        for t in LINKS:
            if case.has(t):
                raise CaseError(f"case {case.name!r}: table [{t}] without a [regca1] table")
        return []
    rows = {t: [case[t].row(i) for i in range(len(case[t]))] if case.has(t) else [] for t in TABLE_SCHEMAS}
    # which table each link column points into
    parent = {"reeca1": "regca1", "repca1": "reeca1", "wtdta1": "reeca1", "wtara1": "wtdta1", "wtpta1": "wtara1",
              "wttqa1": "wtpta1"}  # fmt: skip
    plants = []
    for reg in rows["regca1"]:
        chain = {"regca1": reg}
        for t in ("reeca1", "repca1", "wtdta1", "wtara1", "wtpta1", "wttqa1"):
            up = chain[parent[t]]["id"]
            hits = [r for r in rows[t] if int(r[LINKS[t]]) == int(up)]
            if len(hits) != 1:
                raise CaseError(f"case {case.name!r}: REGCA1 {reg['id']}: {len(hits)} [{t}] rows with "
                                f"{LINKS[t]} = {up} (the chain needs exactly one)")  # fmt: skip
            chain[t] = hits[0]
        plants.append(chain)
    for t in LINKS:
        used = {int(p[t]["id"]) for p in plants}
        for r in rows[t]:
            if int(r["id"]) not in used:
                raise CaseError(f"case {case.name!r}: table [{t}] row {r['id']} belongs to no REGCA1 chain")
    return plants


def chain_parameters(chain: dict[str, dict], base_mva: float, line_z: complex, where: str) -> np.ndarray:
    """One plant's parameter row from its case rows (:func:`plant_tables`); ``line_z``: the REPCA1 branch's
    series impedance, system pu."""
    tables = {TABLE_MODEL[t]: chain[t] for t in TABLE_MODEL}
    if chain["repca1"]["Fflag"]:
        raise ValueError(f"{where}: REPCA1 Fflag = 1 (frequency control) needs a frequency measurement the "
                         "engine does not model yet")  # fmt: skip
    p = wecc_parameters(tables, {c: chain["wtdta1"][c] for c in WTDTA1_COLUMNS}, where)
    if chain["repca1"]["line_drop_from_branch"]:
        p[WP_RC], p[WP_XC] = line_z.real, line_z.imag
    p[WP_SRATIO] = float(chain["regca1"]["sn_mva"]) / base_mva
    p[WP_LINE_R], p[WP_LINE_X] = line_z.real, line_z.imag
    return p


#: WP_KINK_TOL of a linearisation: far above the perturbations' effect (relative 1e-6 steps), far below any
#: signal's range (its effect on the linearisation is of this order)
LINEARISATION_KINK_TOL = 1e-4


def linearisation_parameters(wp: np.ndarray) -> np.ndarray:
    """The plants' parameters for a linearisation at an operating point on a kink, with ANDES's choice of side:
    a value on a hard limit is limited (its limiters' ``equal=True`` flags), and LVG at V = Lvpnt1 is on its flat
    side. The finite differences' perturbations then stay on that side. The values at the operating point are
    unchanged. kundur_wtdta1 starts on both kinks: the torque PI on Temax (raised to the initial command) and the
    terminal voltage on Lvpnt1 = 1.0 pu. Measured (tests/test_wecc.py): this choice gives ANDES's modes to 3
    digits; with the torque PI free the torsional mode is 0.126 Hz at 46.4 % instead of 0.130 Hz at 42.8 %, and
    with LVG on its ramp the torsional mode is unstable (0.137 Hz at -8.9 %): the small-signal picture of this
    case depends on which side of the LVG breakpoint it sits."""
    out = np.array(wp, float)
    out[..., WP_KINK_TOL] = LINEARISATION_KINK_TOL
    return out
