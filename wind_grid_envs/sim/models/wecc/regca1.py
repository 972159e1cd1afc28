"""REGCA1 (PSLF/PowerWorld REGC_A): the renewable generator/converter interface, a current source.

Source: WECC Renewable Energy Modeling Task Force, "WECC Second Generation Wind Turbine Models" (2014), the REGC_A
block diagram; PSS/E 34 Model Library, REGCA1. Drawn blocks: the Iq and Ip command lags (Tg) with their rate
limits (Iqrmax/Iqrmin; Rrpwr on the recovery of Ip), the low-voltage power logic (LVPL: an Ip upper limit from the
voltage filtered by Tfltr, a non-windup limit on the Ip lag), the low-voltage active current gain (LVG, Lvpnt0 to
Lvpnt1) and the high-voltage reactive current management (Khv (V - Volim), Iqout >= Iolim). ANDES's reading where
the drawing leaves it open: the LVPL limit is a non-windup limit of the Ip lag; with LVG < 1 at the initial voltage
the command is offset so the converter starts in equilibrium (``WP_IP_OFFSET``).
"""

from __future__ import annotations

from ...jit import njit
from .indices import (
    WP_BRKPT,
    WP_IOLIM,
    WP_IP_OFFSET,
    WP_IQRMAX,
    WP_IQRMIN,
    WP_KHV,
    WP_KINK_TOL,
    WP_LVPL1,
    WP_LVPLSW,
    WP_LVPNT0,
    WP_LVPNT1,
    WP_RRPWR,
    WP_SRATIO,
    WP_TFLTR_GC,
    WP_TG,
    WP_VOLIM,
    WP_ZEROX,
    WS_IP,
    WS_IQ,
    WS_VLV,
)
from .limits import clip, non_windup

#: the case table's columns (PSS/E names) and their parameter columns
COLUMNS = {"Tg": WP_TG, "Rrpwr": WP_RRPWR, "Brkpt": WP_BRKPT, "Zerox": WP_ZEROX, "Lvpl1": WP_LVPL1,
           "Lvplsw": WP_LVPLSW, "Volim": WP_VOLIM, "Lvpnt1": WP_LVPNT1, "Lvpnt0": WP_LVPNT0, "Iolim": WP_IOLIM,
           "Tfltr": WP_TFLTR_GC, "Khv": WP_KHV, "Iqrmax": WP_IQRMAX, "Iqrmin": WP_IQRMIN}  # fmt: skip


@njit
def lvg_and_slope(v, p):
    """REGCA1 low-voltage active current management: the gain (0 below Lvpnt0, linear to 1 at Lvpnt1) and its
    slope d(gain)/dV."""
    if v <= p[WP_LVPNT0]:
        return 0.0, 0.0
    if v <= p[WP_LVPNT1] - p[WP_KINK_TOL]:  # linearised on the flat side at V = Lvpnt1, as ANDES's Jacobian is
        return (v - p[WP_LVPNT0]) / (p[WP_LVPNT1] - p[WP_LVPNT0]), 1.0 / (p[WP_LVPNT1] - p[WP_LVPNT0])
    return 1.0, 0.0


@njit
def lvg_gain(v, p):
    """The LVG gain alone (:func:`lvg_and_slope`)."""
    return lvg_and_slope(v, p)[0]


@njit
def iqout_and_slope(x, o, p, vm):
    """REGCA1 reactive output current Iqout = Iq - HVG, HVG = max(Khv (V - Volim), 0) (high-voltage reactive
    current management), Iqout >= Iolim, and its slope dIqout/dV."""
    hv = p[WP_KHV] * (vm - p[WP_VOLIM])
    iqo = x[o + WS_IQ] - (hv if hv > 0.0 else 0.0)
    diqo = -p[WP_KHV] if hv > 0.0 else 0.0
    if iqo < p[WP_IOLIM]:
        return p[WP_IOLIM], 0.0
    return iqo, diqo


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
    """REGCA1 output currents (Ipout, Iqout) at terminal voltage magnitude ``vm``: Ipout = Ip LVG(V), Iqout as
    :func:`iqout_and_slope`."""
    return x[o + WS_IP] * lvg_gain(vm, p), iqout_and_slope(x, o, p, vm)[0]


@njit
def wecc_current_jac(v, x, o, p):
    """Injected current (system pu) of the plant at terminal voltage ``v`` and its derivatives dI/dRe(V),
    dI/dIm(V), for the network's Newton iteration: I = c(|V|) V/|V| with c = (Ipout - j Iqout) S_n/S_base, the
    currents of :func:`regca1_currents`."""
    vm = abs(v)
    if vm < 1e-9:
        return 0j, 0j, 0j
    ip = x[o + WS_IP]
    lvg, dlvg = lvg_and_slope(vm, p)
    iqo, diqo = iqout_and_slope(x, o, p, vm)
    k = p[WP_SRATIO]
    c = complex(ip * lvg, -iqo) * k
    dc = complex(ip * dlvg, -diqo) * k
    inv = 1.0 / vm
    u = v * inv
    fa = inv - v.real * u * inv * inv
    fb = 1j * inv - v.imag * u * inv * inv
    return c * u, dc * (v.real * inv) * u + c * fa, dc * (v.imag * inv) * u + c * fb


@njit
def regca1_derivs(x, o, p, vm, ipcmd, iqcmd, dx):
    """The Ip and Iq lags (Tg; Ip under LVPL, non-windup, its rise rate-limited to Rrpwr; Iq within Iqrmin/Iqrmax)
    and the LVPL's voltage filter (Tfltr), for commands ``ipcmd``, ``iqcmd`` (REECA1's)."""
    dip_ = (ipcmd + p[WP_IP_OFFSET] - x[o + WS_IP]) / p[WP_TG]
    dip_ = min(dip_, p[WP_RRPWR])
    dx[o + WS_IP] = non_windup(dip_, x[o + WS_IP], -9999.0, lvpl_limit(x[o + WS_VLV], p))
    diq = (iqcmd - x[o + WS_IQ]) / p[WP_TG]
    dx[o + WS_IQ] = clip(diq, p[WP_IQRMIN], p[WP_IQRMAX])
    dx[o + WS_VLV] = (vm - x[o + WS_VLV]) / p[WP_TFLTR_GC]


@njit
def regca1_clamp(x, o, p):
    """Ip under the LVPL limit after a step (the limit can fall below Ip when the filtered voltage drops)."""
    x[o + WS_IP] = min(x[o + WS_IP], lvpl_limit(x[o + WS_VLV], p))
