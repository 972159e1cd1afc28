"""Control blocks shared by the families (compiled)."""

from __future__ import annotations

from ..jit import njit


@njit
def anti_windup(y, dy, lo, hi):
    """The derivative ``dy`` of a non-windup limited integrator or lag at ``y``: a state sitting on a limit does not
    integrate further outwards (IEEE Std 421.5-2016 Annex E.5)."""
    if (y >= hi and dy > 0.0) or (y <= lo and dy < 0.0):
        return 0.0
    return dy
