"""WTDTA1: the two-mass drive train.

Source: WECC REMTF, "WECC Second Generation Wind Turbine Models" (2014), the WTGT_A drive-train block diagram;
PSS/E 34 Model Library, WTDTA1. Turbine and generator inertias 2Ht = 2 H Htfrac, 2Hg = 2 H (1 - Htfrac), the
shaft's stiffness and damping (Dshaft), the generator's damping DAMP. ANDES's reading (the validation case's):
the stiffness Kshaft = 2Ht 2Hg 0.5 Freq1^2 / H (so Freq1 is the undamped torsional frequency in rad/s) and the
twist integrator without an omega_base factor; the swing equations are in power over speed.
"""

from __future__ import annotations

from ...jit import njit
from .indices import WP_DAMP, WP_DSHAFT, WP_H2G, WP_H2T, WP_KSHAFT, WP_W0, WS_TSH, WS_WG, WS_WT

#: the case table's columns, as ANDES 2.0 reads WTDTA1 (total inertia, turbine fraction, first torsional frequency)
COLUMNS = ("H", "Htfrac", "Freq1", "Dshaft", "DAMP", "w0")


@njit
def wtdta1_derivs(x, o, p, pm, pe, dx):
    """2Ht dwt/dt = Pm/wt - Tshaft - D (wt - wg); 2Hg dwg/dt = -Pe/wg + Tshaft - DAMP (wg - w0) + D (wt - wg);
    dTshaft/dt = Kshaft (wt - wg)."""
    wt = x[o + WS_WT]
    wg = x[o + WS_WG]
    pd = p[WP_DSHAFT] * (wt - wg)
    dx[o + WS_WT] = (pm / wt - x[o + WS_TSH] - pd) / p[WP_H2T]
    dx[o + WS_WG] = (-pe / wg + x[o + WS_TSH] - p[WP_DAMP] * (wg - p[WP_W0]) + pd) / p[WP_H2G]
    dx[o + WS_TSH] = p[WP_KSHAFT] * (wt - wg)


def drive_train_parameters(row: dict) -> tuple[float, float, float, float, float, float]:
    """(2Ht, 2Hg, Kshaft, Dshaft, DAMP, w0) from a WTDTA1 row (:data:`COLUMNS`)."""
    h = float(row["H"])
    htfrac = float(row["Htfrac"])
    h2t = 2.0 * htfrac * h
    h2g = 2.0 * h * (1.0 - htfrac)
    return h2t, h2g, h2t * h2g * 0.5 * float(row["Freq1"]) ** 2 / h, float(row["Dshaft"]), float(row["DAMP"]), \
        float(row["w0"])  # fmt: skip
