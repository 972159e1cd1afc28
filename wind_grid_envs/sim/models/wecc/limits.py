"""The limiters, deadbands and characteristics of the WECC block diagrams, as compiled helpers (their conventions at
a bound are ANDES 2.0's, the chain's reference)."""

from __future__ import annotations

from ...jit import njit


@njit
def clip(v, lo, hi):
    return lo if v < lo else (hi if v > hi else v)


@njit
def hard_limit(v, lo, hi, tol):
    """Hard limiter with ANDES's convention at a bound (``equal=True``): a value on a bound, or within ``tol`` of
    it, is limited. ``tol`` is ``WP_KINK_TOL``: 0 in a simulation (the same values as a plain clip), positive
    for a linearisation, so that a limit engaged at the operating point stays engaged under the small
    perturbations (:func:`.chain.linearisation_parameters`)."""
    if v <= lo + tol:
        return lo
    if v >= hi - tol:
        return hi
    return v


@njit
def deadband(u, lo, hi):
    """Deadband type 1 (no offset jump): 0 inside [lo, hi], u - hi above, u - lo below."""
    if u > hi:
        return u - hi
    if u < lo:
        return u - lo
    return 0.0


@njit
def non_windup(dx, x, lo, hi):
    """Non-windup limit on an integrator or lag (as drawn in the WECC diagrams): no motion outward at a limit."""
    if x >= hi and dx > 0.0:
        return 0.0
    if x <= lo and dx < 0.0:
        return 0.0
    return dx


@njit
def piecewise4(u, x1, y1, x2, y2, x3, y3, x4, y4):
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
