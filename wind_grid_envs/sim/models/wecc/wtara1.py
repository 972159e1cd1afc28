"""WTARA1: the simple aerodynamic model.

Source: WECC REMTF, "WECC Second Generation Wind Turbine Models" (2014), the WTGAR_A block; PSS/E 34 Model
Library, WTARA1: Pm = Pm0 - Ka theta (theta - theta0), the pitch angle theta in degrees.
"""

from __future__ import annotations

from ...jit import njit
from .indices import WP_KA, WP_PE0, WP_THETA0, WS_THETA

COLUMNS = {"Ka": WP_KA, "theta0": WP_THETA0}


@njit
def aero_power(x, o, p):
    """The turbine's mechanical power, plant base."""
    th = x[o + WS_THETA]
    return p[WP_PE0] - p[WP_KA] * th * (th - p[WP_THETA0])
