"""Control blocks shared by the families: the compiled ones, and the saturation curve fitted from its data."""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from .schema import CaseError


@njit
def anti_windup(y, dy, lo, hi):
    """The derivative ``dy`` of a non-windup limited integrator or lag at ``y``: a state sitting on a limit does not
    integrate further outwards (IEEE Std 421.5-2016 Annex E.5)."""
    if (y >= hi and dy > 0.0) or (y <= lo and dy < 0.0):
        return 0.0
    return dy


def reciprocal(a):
    """1 / a elementwise, 0 where a = 0 (a zero time constant: the block it divides is bypassed)."""
    return np.divide(1.0, a, out=np.zeros_like(a), where=a != 0)


def quad_saturation(e1: float, se1: float, e2: float, se2: float) -> tuple[float, float]:
    """Coefficients (A, B) of the PSS/E quadratic saturation Se(x) = B (x - A)^2 / x through (e1, se1), (e2, se2).

    As ANDES 2.0 ``ExcQuadSat``: a = sqrt(se1 e1 / (se2 e2)), A = e2 - (e1 - e2)/(a - 1),
    B = se2 e2 (a - 1)^2 / (e1 - e2)^2; se1 = 0 or se2 = 0 disables saturation (B = 0).
    """
    if se2 == 0.0:
        e2, se2 = e2 + 2.0, se2 + 2.0
    a = math.sqrt(se1 * e1 / (se2 * e2)) if e2 * se2 != 0 else 0.0
    if a == 0.0:
        return (e2 - (e1 - e2) / (a - 1.0)), 0.0
    if abs(a - 1.0) < 1e-12 or e1 == e2:
        raise CaseError(f"saturation points ({e1}, {se1}) and ({e2}, {se2}) give no quadratic curve")
    return e2 - (e1 - e2) / (a - 1.0), se2 * e2 * (a - 1.0) ** 2 / (e1 - e2) ** 2
