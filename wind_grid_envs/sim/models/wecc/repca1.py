"""REPCA1 (REPC_A): the plant controller.

Source: WECC REMTF, "WECC Second Generation Wind Turbine Models" (2014), the REPC_A block diagram; PSS/E 34 Model
Library, REPCA1. Drawn blocks: the regulated quantity (the voltage with line-drop compensation
|V - (Rc + jXc) I_branch| or Q-droop V + Kc Q_branch, VCFlag; or the branch Q, RefFlag = 0) filtered by Tfltr,
the deadband dbd1/dbd2 and error limits emax/emin, the Q/V PI (Kp, Ki, limits Qmax/Qmin) and its lead-lag
(Tft, Tfv) into REECA1's Q reference; the P/f path (branch P filter Tp, frequency deadband fdbd1/fdbd2 with droops
Ddn/Dup, error limits femax/femin, PI Kpg/Kig within Pmax/Pmin, output lag Tg, Fflag) into the P reference.
ANDES's reading: the PIs' anti-windup is back-calculation with tracking gain 2 (``KS_TRACK``); below Vfrz the
PI's input is held at its last value (``eHld``) instead of the integrator being frozen; the branch current is
(V_from - V_to)/(r + jx) of the branch's series impedance (no charging, no tap), and blank Rc/Xc take it.
"""

from __future__ import annotations

from ...jit import njit
from .indices import (
    KS_TRACK,
    WM_EHLD,
    WP_DDN,
    WP_DUP,
    WP_EMAX,
    WP_EMIN,
    WP_FDBD1,
    WP_FDBD2,
    WP_FEMAX,
    WP_FEMIN,
    WP_FFLAG,
    WP_FREEZE,
    WP_KC,
    WP_KI,
    WP_KIG,
    WP_KP,
    WP_KPG,
    WP_LINE_R,
    WP_LINE_X,
    WP_PDBD1,
    WP_PDBD2,
    WP_PLFLAG,
    WP_PLINE0,
    WP_PMAX_PC,
    WP_PMIN_PC,
    WP_QLINE0,
    WP_QMAX_PC,
    WP_QMIN_PC,
    WP_RC,
    WP_REFFLAG,
    WP_SRATIO,
    WP_TFLTR_PC,
    WP_TFT,
    WP_TFV,
    WP_TG_PC,
    WP_TP_PC,
    WP_VCFLAG,
    WP_VFRZ,
    WP_VREF_PC,
    WP_XC,
    WS_PLL,
    WS_PPF,
    WS_PPI,
    WS_PPO,
    WS_PQF,
    WS_PQI,
    WS_PVF,
)
from .limits import clip, deadband, hard_limit

COLUMNS = {"VCFlag": WP_VCFLAG, "RefFlag": WP_REFFLAG, "Fflag": WP_FFLAG, "PLflag": WP_PLFLAG,
           "Tfltr": WP_TFLTR_PC, "Kp": WP_KP, "Ki": WP_KI, "Tft": WP_TFT, "Tfv": WP_TFV, "Vfrz": WP_VFRZ,
           "Rc": WP_RC, "Xc": WP_XC, "Kc": WP_KC, "emax": WP_EMAX, "emin": WP_EMIN, "dbd1": WP_PDBD1,
           "dbd2": WP_PDBD2, "Qmax": WP_QMAX_PC, "Qmin": WP_QMIN_PC, "Kpg": WP_KPG, "Kig": WP_KIG,
           "Tp": WP_TP_PC, "fdbd1": WP_FDBD1, "fdbd2": WP_FDBD2, "femax": WP_FEMAX, "femin": WP_FEMIN,
           "Pmax": WP_PMAX_PC, "Pmin": WP_PMIN_PC, "Tg": WP_TG_PC, "Ddn": WP_DDN, "Dup": WP_DUP}  # fmt: skip


@njit
def plant_inputs(va, wecc_a, j, p):
    """The network quantities plant ``j`` measures, from the active-bus voltages ``va``: terminal voltage
    magnitude, REPCA1's compensated voltage |V_t - (R_c + j X_c) I_line| and the measured branch's P and Q at its
    from end (plant base), with I_line = (V_from - V_to)/(r + j x) of the branch's series impedance (ANDES's
    REPCA1 reading: no charging, no tap)."""
    vt = va[wecc_a[j, 0]]
    v1 = va[wecc_a[j, 1]]
    i_line = (v1 - va[wecc_a[j, 2]]) / complex(p[WP_LINE_R], p[WP_LINE_X])
    s_line = v1 * i_line.conjugate() / p[WP_SRATIO]
    vcomp = abs(vt - complex(p[WP_RC], p[WP_XC]) * i_line)
    return abs(vt), vcomp, s_line.real, s_line.imag


@njit
def repca1_outputs(x, o, p, vm, tol):
    """(enf, zf, PI back-calculation term, Qext, Pext): the limited error, the freeze flag (V < Vfrz), the Q/V
    PI's ys - y, the Q reference added to REECA1's and the P reference added to its P order (Fflag)."""
    if p[WP_REFFLAG] > 0.0:
        refsel = p[WP_VREF_PC] - x[o + WS_PVF]
    else:
        refsel = p[WP_QLINE0] - x[o + WS_PQF]
    enf = hard_limit(deadband(refsel, p[WP_PDBD1], p[WP_PDBD2]), p[WP_EMIN], p[WP_EMAX], tol)
    zf = 1.0 if (vm < p[WP_VFRZ] and p[WP_FREEZE] > 0.0) else 0.0
    ehld = x[o + WM_EHLD] if zf > 0.0 else enf
    pq_ys = p[WP_KP] * ehld + x[o + WS_PQI]
    pq_y = hard_limit(pq_ys, p[WP_QMIN_PC], p[WP_QMAX_PC], tol)
    if p[WP_TFV] > 0.0:
        qext = (p[WP_TFT] / p[WP_TFV]) * (pq_y - x[o + WS_PLL]) + x[o + WS_PLL]
    else:
        qext = pq_y
    pext = p[WP_FFLAG] * x[o + WS_PPO]
    return enf, zf, pq_ys - pq_y, qext, pext


@njit
def repca1_derivs(x, o, p, vm, vcomp, qline, pline, f_pu, enf, zf, pq_track, tol, dx):
    """The filters, the Q/V PI (its input held below Vfrz), the lead-lag, and the P/f path."""
    if p[WP_VCFLAG] > 0.0:
        vreg = vcomp
    else:
        vreg = qline * p[WP_KC] + vm
    dx[o + WS_PVF] = (vreg - x[o + WS_PVF]) / p[WP_TFLTR_PC]
    dx[o + WS_PQF] = (qline - x[o + WS_PQF]) / p[WP_TFLTR_PC]
    ehld = x[o + WM_EHLD] if zf > 0.0 else enf
    dx[o + WS_PQI] = p[WP_KI] * (ehld - KS_TRACK * pq_track)
    pq_y = hard_limit(p[WP_KP] * ehld + x[o + WS_PQI], p[WP_QMIN_PC], p[WP_QMAX_PC], tol)
    dx[o + WS_PLL] = (pq_y - x[o + WS_PLL]) / p[WP_TFV] if p[WP_TFV] > 0.0 else 0.0
    dx[o + WS_PPF] = (pline - x[o + WS_PPF]) / p[WP_TP_PC]
    fdbd = deadband(1.0 - f_pu, p[WP_FDBD1], p[WP_FDBD2])
    droop = p[WP_DDN] if fdbd < 0.0 else p[WP_DUP]
    perr = fdbd * droop + p[WP_PLFLAG] * (p[WP_PLINE0] - x[o + WS_PPF])
    perr = clip(perr, p[WP_FEMIN], p[WP_FEMAX])
    pp_ys = p[WP_KPG] * perr + x[o + WS_PPI]
    pp_y = hard_limit(pp_ys, p[WP_PMIN_PC], p[WP_PMAX_PC], tol)
    dx[o + WS_PPI] = p[WP_KIG] * (perr - KS_TRACK * (pp_ys - pp_y))
    dx[o + WS_PPO] = (pp_y - x[o + WS_PPO]) / p[WP_TG_PC]


@njit
def repca1_update(x, o, zf, enf):
    """The error held below Vfrz (eHld): tracked while V >= Vfrz."""
    if zf == 0.0:
        x[o + WM_EHLD] = enf
