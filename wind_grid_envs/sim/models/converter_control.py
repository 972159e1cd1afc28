"""Pieces shared by the converter models (DFIG farm, STATCOM): the SRF-PLL and the anti-windup constant."""

from __future__ import annotations

from ..jit import njit


class DeviceInitError(RuntimeError):
    """A wind farm or STATCOM has no steady state at the requested operating point; the message names it."""


#: tracking time constant of the back-calculation anti-windup of every converter PI, s
T_AW = 0.02
#: PLL frequency-deviation limit, pu
DW_MAX = 0.2


@njit
def srf_pll(vq, vm, xi, kp, ki):
    """Synchronous-reference-frame PLL: phase detector vq / |V| (normalised, |V| floored at 0.05 pu), PI with its
    output clamped to +-DW_MAX and back-calculation anti-windup. Returns (dw, dxi/dt); d theta/dt = w_b dw."""
    vq_n = vq / max(vm, 0.05)
    dw_u = kp * vq_n + xi
    dw = min(max(dw_u, -DW_MAX), DW_MAX)
    return dw, ki * vq_n + (dw - dw_u) / T_AW
