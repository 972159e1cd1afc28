"""WTPTA1: the pitch controller.

Source: WECC REMTF, "WECC Second Generation Wind Turbine Models" (2014), the WTGP_A block diagram; PSS/E 34 Model
Library, WTPTA1: a PI on the speed error (Kpw, Kiw, with Kcc times the power error added) and a PI on the power
error Pord - Pref (Kpc, Kic), each non-windup within thmin/thmax, their sum through the lag Tp with rate limits
dthmin/dthmax and non-windup limits thmin/thmax: the pitch angle, degrees.
"""

from __future__ import annotations

from ...jit import njit
from .indices import (
    WP_DTHMAX,
    WP_DTHMIN,
    WP_KCC,
    WP_KIC,
    WP_KIW,
    WP_KPC,
    WP_KPW,
    WP_THMAX,
    WP_THMIN,
    WP_TP_PT,
    WP_WREF0,
    WS_PORD,
    WS_THETA,
    WS_TPIC,
    WS_TPIW,
    WS_WT,
)
from .limits import clip, hard_limit, non_windup

COLUMNS = {"Kiw": WP_KIW, "Kpw": WP_KPW, "Kic": WP_KIC, "Kpc": WP_KPC, "Kcc": WP_KCC, "Tp": WP_TP_PT,
           "thmax": WP_THMAX, "thmin": WP_THMIN, "dthmax": WP_DTHMAX, "dthmin": WP_DTHMIN}  # fmt: skip


@njit
def wtpta1_derivs(x, o, p, pref, tol, dx):
    """The two PIs' integrators and the pitch lag, for REECA1's P reference ``pref``."""
    perr_p = x[o + WS_PORD] - pref
    dx[o + WS_TPIC] = non_windup(p[WP_KIC] * perr_p, x[o + WS_TPIC], p[WP_THMIN], p[WP_THMAX])
    uw = p[WP_KCC] * perr_p + x[o + WS_WT] - p[WP_WREF0]
    dx[o + WS_TPIW] = non_windup(p[WP_KIW] * uw, x[o + WS_TPIW], p[WP_THMIN], p[WP_THMAX])
    pic = hard_limit(p[WP_KPC] * perr_p + x[o + WS_TPIC], p[WP_THMIN], p[WP_THMAX], tol)
    piw = hard_limit(p[WP_KPW] * uw + x[o + WS_TPIW], p[WP_THMIN], p[WP_THMAX], tol)
    dth = clip((piw + pic - x[o + WS_THETA]) / p[WP_TP_PT], p[WP_DTHMIN], p[WP_DTHMAX])
    dx[o + WS_THETA] = non_windup(dth, x[o + WS_THETA], p[WP_THMIN], p[WP_THMAX])


@njit
def wtpta1_clamp(x, o, p):
    x[o + WS_TPIC] = clip(x[o + WS_TPIC], p[WP_THMIN], p[WP_THMAX])
    x[o + WS_TPIW] = clip(x[o + WS_TPIW], p[WP_THMIN], p[WP_THMAX])
    x[o + WS_THETA] = clip(x[o + WS_THETA], p[WP_THMIN], p[WP_THMAX])
