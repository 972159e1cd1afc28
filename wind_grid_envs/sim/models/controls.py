"""Machine controls (compiled): EXDC2, Kundur's thyristor exciter with transient gain reduction, Kundur's PSS and
TGOV1. Time constants enter as their precomputed reciprocals (see synchronous.derive_parameters).

* EXDC2 (IEEE 421.5-1992 DC2A as PSS/E/ANDES implement it, with the field voltage multiplied by speed).
* IEEEX1 (IEEE 421.5-1992 DC1A, the PSS/E IEEEX1 form; ANDES 2.0 ``IEEEX1``): EXDC2's blocks with the field
  voltage vp (no speed factor) and the regulator limits VRMIN <= VR <= VRMAX. (ANDES 2.0 declares VRMAX Vt and
  VRMIN Vt, but its anti-windup lag keeps the limits it was built with: on the 39-bus fault its VR reaches 5.0 =
  VRMAX of G6 at Vt = 0.59. The plain limits are DC1A's and what ANDES computes.) A zero TR drops the sensing
  lag (LS_y = Vt) and a zero TB the lead-lag (its output is its input), as ANDES reads zero time constants.
* ST_TGR: Kundur (1994) Example 12.6 / Fig. 12.13:
  Efd = KA * (1 + s TA)/(1 + s TB) * (Vref - Vt/(1 + s TR) + Vs), clamped to [EFD_MIN, EFD_MAX].
* Kundur PSS: Vs = KSTAB * sTW/(1+sTW) * (1+sT1)/(1+sT2) * (1+sT3)/(1+sT4) * dw, clamped (Kundur Example 12.6).
* TGOV1 (PSS/E): valve lag with anti-windup limits, then lead-lag (T2, T3), with turbine damping Dt."""

from __future__ import annotations

from ..jit import njit
from .layout import (
    EP_ITA,
    EP_ITB,
    EP_ITE,
    EP_ITF1,
    EP_ITR,
    EP_KA,
    EP_KE,
    EP_KF1TF1,
    EP_LLR,
    EP_SATA,
    EP_SATB,
    EP_VREF,
    EP_VRMAX,
    EP_VRMIN,
    ET_EXDC2,
    ET_IEEEX1,
    ET_ST_TGR,
    GP_DT,
    GP_IR,
    GP_IT1,
    GP_IT3,
    GP_PREF,
    GP_R23,
    GP_VMAX,
    GP_VMIN,
    GP_WREF,
    GT_TGOV1,
    MP_TM0,
    MP_VF0,
    NS_MACH,
    PP_IT2,
    PP_IT4,
    PP_ITW,
    PP_K,
    PP_MAX,
    PP_MIN,
    PP_R12,
    PP_R34,
    PT_LEADLAG,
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
)


@njit
def _aw(y, dy, lo, hi):
    """Anti-windup: a state sitting on a limit does not integrate further outwards."""
    if (y >= hi and dy > 0.0) or (y <= lo and dy < 0.0):
        return 0.0
    return dy


@njit
def pss_output(x, o, k, ptype, pp):
    """Kundur PSS output Vs (Example 12.6): gain, washout and two lead-lags on dw, then the output limits."""
    if ptype != PT_LEADLAG:
        return 0.0
    u = pp[k, PP_K] * (x[o + S_OMEGA] - 1.0)
    y1 = u - x[o + S_PSS_W]
    y2 = pp[k, PP_R12] * (y1 - x[o + S_PSS_L1]) + x[o + S_PSS_L1]
    y3 = pp[k, PP_R34] * (y2 - x[o + S_PSS_L2]) + x[o + S_PSS_L2]
    return min(max(y3, pp[k, PP_MIN]), pp[k, PP_MAX])


@njit
def field_voltage(x, o, k, mp, etype, ep, vs):
    """Field voltage vf seen by the machine (EXDC2: omega * vp; IEEEX1: vp; ST_TGR: clamp(KA * lead-lag output))."""
    if etype == ET_EXDC2:
        return x[o + S_OMEGA] * x[o + S_EXDC2_VP]
    if etype == ET_IEEEX1:
        return x[o + S_EXDC2_VP]
    if etype == ET_ST_TGR:
        vin = ep[k, EP_VREF] - x[o + S_ST_VM] + vs
        y = ep[k, EP_LLR] * (vin - x[o + S_ST_LL]) + x[o + S_ST_LL]
        return min(max(ep[k, EP_KA] * y, ep[k, EP_VRMIN]), ep[k, EP_VRMAX])
    return mp[k, MP_VF0]


@njit
def mech_torque(x, o, k, mp, gtype, gp):
    """Mechanical torque tm: TGOV1 lead-lag output minus Dt * dw, or the constant tm0."""
    if gtype == GT_TGOV1:
        lag = x[o + S_GOV_LAG]
        ll = gp[k, GP_R23] * (lag - x[o + S_GOV_LL]) + x[o + S_GOV_LL]
        return ll - gp[k, GP_DT] * (x[o + S_OMEGA] - gp[k, GP_WREF])
    return mp[k, MP_TM0]


@njit
def control_derivs(x, o, k, dx, vmag, etype, ep, ptype, pp, gtype, gp, vs):
    """Derivatives of the exciter, PSS and governor states of one machine."""
    if etype == ET_EXDC2 or etype == ET_IEEEX1:
        vp = x[o + S_EXDC2_VP]
        ls = x[o + S_EXDC2_LS] if ep[k, EP_ITR] != 0.0 else vmag  # TR = 0: no sensing lag
        w_y = ep[k, EP_KF1TF1] * (vp - x[o + S_EXDC2_W])
        vi = ep[k, EP_VREF] - ls - w_y + vs
        ll_x = x[o + S_EXDC2_LL]
        ll_y = ep[k, EP_LLR] * (vi - ll_x) + ll_x if ep[k, EP_ITB] != 0.0 else vi  # TB = 0: no lead-lag
        la = x[o + S_EXDC2_LA]
        se = 0.0
        if vp > ep[k, EP_SATA] and ep[k, EP_SATB] != 0.0:
            se = ep[k, EP_SATB] * (vp - ep[k, EP_SATA]) ** 2 / vp
        dx[o + S_EXDC2_LS] = (vmag - ls) * ep[k, EP_ITR]
        dx[o + S_EXDC2_W] = (vp - x[o + S_EXDC2_W]) * ep[k, EP_ITF1]
        dx[o + S_EXDC2_LL] = (vi - ll_x) * ep[k, EP_ITB]
        dx[o + S_EXDC2_LA] = _aw(la, (ep[k, EP_KA] * ll_y - la) * ep[k, EP_ITA], ep[k, EP_VRMIN], ep[k, EP_VRMAX])
        dx[o + S_EXDC2_VP] = (la - ep[k, EP_KE] * vp - se * vp) * ep[k, EP_ITE]
    elif etype == ET_ST_TGR:
        vm = x[o + S_ST_VM]
        vin = ep[k, EP_VREF] - vm + vs
        dx[o + S_ST_VM] = (vmag - vm) * ep[k, EP_ITR]
        dx[o + S_ST_LL] = (vin - x[o + S_ST_LL]) * ep[k, EP_ITB]
    if ptype == PT_LEADLAG:
        u = pp[k, PP_K] * (x[o + S_OMEGA] - 1.0)
        y1 = u - x[o + S_PSS_W]
        y2 = pp[k, PP_R12] * (y1 - x[o + S_PSS_L1]) + x[o + S_PSS_L1]
        dx[o + S_PSS_W] = y1 * pp[k, PP_ITW]
        dx[o + S_PSS_L1] = (y1 - x[o + S_PSS_L1]) * pp[k, PP_IT2]
        dx[o + S_PSS_L2] = (y2 - x[o + S_PSS_L2]) * pp[k, PP_IT4]
    if gtype == GT_TGOV1:
        pd = gp[k, GP_PREF] - (x[o + S_OMEGA] - gp[k, GP_WREF]) * gp[k, GP_IR]
        lag = x[o + S_GOV_LAG]
        dx[o + S_GOV_LAG] = _aw(lag, (pd - lag) * gp[k, GP_IT1], gp[k, GP_VMIN], gp[k, GP_VMAX])
        dx[o + S_GOV_LL] = (lag - x[o + S_GOV_LL]) * gp[k, GP_IT3]


@njit
def clamp_limited_states(x, ng, etype, ep, gtype, gp):
    """Hold anti-windup states inside their limits after an update."""
    for k in range(ng):
        o = k * NS_MACH
        if etype[k] == ET_EXDC2 or etype[k] == ET_IEEEX1:
            x[o + S_EXDC2_LA] = min(max(x[o + S_EXDC2_LA], ep[k, EP_VRMIN]), ep[k, EP_VRMAX])
        if gtype[k] == GT_TGOV1:
            x[o + S_GOV_LAG] = min(max(x[o + S_GOV_LAG], gp[k, GP_VMIN]), gp[k, GP_VMAX])
