"""PIBaseline: the regular PI loops alone, i.e. a zero supplementary action."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from .atomic_write import write_atomic


class PIBaseline:
    """Zero supplementary action (the PI controllers of the DFIG and the STATCOM act alone), with the agents'
    interface (``step``, ``predict``, ``reset_trial``, ``learn``, ``save``, ``load``)."""

    algorithm = "pi"

    def __init__(self, env=None, *, action_space: spaces.Space | None = None, **_ignored):
        sp = action_space if action_space is not None else getattr(env, "action_space", None)
        if not isinstance(sp, spaces.Box):
            raise TypeError(f"PIBaseline needs a Box action space, got {sp!r}")
        self.env, self.action_space = env, sp
        self._zero = np.clip(np.zeros(sp.shape, sp.dtype), sp.low, sp.high)

    def reset_trial(self) -> None:
        pass

    def step(self, obs, reward: float = 0.0, terminated: bool = False) -> np.ndarray:
        return self._zero.copy()

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        return self._zero.copy(), None

    def learn(self, total_timesteps: int, callback=None, progress_bar: bool = False):
        return self

    def save(self, path) -> None:
        import json

        meta = {"format": "wind_grid_envs.pi", "version": 1, "shape": list(self.action_space.shape)}
        write_atomic(path, json.dumps(meta).encode())

    @classmethod
    def load(cls, path, env=None):
        import json

        meta = json.loads(open(path).read())
        if meta.get("format") != "wind_grid_envs.pi" or meta.get("version") != 1:
            raise ValueError(f"{path} is not a version-1 PIBaseline checkpoint")
        sp = env.action_space if env is not None else spaces.Box(-1, 1, tuple(meta["shape"]), np.float32)
        return cls(env, action_space=sp)
