"""REECA1 (REEC_A): the renewable energy electrical control.

Source: WECC REMTF, "WECC Second Generation Wind Turbine Models" (2014), the REEC_A block diagram; PSS/E 34 Model
Library, REECA1. Drawn blocks: the voltage filter (Trv) and the dip logic (V outside (Vdip, Vup)) that freezes the
Q and V PIs, the Q command filter (Tiq) and the P order lag (Tpord, PMIN/PMAX, non-windup); the deadband
dbd1/dbd2 and the Kqv reactive current injection (Iql1/Iqh1), held after the dip for |Thld| (Thld < 0: the
injection continues; Thld > 0: Iqfrz); the PF/Q/V selection (PFFLAG, VFLAG, QFLAG); the P reference filter
(dPmin/dPmax) and the speed product (PFLAG); the current limit logic with Q or P priority (PQFLAG), the VDL1 and
VDL2 curves of the filtered voltage, Imax, and Ipmax held for Thld2 after a dip. ANDES's reading where the drawing
leaves it open: the PIs' anti-windup is back-calculation with tracking gain 2; the Thld extension starts when the
dip ends (ExtendedEvent); the Thld2 hold keeps the Ipmax of before the dip (measured against ANDES's run); with
VFLAG = 1 the V PI's input is Vsel alone (ANDES's form).
"""

from __future__ import annotations

import math

from ...jit import njit
from .indices import (
    KS_TRACK,
    T_PFILT,
    WM_DIP,
    WM_HLD,
    WM_HLD2,
    WM_IPMAXH,
    WP_DBD1,
    WP_DBD2,
    WP_DPMAX,
    WP_DPMIN,
    WP_DQREF,
    WP_IMAX,
    WP_IP1,
    WP_IP2,
    WP_IP3,
    WP_IP4,
    WP_IQ1,
    WP_IQ2,
    WP_IQ3,
    WP_IQ4,
    WP_IQFRZ,
    WP_IQH1,
    WP_IQL1,
    WP_KQI,
    WP_KQP,
    WP_KQV,
    WP_KVI,
    WP_KVP,
    WP_PE0,
    WP_PFFLAG,
    WP_PFLAG,
    WP_PMAX,
    WP_PMIN,
    WP_PQFLAG,
    WP_QFLAG,
    WP_QMAX,
    WP_QMIN,
    WP_QREF0,
    WP_THLD,
    WP_THLD2,
    WP_TIQ,
    WP_TP_EC,
    WP_TPORD,
    WP_TRV,
    WP_VDIP,
    WP_VFLAG,
    WP_VMAX,
    WP_VMIN,
    WP_VP1,
    WP_VP2,
    WP_VP3,
    WP_VP4,
    WP_VQ1,
    WP_VQ2,
    WP_VQ3,
    WP_VQ4,
    WP_VREF0,
    WP_VREF1,
    WP_VUP,
    WS_EPF,
    WS_EPIQ,
    WS_EPIV,
    WS_EPRF,
    WS_EQF,
    WS_EVF,
    WS_PORD,
    WS_WG,
)
from .limits import clip, deadband, hard_limit, non_windup, piecewise4

COLUMNS = {"PFFLAG": WP_PFFLAG, "VFLAG": WP_VFLAG, "QFLAG": WP_QFLAG, "PFLAG": WP_PFLAG, "PQFLAG": WP_PQFLAG,
           "Vdip": WP_VDIP, "Vup": WP_VUP, "Trv": WP_TRV, "dbd1": WP_DBD1, "dbd2": WP_DBD2, "Kqv": WP_KQV,
           "Iqh1": WP_IQH1, "Iql1": WP_IQL1, "Vref0": WP_VREF0, "Iqfrz": WP_IQFRZ, "Thld": WP_THLD,
           "Thld2": WP_THLD2, "Tp": WP_TP_EC, "QMax": WP_QMAX, "QMin": WP_QMIN, "VMAX": WP_VMAX,
           "VMIN": WP_VMIN, "Kqp": WP_KQP, "Kqi": WP_KQI, "Kvp": WP_KVP, "Kvi": WP_KVI, "Vref1": WP_VREF1,
           "Tiq": WP_TIQ, "dPmax": WP_DPMAX, "dPmin": WP_DPMIN, "PMAX": WP_PMAX, "PMIN": WP_PMIN,
           "Imax": WP_IMAX, "Tpord": WP_TPORD, "Vq1": WP_VQ1, "Iq1": WP_IQ1, "Vq2": WP_VQ2, "Iq2": WP_IQ2,
           "Vq3": WP_VQ3, "Iq3": WP_IQ3, "Vq4": WP_VQ4, "Iq4": WP_IQ4, "Vp1": WP_VP1, "Ip1": WP_IP1,
           "Vp2": WP_VP2, "Ip2": WP_IP2, "Vp3": WP_VP3, "Ip3": WP_IP3, "Vp4": WP_VP4, "Ip4": WP_IP4}  # fmt: skip


@njit
def voltage_dip(vm, p):
    """REECA1 voltage-dip flag: V outside (Vdip, Vup)."""
    return 1.0 if (vm < p[WP_VDIP] or vm > p[WP_VUP]) else 0.0


@njit
def extended_dip(dip, x, o, slot, extend_only):
    """REECA1 fThld / fThld2 (ANDES ExtendedEvent): the dip flag extended for a hold after the dip ends
    (``extend_only``: only the extension). Inside the step in which the dip ends (``WM_DIP`` still 1) the
    extension is on; after it, while its time left (``slot``, counted down by :func:`reeca1_update`) is > 0."""
    if dip > 0.0:
        return 0.0 if extend_only else 1.0
    if x[o + WM_DIP] > 0.0:
        return 1.0
    return 1.0 if x[o + slot] > 0.0 else 0.0


@njit
def reeca1_commands(x, o, p, vm, qe, qext, tol):
    """The current commands and what the derivatives need: (dip, Qcmd/vp, PIQ input, PIQ ys - y, PIV input,
    PIV ys - y, Iqcmd, Ipmax, Ipcmd), plant base, at terminal voltage ``vm`` with the plant's Q ``qe`` and
    REPCA1's Q reference ``qext``."""
    vp = vm if vm > 0.01 else 0.01
    dip = voltage_dip(vm, p)
    f_hld = extended_dip(dip, x, o, WM_HLD, False)
    f_hld2 = extended_dip(dip, x, o, WM_HLD2, True)
    dbv = deadband(p[WP_VREF0] - x[o + WS_EVF], p[WP_DBD1], p[WP_DBD2])
    n_thld = 1.0 if p[WP_THLD] < 0.0 else 0.0
    p_thld = 1.0 if p[WP_THLD] > 0.0 else 0.0
    iqinj = dbv * p[WP_KQV] * dip + (1.0 - dip) * f_hld * (dbv * p[WP_KQV] * n_thld + p[WP_IQFRZ] * p_thld)
    iqinj = clip(iqinj, p[WP_IQL1], p[WP_IQH1])
    qref = p[WP_QREF0] + qext + p[WP_DQREF]
    if p[WP_PFFLAG] > 0.0:
        pfsel = x[o + WS_EPF] * math.tan(math.atan2(p[WP_QREF0], p[WP_PE0]))
    else:
        pfsel = qref
    # Q control PI (VFLAG = 1) and voltage control PI (QFLAG = 1), frozen in a dip; ANDES's form: the V PI's
    # input is Vsel - V_filt with VFLAG = 0 and Vsel alone with VFLAG = 1
    piq_u = p[WP_VFLAG] * (clip(pfsel, p[WP_QMIN], p[WP_QMAX]) - qe)
    piq_ys = p[WP_KQP] * piq_u + x[o + WS_EPIQ]
    piq_y = hard_limit(piq_ys, p[WP_VMIN], p[WP_VMAX], tol)
    if p[WP_VFLAG] > 0.0:
        vsel = clip(piq_y, p[WP_VMIN], p[WP_VMAX])
        piv_u = p[WP_QFLAG] * vsel
    else:
        vsel = clip(p[WP_VREF1] + pfsel, p[WP_VMIN], p[WP_VMAX])
        piv_u = p[WP_QFLAG] * (vsel - x[o + WS_EVF])
    vf = x[o + WS_EVF]
    vdl1 = piecewise4(vf, p[WP_VQ1], p[WP_IQ1], p[WP_VQ2], p[WP_IQ2], p[WP_VQ3], p[WP_IQ3], p[WP_VQ4], p[WP_IQ4])
    vdl2 = piecewise4(vf, p[WP_VP1], p[WP_IP1], p[WP_VP2], p[WP_IP2], p[WP_VP3], p[WP_IP3], p[WP_VP4], p[WP_IP4])
    imax = p[WP_IMAX]
    pord = x[o + WS_PORD]
    if p[WP_PQFLAG] == 0.0:  # Q priority
        piv_track, iqcmd = _iq_command(x, o, p, piv_u, iqinj, min(vdl1, imax), tol)
        ipmax = _ip_limit(x, o, math.sqrt(max(imax * imax - iqcmd * iqcmd, 0.0)), f_hld2)
        ipcmd = hard_limit(pord / vp, 0.0, ipmax, tol)
    else:  # P priority
        ipmax = _ip_limit(x, o, min(vdl2, imax), f_hld2)
        ipcmd = hard_limit(pord / vp, 0.0, ipmax, tol)
        piv_track, iqcmd = _iq_command(x, o, p, piv_u, iqinj, math.sqrt(max(imax * imax - ipcmd * ipcmd, 0.0)), tol)
    return dip, pfsel / vp, piq_u, piq_ys - piq_y, piv_u, piv_track, iqcmd, ipmax, ipcmd


@njit
def _iq_command(x, o, p, piv_u, iqinj, iqmax, tol):
    """(PIV ys - y, Iqcmd) within +-``iqmax``: the V PI's output (QFLAG = 1) or the Q command filter, plus the
    injection."""
    piv_ys = p[WP_KVP] * piv_u + x[o + WS_EPIV]
    piv_y = hard_limit(piv_ys, -iqmax, iqmax, tol)
    qsel = piv_y if p[WP_QFLAG] > 0.0 else x[o + WS_EQF]
    return piv_ys - piv_y, hard_limit(qsel + iqinj, -iqmax, iqmax, tol)


@njit
def _ip_limit(x, o, ipmax_now, f_hld2):
    """Ipmax: the priority logic's limit, or the held one through the Thld2 extension."""
    return (1.0 - f_hld2) * ipmax_now + f_hld2 * x[o + WM_IPMAXH]


@njit
def reeca1_derivs(x, o, p, vm, pe, pref, dip, qcmd, piq_u, piq_track, piv_u, piv_track, dx):
    """The voltage and P filters, the PIs and the Q command filter (frozen in a dip), the P reference filter and
    the P order (frozen in a dip, non-windup PMIN/PMAX)."""
    run = 1.0 - dip  # REECA1 blocks frozen during a dip
    dx[o + WS_EVF] = (vm - x[o + WS_EVF]) / p[WP_TRV]
    dx[o + WS_EPF] = (pe - x[o + WS_EPF]) / p[WP_TP_EC]
    dx[o + WS_EPIQ] = run * p[WP_KQI] * (piq_u - KS_TRACK * piq_track)
    dx[o + WS_EQF] = run * (qcmd - x[o + WS_EQF]) / p[WP_TIQ]
    dprf = (pref - x[o + WS_EPRF]) / T_PFILT
    dx[o + WS_EPRF] = clip(dprf, p[WP_DPMIN], p[WP_DPMAX])
    if p[WP_PFLAG] > 0.0:
        psel = x[o + WS_WG] * x[o + WS_EPRF]
    else:
        psel = x[o + WS_EPRF]
    dpord = run * (psel - x[o + WS_PORD]) / p[WP_TPORD]
    dx[o + WS_PORD] = non_windup(dpord, x[o + WS_PORD], p[WP_PMIN], p[WP_PMAX])
    dx[o + WS_EPIV] = run * p[WP_KVI] * (piv_u - KS_TRACK * piv_track)


@njit
def reeca1_clamp(x, o, p):
    x[o + WS_PORD] = clip(x[o + WS_PORD], p[WP_PMIN], p[WP_PMAX])


@njit
def reeca1_update(x, o, p, dt, dip, ipmax):
    """The hold timers after an accepted step of ``dt`` s: a dip seen to have ended starts the Thld and Thld2
    extensions, timed from the step's start (the voltage left the dip band inside the step); outside dips their
    time left counts down; Ipmax is tracked outside dips and their Thld2 extensions, so the extension holds the
    value from before the dip (Ipmaxh; ANDES 2.0 holds the pre-dip 9.944 pu through 1.1-2.1 s in the reference
    run)."""
    if dip > 0.0:
        x[o + WM_HLD] = 0.0
        x[o + WM_HLD2] = 0.0
    elif x[o + WM_DIP] > 0.0:
        x[o + WM_HLD] = abs(p[WP_THLD]) - dt
        x[o + WM_HLD2] = p[WP_THLD2] - dt
    else:
        x[o + WM_HLD] = max(x[o + WM_HLD] - dt, 0.0)
        x[o + WM_HLD2] = max(x[o + WM_HLD2] - dt, 0.0)
        if x[o + WM_HLD2] <= 0.0:
            x[o + WM_IPMAXH] = ipmax
    x[o + WM_DIP] = dip
