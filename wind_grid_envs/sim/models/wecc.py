"""The WECC second-generation generic type-3 wind plant: REGCA1 + REECA1 + REPCA1 + WTDTA1 + WTARA1 + WTPTA1 +
WTTQA1 as one chain (issue 15). Compiled equations, parameter layout and steady state.

Sources: WECC Renewable Energy Modeling Task Force, "WECC Second Generation Wind Turbine Models" (Jan. 2014) and
"Type 3 Generic Wind Turbine Generator Model for Phase II" (2012); the block diagrams are those of the PSS/E 34
Model Library (REGCA1 Fig. "REGCA1", REECA1, REPCA1, WTDTA1, WTARA1, WTPTA1, WTTQA1). Where the specification leaves
a choice open (the order of limits and freezes, the hold timers), this module follows the reading of ANDES 2.0,
because ANDES is the reference the chain is validated against (``../shared/reference/andes`` summary section 8;
every departure from the drawn blocks is noted at the block).

Units: per unit on the plant's MVA base (``sn_mva``) and its terminal voltage; time in s; pitch in degrees (as the
limits thmax = 30, dthmax = 5 are given). PSS/E signs: a positive reactive current injects Q.

The chain is one device of the family: its 26 continuous states (``WS_*``) are followed by 6 discrete memory slots
(``WM_*``: the hold timers' state and the held values), kept in the state vector with zero derivative and changed
only by :func:`wecc_update` after each accepted step.

Algebraic inputs of one evaluation: the terminal voltage phasor ``vt`` (its magnitude drives the converter
logic), the compensated voltage ``vcomp`` and the measured branch's P, Q (REPCA1), the plant frequency ``f_pu``
and the simulation time ``t`` (for the hold timers).
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from .layout import NS_WECC
from .schema import FLOAT, INT, REQUIRED, STR

# --- continuous states -------------------------------------------------------------------------------------------
WS_IP = 0  # REGCA1 S0: active current Ip (lag Tg; upper limit LVPL, rate limit Rrpwr on the way up)
WS_IQ = 1  # REGCA1 S1: reactive current Iq, + = injection (lag Tg, rate limits Iqrmin/Iqrmax)
WS_VLV = 2  # REGCA1 S2: voltage filter of the LVPL (Tfltr)
WS_EVF = 3  # REECA1 s0: terminal voltage filter (Trv)
WS_EPF = 4  # REECA1 S1: electrical power filter (Tp)
WS_EPIQ = 5  # REECA1 PIQ integrator (Q control, VFLAG = 1)
WS_EQF = 6  # REECA1 s4: reactive current command filter (Tiq, frozen in a dip)
WS_EPRF = 7  # REECA1 pfilt: P reference filter (0.02 s, rate limits dPmin/dPmax)
WS_PORD = 8  # REECA1 s5: power order Pord (Tpord, limits PMIN/PMAX, frozen in a dip)
WS_EPIV = 9  # REECA1 PIV integrator (V control, QFLAG = 1)
WS_PVF = 10  # REPCA1 s0: regulated-voltage filter (Tfltr)
WS_PQF = 11  # REPCA1 s1: branch Q filter (Tfltr)
WS_PQI = 12  # REPCA1 s2: Q/V PI integrator
WS_PLL = 13  # REPCA1 s3: lead-lag (Tft, Tfv) state
WS_PPF = 14  # REPCA1 s4: branch P filter (Tp)
WS_PPI = 15  # REPCA1 s5: P/f PI integrator
WS_PPO = 16  # REPCA1 s6: P output lag (Tg)
WS_WT = 17  # WTDTA1: turbine speed, pu
WS_WG = 18  # WTDTA1: generator speed, pu
WS_TSH = 19  # WTDTA1: shaft torque, pu
WS_TPIC = 20  # WTPTA1 PIc integrator (power compensation), deg
WS_TPIW = 21  # WTPTA1 PIw integrator (speed), deg
WS_THETA = 22  # WTPTA1 output lag: pitch angle, deg (limits thmin/thmax, rate dthmin/dthmax)
WS_QPF = 23  # WTTQA1 s1: electrical power filter (Tp)
WS_WREF = 24  # WTTQA1 s2: speed reference filter (Twref)
WS_QPI = 25  # WTTQA1 PI integrator (torque), pu
NWS = 26
# --- discrete memory (zero derivative; changed by wecc_update) ---------------------------------------------------
WM_DIP = 26  # voltage-dip flag at the last accepted step (0/1)
WM_HLD = 27  # time left of the Thld extension of the dip (REECA1 fThld), s; <= 0: off
WM_HLD2 = 28  # time left of the Thld2 extension (REECA1 fThld2: the Ipmax hold), s
WM_IPMAXH = 29  # Ipmax held through the Thld2 extension (REECA1 Ipmaxh)
WM_EHLD = 30  # REPCA1 error held while V < Vfrz (eHld)
WM_SPARE = 31
assert NS_WECC == 32

STATE_NAMES = (
    "Ip", "Iq", "V_lvpl", "V_ree", "Pe_ree", "PIQ", "Iq_filt", "Pref_filt", "Pord", "PIV",
    "V_rep", "Qline_f", "PI_q", "leadlag", "Pline_f", "PI_p", "Pext",
    "w_t", "w_g", "T_shaft", "PIc", "PIw", "theta", "Pe_trq", "w_ref", "PI_trq",
    "dip", "hold_left", "hold2_left", "Ipmax_h", "e_hold", "spare",
)  # fmt: skip

# --- parameters (system base is applied by the assembly: all values here on the plant base) ---------------------
(
    WP_TG, WP_RRPWR, WP_BRKPT, WP_ZEROX, WP_LVPL1, WP_LVPLSW, WP_VOLIM, WP_LVPNT1, WP_LVPNT0, WP_IOLIM,
    WP_TFLTR_GC, WP_KHV, WP_IQRMAX, WP_IQRMIN,
    WP_PFFLAG, WP_VFLAG, WP_QFLAG, WP_PFLAG, WP_PQFLAG, WP_VDIP, WP_VUP, WP_TRV, WP_DBD1, WP_DBD2, WP_KQV,
    WP_IQH1, WP_IQL1, WP_VREF0, WP_IQFRZ, WP_THLD, WP_THLD2, WP_TP_EC, WP_QMAX, WP_QMIN, WP_VMAX, WP_VMIN,
    WP_KQP, WP_KQI, WP_KVP, WP_KVI, WP_VREF1, WP_TIQ, WP_DPMAX, WP_DPMIN, WP_PMAX, WP_PMIN, WP_IMAX, WP_TPORD,
    WP_VQ1, WP_IQ1, WP_VQ2, WP_IQ2, WP_VQ3, WP_IQ3, WP_VQ4, WP_IQ4,
    WP_VP1, WP_IP1, WP_VP2, WP_IP2, WP_VP3, WP_IP3, WP_VP4, WP_IP4,
    WP_VCFLAG, WP_REFFLAG, WP_FFLAG, WP_PLFLAG, WP_TFLTR_PC, WP_KP, WP_KI, WP_TFT, WP_TFV, WP_VFRZ, WP_RC, WP_XC,
    WP_KC, WP_EMAX, WP_EMIN, WP_PDBD1, WP_PDBD2, WP_QMAX_PC, WP_QMIN_PC, WP_KPG, WP_KIG, WP_TP_PC, WP_FDBD1,
    WP_FDBD2, WP_FEMAX, WP_FEMIN, WP_PMAX_PC, WP_PMIN_PC, WP_TG_PC, WP_DDN, WP_DUP, WP_FREEZE,
    WP_H2T, WP_H2G, WP_KSHAFT, WP_DSHAFT, WP_DAMP, WP_W0,
    WP_KA, WP_THETA0,
    WP_KIW, WP_KPW, WP_KIC, WP_KPC, WP_KCC, WP_TP_PT, WP_THMAX, WP_THMIN, WP_DTHMAX, WP_DTHMIN,
    WP_KIP, WP_KPP, WP_TP_TQ, WP_TWREF, WP_TEMAX, WP_TEMIN, WP_TFLAG,
    WP_P1, WP_SP1, WP_P2, WP_SP2, WP_P3, WP_SP3, WP_P4, WP_SP4,
    # operating point (set by the steady state)
    WP_PE0, WP_QREF0, WP_PREF0, WP_VREF_PC, WP_QLINE0, WP_PLINE0, WP_WREF0, WP_DQREF,
    # network interface: plant MVA / system MVA, the measured branch's series impedance (system pu)
    WP_SRATIO, WP_LINE_R, WP_LINE_X,
    # REGCA1's command offset when LVG < 1 at the initial voltage (ANDES: Ipcmd0 / LVG - Ipcmd0, else 0)
    WP_IP_OFFSET,
    # linearisation only: a limit within this of the operating point counts as engaged (0 in simulation)
    WP_KINK_TOL,
    NWP,
) = range(143)  # fmt: skip

KS_TRACK = 2.0  # ANDES's tracking gain of the PI back-calculation (REECA1 kqs/kvs, REPCA1 kqs/ksg)
T_PFILT = 0.02  # REECA1 Pref filter time constant, s (ANDES config tpfilt)


@njit
def _clip(v, lo, hi):
    return lo if v < lo else (hi if v > hi else v)


@njit
def _hl(v, lo, hi, tol):
    """Hard limiter with ANDES's convention at a bound (``equal=True``): a value on a bound, or within ``tol`` of
    it, is limited. ``tol`` is ``WP_KINK_TOL``: 0 in a simulation (the same values as a plain clip), positive
    for a linearisation, so that a limit engaged at the operating point stays engaged under the small
    perturbations (:func:`linearisation_parameters`)."""
    if v <= lo + tol:
        return lo
    if v >= hi - tol:
        return hi
    return v


@njit
def _deadband(u, lo, hi):
    """Deadband type 1 (no offset jump): 0 inside [lo, hi], u - hi above, u - lo below."""
    if u > hi:
        return u - hi
    if u < lo:
        return u - lo
    return 0.0


@njit
def _aw(dx, x, lo, hi):
    """Non-windup limit on an integrator or lag (as drawn in the WECC diagrams): no motion outward at a limit."""
    if x >= hi and dx > 0.0:
        return 0.0
    if x <= lo and dx < 0.0:
        return 0.0
    return dx


@njit
def _piecewise4(u, x1, y1, x2, y2, x3, y3, x4, y4):
    """Piecewise-linear characteristic through four points, flat outside (VDL1, VDL2, WTTQA1 f(Pe))."""
    if u <= x1:
        return y1
    if u <= x2:
        return y1 + (u - x1) * (y2 - y1) / (x2 - x1)
    if u <= x3:
        return y2 + (u - x2) * (y3 - y2) / (x3 - x2)
    if u <= x4:
        return y3 + (u - x3) * (y4 - y3) / (x4 - x3)
    return y4


@njit
def lvg_gain(v, p):
    """REGCA1 low-voltage active current management: 0 below Lvpnt0, linear to 1 at Lvpnt1."""
    if v <= p[WP_LVPNT0]:
        return 0.0
    if v <= p[WP_LVPNT1] - p[WP_KINK_TOL]:  # linearised on the flat side at V = Lvpnt1, as ANDES's Jacobian is
        return (v - p[WP_LVPNT0]) / (p[WP_LVPNT1] - p[WP_LVPNT0])
    return 1.0


@njit
def lvpl_limit(vf, p):
    """REGCA1 low-voltage power logic: the upper limit on Ip from the filtered voltage (0 below Zerox, Lvpl1 at
    Brkpt, no limit above Brkpt; 9999 stands for "none", as in PSS/E)."""
    off = 9999.0 * (1.0 - p[WP_LVPLSW])
    if vf <= p[WP_ZEROX]:
        return off
    if vf <= p[WP_BRKPT]:
        return (vf - p[WP_ZEROX]) * p[WP_LVPLSW] * p[WP_LVPL1] / (p[WP_BRKPT] - p[WP_ZEROX]) + off
    return 9999.0


@njit
def regca1_currents(x, o, p, vm):
    """REGCA1 output currents (Ipout, Iqout) at terminal voltage magnitude ``vm``: Ipout = Ip LVG(V); Iqout =
    Iq - HVG with HVG = clip(Khv (V - Volim), 0, inf) (high-voltage reactive current management), Iqout >= Iolim."""
    ipout = x[o + WS_IP] * lvg_gain(vm, p)
    hvg = max(p[WP_KHV] * (vm - p[WP_VOLIM]), 0.0)
    iqout = max(x[o + WS_IQ] - hvg, p[WP_IOLIM])
    return ipout, iqout


@njit
def wecc_current_jac(v, x, o, p):
    """Injected current (system pu) of the plant at terminal voltage ``v`` and its derivatives dI/dRe(V),
    dI/dIm(V), for the network's Newton iteration: I = c(|V|) V/|V| with c = (Ipout - j Iqout) S_n/S_base."""
    vm = abs(v)
    if vm < 1e-9:
        return 0j, 0j, 0j
    ip = x[o + WS_IP]
    if vm <= p[WP_LVPNT0]:
        lvg, dlvg = 0.0, 0.0
    elif vm <= p[WP_LVPNT1] - p[WP_KINK_TOL]:
        dlvg = 1.0 / (p[WP_LVPNT1] - p[WP_LVPNT0])
        lvg = (vm - p[WP_LVPNT0]) * dlvg
    else:
        lvg, dlvg = 1.0, 0.0
    hv = p[WP_KHV] * (vm - p[WP_VOLIM])
    iqo = x[o + WS_IQ] - (hv if hv > 0.0 else 0.0)
    diqo = -p[WP_KHV] if hv > 0.0 else 0.0
    if iqo < p[WP_IOLIM]:
        iqo, diqo = p[WP_IOLIM], 0.0
    k = p[WP_SRATIO]
    c = complex(ip * lvg, -iqo) * k
    dc = complex(ip * dlvg, -diqo) * k
    inv = 1.0 / vm
    u = v * inv
    fa = inv - v.real * u * inv * inv
    fb = 1j * inv - v.imag * u * inv * inv
    return c * u, dc * (v.real * inv) * u + c * fa, dc * (v.imag * inv) * u + c * fb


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
def _dip(vm, p):
    """REECA1 voltage-dip flag: V outside (Vdip, Vup)."""
    return 1.0 if (vm < p[WP_VDIP] or vm > p[WP_VUP]) else 0.0


@njit
def _extended(dip, x, o, slot, extend_only):
    """REECA1 fThld / fThld2 (ANDES ExtendedEvent): the dip flag extended for a hold after the dip ends
    (``extend_only``: only the extension). Inside the step in which the dip ends (``WM_DIP`` still 1) the
    extension is on; after it, while its time left (``slot``, counted down by :func:`wecc_update`) is > 0."""
    if dip > 0.0:
        return 0.0 if extend_only else 1.0
    if x[o + WM_DIP] > 0.0:
        return 1.0
    return 1.0 if x[o + slot] > 0.0 else 0.0


@njit
def wecc_algebra(x, o, p, vm, vcomp, pline, qline, f_pu, out):
    """The chain's algebraic variables at one instant (terminal voltage magnitude ``vm``, REPCA1's inputs
    ``vcomp``, ``pline``, ``qline``, the frequency ``f_pu``); ``out`` receives (Ipout, Iqout, Pe, Qe, Ipcmd,
    Iqcmd, Pref, Pm, dip, Ipmax, enf, Qext, zf, then the PIs' inputs and back-calculation terms), plant base."""
    tol = p[WP_KINK_TOL]
    # REGCA1 outputs
    ipout, iqout = regca1_currents(x, o, p, vm)
    pe = ipout * vm
    qe = iqout * vm
    # REPCA1 plant controller
    if p[WP_REFFLAG] > 0.0:
        refsel = p[WP_VREF_PC] - x[o + WS_PVF]
    else:
        refsel = p[WP_QLINE0] - x[o + WS_PQF]
    enf = _hl(_deadband(refsel, p[WP_PDBD1], p[WP_PDBD2]), p[WP_EMIN], p[WP_EMAX], tol)
    zf = 1.0 if (vm < p[WP_VFRZ] and p[WP_FREEZE] > 0.0) else 0.0
    ehld = x[o + WM_EHLD] if zf > 0.0 else enf
    pq_ys = p[WP_KP] * ehld + x[o + WS_PQI]
    pq_y = _hl(pq_ys, p[WP_QMIN_PC], p[WP_QMAX_PC], tol)
    if p[WP_TFV] > 0.0:
        qext = (p[WP_TFT] / p[WP_TFV]) * (pq_y - x[o + WS_PLL]) + x[o + WS_PLL]
    else:
        qext = pq_y
    pext = p[WP_FFLAG] * x[o + WS_PPO]
    # REECA1 electrical control
    vp = vm if vm > 0.01 else 0.01
    dip = _dip(vm, p)
    f_hld = _extended(dip, x, o, WM_HLD, False)
    f_hld2 = _extended(dip, x, o, WM_HLD2, True)
    dbv = _deadband(p[WP_VREF0] - x[o + WS_EVF], p[WP_DBD1], p[WP_DBD2])
    n_thld = 1.0 if p[WP_THLD] < 0.0 else 0.0
    p_thld = 1.0 if p[WP_THLD] > 0.0 else 0.0
    iqinj = dbv * p[WP_KQV] * dip + (1.0 - dip) * f_hld * (dbv * p[WP_KQV] * n_thld + p[WP_IQFRZ] * p_thld)
    iqinj = _clip(iqinj, p[WP_IQL1], p[WP_IQH1])
    qref = p[WP_QREF0] + qext + p[WP_DQREF]
    if p[WP_PFFLAG] > 0.0:
        pfsel = x[o + WS_EPF] * math.tan(math.atan2(p[WP_QREF0], p[WP_PE0]))
    else:
        pfsel = qref
    # Q control PI (VFLAG = 1) and voltage control PI (QFLAG = 1), frozen in a dip; ANDES's form: the V PI's
    # input is Vsel - V_filt with VFLAG = 0 and Vsel alone with VFLAG = 1
    piq_u = p[WP_VFLAG] * (_clip(pfsel, p[WP_QMIN], p[WP_QMAX]) - qe)
    piq_ys = p[WP_KQP] * piq_u + x[o + WS_EPIQ]
    piq_y = _hl(piq_ys, p[WP_VMIN], p[WP_VMAX], tol)
    if p[WP_VFLAG] > 0.0:
        vsel = _clip(piq_y, p[WP_VMIN], p[WP_VMAX])
        piv_u = p[WP_QFLAG] * vsel
    else:
        vsel = _clip(p[WP_VREF1] + pfsel, p[WP_VMIN], p[WP_VMAX])
        piv_u = p[WP_QFLAG] * (vsel - x[o + WS_EVF])
    vf = x[o + WS_EVF]
    vdl1 = _piecewise4(vf, p[WP_VQ1], p[WP_IQ1], p[WP_VQ2], p[WP_IQ2], p[WP_VQ3], p[WP_IQ3], p[WP_VQ4], p[WP_IQ4])
    vdl2 = _piecewise4(vf, p[WP_VP1], p[WP_IP1], p[WP_VP2], p[WP_IP2], p[WP_VP3], p[WP_IP3], p[WP_VP4], p[WP_IP4])
    imax = p[WP_IMAX]
    pord = x[o + WS_PORD]
    if p[WP_PQFLAG] == 0.0:  # Q priority
        iqmax = min(vdl1, imax)
        piv_ys = p[WP_KVP] * piv_u + x[o + WS_EPIV]
        piv_y = _hl(piv_ys, -iqmax, iqmax, tol)
        qsel = piv_y if p[WP_QFLAG] > 0.0 else x[o + WS_EQF]
        iqcmd = _hl(qsel + iqinj, -iqmax, iqmax, tol)
        ipmax_now = math.sqrt(max(imax * imax - iqcmd * iqcmd, 0.0))
        ipmax = (1.0 - f_hld2) * ipmax_now + f_hld2 * x[o + WM_IPMAXH]
        ipcmd = _hl(pord / vp, 0.0, ipmax, tol)
    else:  # P priority
        ipmax_now = min(vdl2, imax)
        ipmax = (1.0 - f_hld2) * ipmax_now + f_hld2 * x[o + WM_IPMAXH]
        ipcmd = _hl(pord / vp, 0.0, ipmax, tol)
        iqmax = math.sqrt(max(imax * imax - ipcmd * ipcmd, 0.0))
        piv_ys = p[WP_KVP] * piv_u + x[o + WS_EPIV]
        piv_y = _hl(piv_ys, -iqmax, iqmax, tol)
        qsel = piv_y if p[WP_QFLAG] > 0.0 else x[o + WS_EQF]
        iqcmd = _hl(qsel + iqinj, -iqmax, iqmax, tol)
    # WTTQA1 torque control -> Pref
    trq = _hl(p[WP_KPP] * _tsel(x, o, p, pe) + x[o + WS_QPI], p[WP_TEMIN], p[WP_TEMAX], p[WP_KINK_TOL])
    pref = trq * x[o + WS_WG] + pext
    # WTARA1 aerodynamics
    th = x[o + WS_THETA]
    pm = p[WP_PE0] - p[WP_KA] * th * (th - p[WP_THETA0])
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
    out[13] = pq_ys - pq_y
    out[14] = pfsel / vp
    out[15] = piq_u
    out[16] = piq_ys - piq_y
    out[17] = piv_u
    out[18] = piv_ys - piv_y


@njit
def _tsel(x, o, p, pe):
    """WTTQA1 torque-PI input: speed error w_ref - w_g (Tflag = 0) or power error (Pe - Pref0)/w_g (Tflag = 1)."""
    if p[WP_TFLAG] > 0.0:
        return (pe - p[WP_PREF0]) / x[o + WS_WG]
    return x[o + WS_WREF] - x[o + WS_WG]


N_ALG = 19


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
    pe = alg[2]
    ipcmd = alg[4]
    iqcmd = alg[5]
    pref = alg[6]
    pm = alg[7]
    dip = alg[8]
    enf = alg[10]
    zf = alg[12]
    pq_track = alg[13]
    run = 1.0 - dip  # REECA1 blocks frozen during a dip
    tol = p[WP_KINK_TOL]
    # REGCA1
    dip_ = (ipcmd + p[WP_IP_OFFSET] - x[o + WS_IP]) / p[WP_TG]
    dip_ = min(dip_, p[WP_RRPWR])
    dx[o + WS_IP] = _aw(dip_, x[o + WS_IP], -9999.0, lvpl_limit(x[o + WS_VLV], p))
    diq = (iqcmd - x[o + WS_IQ]) / p[WP_TG]
    dx[o + WS_IQ] = _clip(diq, p[WP_IQRMIN], p[WP_IQRMAX])
    dx[o + WS_VLV] = (vm - x[o + WS_VLV]) / p[WP_TFLTR_GC]
    # REECA1
    dx[o + WS_EVF] = (vm - x[o + WS_EVF]) / p[WP_TRV]
    dx[o + WS_EPF] = (pe - x[o + WS_EPF]) / p[WP_TP_EC]
    dx[o + WS_EPIQ] = run * p[WP_KQI] * (alg[15] - KS_TRACK * alg[16])
    dx[o + WS_EQF] = run * (alg[14] - x[o + WS_EQF]) / p[WP_TIQ]
    dprf = (pref - x[o + WS_EPRF]) / T_PFILT
    dx[o + WS_EPRF] = _clip(dprf, p[WP_DPMIN], p[WP_DPMAX])
    if p[WP_PFLAG] > 0.0:
        psel = x[o + WS_WG] * x[o + WS_EPRF]
    else:
        psel = x[o + WS_EPRF]
    dpord = run * (psel - x[o + WS_PORD]) / p[WP_TPORD]
    dx[o + WS_PORD] = _aw(dpord, x[o + WS_PORD], p[WP_PMIN], p[WP_PMAX])
    dx[o + WS_EPIV] = run * p[WP_KVI] * (alg[17] - KS_TRACK * alg[18])
    # REPCA1
    if p[WP_VCFLAG] > 0.0:
        vreg = vcomp
    else:
        vreg = qline * p[WP_KC] + vm
    dx[o + WS_PVF] = (vreg - x[o + WS_PVF]) / p[WP_TFLTR_PC]
    dx[o + WS_PQF] = (qline - x[o + WS_PQF]) / p[WP_TFLTR_PC]
    ehld = x[o + WM_EHLD] if zf > 0.0 else enf
    dx[o + WS_PQI] = p[WP_KI] * (ehld - KS_TRACK * pq_track)
    pq_y = _hl(p[WP_KP] * ehld + x[o + WS_PQI], p[WP_QMIN_PC], p[WP_QMAX_PC], tol)
    dx[o + WS_PLL] = (pq_y - x[o + WS_PLL]) / p[WP_TFV] if p[WP_TFV] > 0.0 else 0.0
    dx[o + WS_PPF] = (pline - x[o + WS_PPF]) / p[WP_TP_PC]
    fdbd = _deadband(1.0 - f_pu, p[WP_FDBD1], p[WP_FDBD2])
    droop = p[WP_DDN] if fdbd < 0.0 else p[WP_DUP]
    perr = fdbd * droop + p[WP_PLFLAG] * (p[WP_PLINE0] - x[o + WS_PPF])
    perr = _clip(perr, p[WP_FEMIN], p[WP_FEMAX])
    pp_ys = p[WP_KPG] * perr + x[o + WS_PPI]
    pp_y = _hl(pp_ys, p[WP_PMIN_PC], p[WP_PMAX_PC], tol)
    dx[o + WS_PPI] = p[WP_KIG] * (perr - KS_TRACK * (pp_ys - pp_y))
    dx[o + WS_PPO] = (pp_y - x[o + WS_PPO]) / p[WP_TG_PC]
    # WTDTA1 two-mass drive train
    wt = x[o + WS_WT]
    wg = x[o + WS_WG]
    pd = p[WP_DSHAFT] * (wt - wg)
    dx[o + WS_WT] = (pm / wt - x[o + WS_TSH] - pd) / p[WP_H2T]
    dx[o + WS_WG] = (-pe / wg + x[o + WS_TSH] - p[WP_DAMP] * (wg - p[WP_W0]) + pd) / p[WP_H2G]
    dx[o + WS_TSH] = p[WP_KSHAFT] * (wt - wg)
    # WTPTA1 pitch
    perr_p = x[o + WS_PORD] - pref
    dx[o + WS_TPIC] = _aw(p[WP_KIC] * perr_p, x[o + WS_TPIC], p[WP_THMIN], p[WP_THMAX])
    uw = p[WP_KCC] * perr_p + wt - p[WP_WREF0]
    dx[o + WS_TPIW] = _aw(p[WP_KIW] * uw, x[o + WS_TPIW], p[WP_THMIN], p[WP_THMAX])
    pic = _hl(p[WP_KPC] * perr_p + x[o + WS_TPIC], p[WP_THMIN], p[WP_THMAX], tol)
    piw = _hl(p[WP_KPW] * uw + x[o + WS_TPIW], p[WP_THMIN], p[WP_THMAX], tol)
    dth = _clip((piw + pic - x[o + WS_THETA]) / p[WP_TP_PT], p[WP_DTHMIN], p[WP_DTHMAX])
    dx[o + WS_THETA] = _aw(dth, x[o + WS_THETA], p[WP_THMIN], p[WP_THMAX])
    # WTTQA1 torque
    dx[o + WS_QPF] = (pe - x[o + WS_QPF]) / p[WP_TP_TQ]
    fpe = _piecewise4(x[o + WS_QPF], p[WP_P1], p[WP_SP1], p[WP_P2], p[WP_SP2], p[WP_P3], p[WP_SP3], p[WP_P4],
                      p[WP_SP4])  # fmt: skip
    dx[o + WS_WREF] = (fpe - x[o + WS_WREF]) / p[WP_TWREF]
    dx[o + WS_QPI] = _aw(p[WP_KIP] * _tsel(x, o, p, pe), x[o + WS_QPI], p[WP_TEMIN], p[WP_TEMAX])
    for k in range(NWS, NS_WECC):
        dx[o + k] = 0.0


@njit
def wecc_clamp(x, o, p):
    """Hold the non-windup states inside their limits after a step (the limits of :func:`wecc_eval`)."""
    x[o + WS_IP] = min(x[o + WS_IP], lvpl_limit(x[o + WS_VLV], p))
    x[o + WS_PORD] = _clip(x[o + WS_PORD], p[WP_PMIN], p[WP_PMAX])
    x[o + WS_TPIC] = _clip(x[o + WS_TPIC], p[WP_THMIN], p[WP_THMAX])
    x[o + WS_TPIW] = _clip(x[o + WS_TPIW], p[WP_THMIN], p[WP_THMAX])
    x[o + WS_THETA] = _clip(x[o + WS_THETA], p[WP_THMIN], p[WP_THMAX])
    x[o + WS_QPI] = _clip(x[o + WS_QPI], p[WP_TEMIN], p[WP_TEMAX])


@njit
def wecc_update(x, o, p, dt, alg):
    """Discrete memory after an accepted step of ``dt`` s (``alg`` from :func:`wecc_algebra` at its end).

    * a dip seen to have ended starts the Thld and Thld2 extensions, timed from the step's start (the voltage
      left the dip band inside the step); outside dips their time left counts down;
    * Ipmax is tracked outside dips and their Thld2 extensions, so the extension holds the value from before
      the dip (REECA1 Ipmaxh; ANDES 2.0 holds the pre-dip 9.944 pu through 1.1-2.1 s in the reference run);
    * REPCA1's error is tracked while V >= Vfrz and held below it (eHld).
    """
    dip = alg[8]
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
            x[o + WM_IPMAXH] = alg[9]
    x[o + WM_DIP] = dip
    if alg[12] == 0.0:
        x[o + WM_EHLD] = alg[10]


# --- parameters and steady state ---------------------------------------------------------------------------------
#: column of each parameter in the PSS/E / ANDES tables (model, column) -> WP index; REPCA1 columns that share a name
#: with REECA1 ones are suffixed in ``wecc_parameters``'s mapping.
PARAM_COLUMNS = {
    "REGCA1": {"Tg": WP_TG, "Rrpwr": WP_RRPWR, "Brkpt": WP_BRKPT, "Zerox": WP_ZEROX, "Lvpl1": WP_LVPL1,
               "Lvplsw": WP_LVPLSW, "Volim": WP_VOLIM, "Lvpnt1": WP_LVPNT1, "Lvpnt0": WP_LVPNT0, "Iolim": WP_IOLIM,
               "Tfltr": WP_TFLTR_GC, "Khv": WP_KHV, "Iqrmax": WP_IQRMAX, "Iqrmin": WP_IQRMIN},
    "REECA1": {"PFFLAG": WP_PFFLAG, "VFLAG": WP_VFLAG, "QFLAG": WP_QFLAG, "PFLAG": WP_PFLAG, "PQFLAG": WP_PQFLAG,
               "Vdip": WP_VDIP, "Vup": WP_VUP, "Trv": WP_TRV, "dbd1": WP_DBD1, "dbd2": WP_DBD2, "Kqv": WP_KQV,
               "Iqh1": WP_IQH1, "Iql1": WP_IQL1, "Vref0": WP_VREF0, "Iqfrz": WP_IQFRZ, "Thld": WP_THLD,
               "Thld2": WP_THLD2, "Tp": WP_TP_EC, "QMax": WP_QMAX, "QMin": WP_QMIN, "VMAX": WP_VMAX,
               "VMIN": WP_VMIN, "Kqp": WP_KQP, "Kqi": WP_KQI, "Kvp": WP_KVP, "Kvi": WP_KVI, "Vref1": WP_VREF1,
               "Tiq": WP_TIQ, "dPmax": WP_DPMAX, "dPmin": WP_DPMIN, "PMAX": WP_PMAX, "PMIN": WP_PMIN,
               "Imax": WP_IMAX, "Tpord": WP_TPORD, "Vq1": WP_VQ1, "Iq1": WP_IQ1, "Vq2": WP_VQ2, "Iq2": WP_IQ2,
               "Vq3": WP_VQ3, "Iq3": WP_IQ3, "Vq4": WP_VQ4, "Iq4": WP_IQ4, "Vp1": WP_VP1, "Ip1": WP_IP1,
               "Vp2": WP_VP2, "Ip2": WP_IP2, "Vp3": WP_VP3, "Ip3": WP_IP3, "Vp4": WP_VP4, "Ip4": WP_IP4},
    "REPCA1": {"VCFlag": WP_VCFLAG, "RefFlag": WP_REFFLAG, "Fflag": WP_FFLAG, "PLflag": WP_PLFLAG,
               "Tfltr": WP_TFLTR_PC, "Kp": WP_KP, "Ki": WP_KI, "Tft": WP_TFT, "Tfv": WP_TFV, "Vfrz": WP_VFRZ,
               "Rc": WP_RC, "Xc": WP_XC, "Kc": WP_KC, "emax": WP_EMAX, "emin": WP_EMIN, "dbd1": WP_PDBD1,
               "dbd2": WP_PDBD2, "Qmax": WP_QMAX_PC, "Qmin": WP_QMIN_PC, "Kpg": WP_KPG, "Kig": WP_KIG,
               "Tp": WP_TP_PC, "fdbd1": WP_FDBD1, "fdbd2": WP_FDBD2, "femax": WP_FEMAX, "femin": WP_FEMIN,
               "Pmax": WP_PMAX_PC, "Pmin": WP_PMIN_PC, "Tg": WP_TG_PC, "Ddn": WP_DDN, "Dup": WP_DUP},
    "WTARA1": {"Ka": WP_KA, "theta0": WP_THETA0},
    "WTPTA1": {"Kiw": WP_KIW, "Kpw": WP_KPW, "Kic": WP_KIC, "Kpc": WP_KPC, "Kcc": WP_KCC, "Tp": WP_TP_PT,
               "thmax": WP_THMAX, "thmin": WP_THMIN, "dthmax": WP_DTHMAX, "dthmin": WP_DTHMIN},
    "WTTQA1": {"Kip": WP_KIP, "Kpp": WP_KPP, "Tp": WP_TP_TQ, "Twref": WP_TWREF, "Temax": WP_TEMAX,
               "Temin": WP_TEMIN, "Tflag": WP_TFLAG, "p1": WP_P1, "sp1": WP_SP1, "p2": WP_P2, "sp2": WP_SP2,
               "p3": WP_P3, "sp3": WP_SP3, "p4": WP_P4, "sp4": WP_SP4},
}  # fmt: skip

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
WTDTA1_COLUMNS = ("H", "Htfrac", "Freq1", "Dshaft", "DAMP", "w0")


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
    tables: dict[str, dict[str, float]], drive_train: dict[str, float], line_z: complex, where: str = "wecc"
) -> np.ndarray:
    """Parameter row of one chain from its seven tables (``tables[model][column]``, plant base) and the drive
    train's (H, Htfrac, Freq1, Dshaft, DAMP, w0: WTDTA1 as ANDES reads it). Blank REPCA1 Rc/Xc (NaN) take the
    measured branch's impedance ``line_z`` (ANDES's reading: the compensated voltage is then the far end's)."""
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
    if not np.isfinite(p[WP_RC]):  # a blank Rc/Xc (NaN, as in ANDES's tables): the measured branch's impedance
        p[WP_RC] = line_z.real
    if not np.isfinite(p[WP_XC]):
        p[WP_XC] = line_z.imag
    h = float(drive_train["H"])
    htfrac = float(drive_train["Htfrac"])
    p[WP_H2T] = 2.0 * htfrac * h
    p[WP_H2G] = 2.0 * h * (1.0 - htfrac)
    p[WP_KSHAFT] = p[WP_H2T] * p[WP_H2G] * 0.5 * float(drive_train["Freq1"]) ** 2 / h
    p[WP_DSHAFT] = float(drive_train["Dshaft"])
    p[WP_DAMP] = float(drive_train["DAMP"])
    p[WP_W0] = float(drive_train["w0"])
    p[WP_FREEZE] = 1.0
    bad = [i for i in range(NWP) if not np.isfinite(p[i])]
    if bad:
        raise ValueError(f"{where}: non-finite parameter at columns {bad}")
    return p


def speed_curve(p: np.ndarray, pe: float) -> float:
    """WTTQA1 Pe -> speed reference characteristic (p1..p4 -> sp1..sp4, flat outside)."""
    return float(_piecewise4(pe, p[WP_P1], p[WP_SP1], p[WP_P2], p[WP_SP2], p[WP_P3], p[WP_SP3], p[WP_P4], p[WP_SP4]))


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
    w0 = speed_curve(p, p0)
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
    from .schema import CaseError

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
    p = wecc_parameters(tables, {c: chain["wtdta1"][c] for c in WTDTA1_COLUMNS}, line_z, where)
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


#: which states are memory slots (not dynamics: left out of linearisation)
STATE_MASK = np.array([True] * NWS + [False] * (NS_WECC - NWS))
