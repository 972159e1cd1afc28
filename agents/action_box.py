"""The agents' map from their [-1, 1] action units onto an env's bounded action Box (shared by every agent)."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces


def box_mid_half(action_space: spaces.Box) -> tuple[np.ndarray, np.ndarray]:
    """(mid, half-range) of a bounded Box, flattened, so that ``mid + half * u`` maps u in [-1, 1] onto it;
    ``ValueError`` for an unbounded Box."""
    low, high = np.asarray(action_space.low, float).ravel(), np.asarray(action_space.high, float).ravel()
    if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
        raise ValueError("the action Box must be bounded")
    return (high + low) / 2.0, (high - low) / 2.0


__all__ = ["box_mid_half"]
