"""WTTQA1: the torque controller, which sets REECA1's P reference.

Source: WECC REMTF, "WECC Second Generation Wind Turbine Models" (2014), the WTGQ_A block diagram; PSS/E 34 Model
Library, WTTQA1: the Pe -> speed reference curve (p1..p4, sp1..sp4) through the lag Twref, the electrical power
filter Tp, and a PI (Kpp, Kip, non-windup within Temin/Temax) on the speed error (Tflag = 0) or the power error
(Tflag = 1); Pref = T_e w_g. ANDES's reading: a Temax below the initial torque command is raised to it at
initialisation (:func:`.chain.wecc_steady_state`); the PI is not frozen in a voltage dip (ANDES's docstring says
so too).
"""

from __future__ import annotations

import numpy as np

from ...jit import njit
from .indices import (
    WP_KINK_TOL,
    WP_KIP,
    WP_KPP,
    WP_P1,
    WP_P2,
    WP_P3,
    WP_P4,
    WP_PREF0,
    WP_SP1,
    WP_SP2,
    WP_SP3,
    WP_SP4,
    WP_TEMAX,
    WP_TEMIN,
    WP_TFLAG,
    WP_TP_TQ,
    WP_TWREF,
    WS_QPF,
    WS_QPI,
    WS_WG,
    WS_WREF,
)
from .limits import clip, hard_limit, non_windup, piecewise4

COLUMNS = {"Kip": WP_KIP, "Kpp": WP_KPP, "Tp": WP_TP_TQ, "Twref": WP_TWREF, "Temax": WP_TEMAX,
           "Temin": WP_TEMIN, "Tflag": WP_TFLAG, "p1": WP_P1, "sp1": WP_SP1, "p2": WP_P2, "sp2": WP_SP2,
           "p3": WP_P3, "sp3": WP_SP3, "p4": WP_P4, "sp4": WP_SP4}  # fmt: skip


@njit
def torque_input(x, o, p, pe):
    """WTTQA1 torque-PI input: speed error w_ref - w_g (Tflag = 0) or power error (Pe - Pref0)/w_g (Tflag = 1)."""
    if p[WP_TFLAG] > 0.0:
        return (pe - p[WP_PREF0]) / x[o + WS_WG]
    return x[o + WS_WREF] - x[o + WS_WG]


@njit
def torque_command(x, o, p, pe):
    """The PI's limited output, the electrical torque command T_e (plant base)."""
    return hard_limit(p[WP_KPP] * torque_input(x, o, p, pe) + x[o + WS_QPI], p[WP_TEMIN], p[WP_TEMAX],
                      p[WP_KINK_TOL])  # fmt: skip


@njit
def wttqa1_derivs(x, o, p, pe, dx):
    dx[o + WS_QPF] = (pe - x[o + WS_QPF]) / p[WP_TP_TQ]
    fpe = piecewise4(x[o + WS_QPF], p[WP_P1], p[WP_SP1], p[WP_P2], p[WP_SP2], p[WP_P3], p[WP_SP3], p[WP_P4],
                     p[WP_SP4])  # fmt: skip
    dx[o + WS_WREF] = (fpe - x[o + WS_WREF]) / p[WP_TWREF]
    dx[o + WS_QPI] = non_windup(p[WP_KIP] * torque_input(x, o, p, pe), x[o + WS_QPI], p[WP_TEMIN], p[WP_TEMAX])


@njit
def wttqa1_clamp(x, o, p):
    x[o + WS_QPI] = clip(x[o + WS_QPI], p[WP_TEMIN], p[WP_TEMAX])


def speed_curve(p: np.ndarray, pe: float) -> float:
    """WTTQA1 Pe -> speed reference characteristic (p1..p4 -> sp1..sp4, flat outside)."""
    return float(piecewise4(pe, p[WP_P1], p[WP_SP1], p[WP_P2], p[WP_SP2], p[WP_P3], p[WP_SP3], p[WP_P4], p[WP_SP4]))
