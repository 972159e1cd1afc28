"""PettingZoo environments of the two-area systems: agents ``wind_farm`` (Delta Q_ref) and ``statcom``
(Delta V_ref) share the eq. (9) reward and both see the eq. (8) observation.

The factories every PettingZoo env ships: ``parallel_env(scenario="two_area_1", **kwargs)`` (a ``ParallelEnv``),
``env(...)`` (the AEC form, wrapped in PettingZoo's order-enforcing wrapper) and ``raw_env(...)`` (the AEC form
without it). The arguments are :class:`~wind_grid_envs.envs.grid_env.WindGridEnv`'s. Importing this module
registers ``WindGrid/TwoArea-v0`` and ``WindGrid/TwoAreaWeak-v0`` with ``pettingzoo.register`` (PettingZoo 1.27+)
as ``"parallel"`` and ``"aec"`` envs, once per process. Needs the ``marl`` extra (PettingZoo).
"""

from __future__ import annotations

import functools
import warnings
from typing import Any

import numpy as np
from gymnasium import spaces

from .envs.grid_env import RESET_OPTIONS, WindGridEnv
from .optional import require

_pz = require("pettingzoo", "wind_grid_envs.marl")
_conversions = require("pettingzoo.utils.conversions", "wind_grid_envs.marl")
_wrappers = require("pettingzoo.utils.wrappers", "wind_grid_envs.marl")
ParallelEnv = _pz.ParallelEnv

AGENTS = ("wind_farm", "statcom")


class WindGridParallelEnv(ParallelEnv):
    """Two agents on one :class:`~wind_grid_envs.envs.grid_env.WindGridEnv` (two-area scenarios only)."""

    metadata = {"name": "wind_grid_two_area_v0", "render_modes": ["human", "rgb_array"], "is_parallelizable": True}

    def __init__(self, scenario: str = "two_area_1", render_mode: str | None = None, **kwargs: Any) -> None:
        self.env = WindGridEnv(scenario=scenario, render_mode=render_mode, **kwargs)
        if self.env.core.n_act != 2:  # a farm agent and a STATCOM agent
            raise ValueError("the multi-agent env needs a two-area scenario with a STATCOM")
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self.render_mode = render_mode
        self._obs_space = self.env.observation_space
        self._act_space = spaces.Box(-1.0, 1.0, (1,), np.float32)

    @functools.cache  # noqa: B019  (PettingZoo's documented pattern)
    def observation_space(self, agent: str) -> spaces.Box:
        return self._obs_space

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> spaces.Box:
        return self._act_space

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        """Reset; ``options`` as the single env's (``scenario_index``). PettingZoo's API test passes an arbitrary
        key to check that ``options`` is accepted, so a key the env does not know is named in a warning and
        dropped here, where the single-agent env refuses it."""
        options = dict(options or {})
        unknown = sorted(set(options) - set(RESET_OPTIONS), key=str)
        if unknown:
            warnings.warn(f"reset option(s) {', '.join(map(repr, unknown))} not used; known: "
                          f"{', '.join(RESET_OPTIONS)}", stacklevel=2)  # fmt: skip
            options = {k: v for k, v in options.items() if k in RESET_OPTIONS}
        obs, info = self.env.reset(seed=seed, options=options)
        self.agents = list(AGENTS)
        return {a: obs.copy() for a in self.agents}, {a: dict(info) for a in self.agents}

    def step(self, actions: dict) -> tuple[dict, dict, dict, dict, dict]:
        if not self.agents:
            raise RuntimeError("step() called after the episode ended; call reset()")
        act = np.array([np.asarray(actions[a], dtype=np.float64).reshape(-1)[0] for a in AGENTS])
        obs, r, term, trunc, info = self.env.step(act)
        out = (
            {a: obs.copy() for a in self.agents},
            {a: r for a in self.agents},
            {a: term for a in self.agents},
            {a: trunc for a in self.agents},
            {a: dict(info) for a in self.agents},
        )
        if term or trunc:
            self.agents = []
        return out

    def render(self) -> np.ndarray | None:
        return self.env.render()

    def close(self) -> None:
        self.env.close()


def parallel_env(scenario: str = "two_area_1", **kwargs: Any) -> WindGridParallelEnv:
    """The two-agent ``ParallelEnv`` (PettingZoo convention)."""
    return WindGridParallelEnv(scenario=scenario, **kwargs)


def raw_env(scenario: str = "two_area_1", **kwargs: Any) -> Any:
    """The two-agent env in PettingZoo's AEC form (agents act in turn, ``wind_farm`` first), unwrapped."""
    return _conversions.parallel_to_aec_wrapper(parallel_env(scenario, **kwargs))


def env(scenario: str = "two_area_1", **kwargs: Any) -> Any:
    """The AEC env in PettingZoo's order-enforcing wrapper (``reset`` before ``step``, ...), as ``make`` gives."""
    return _wrappers.OrderEnforcingWrapper(raw_env(scenario, **kwargs))


#: PettingZoo registry ids -> scenario
PZ_IDS = {"WindGrid/TwoArea-v0": "two_area_1", "WindGrid/TwoAreaWeak-v0": "two_area_2"}
_ENTRY = {"parallel": "wind_grid_envs.marl:parallel_env", "aec": "wind_grid_envs.marl:env"}


def register() -> bool:
    """Register the two-area envs (``"parallel"`` and ``"aec"``) with ``pettingzoo.register`` where this
    PettingZoo has it (1.27+); returns whether it has. Idempotent: an id already registered with this module's
    entry point is left alone (PettingZoo warns "Overriding environment" on a second registration). Called
    when this module is imported."""
    reg = getattr(_pz, "register", None)
    if reg is None:
        return False
    for kind, entry in _ENTRY.items():
        registry = getattr(_pz, f"{kind}_registry", {})
        for env_id, scen in PZ_IDS.items():
            spec = registry.get(env_id)
            if spec is not None and spec.entry_point == entry and spec.kwargs == {"scenario": scen}:
                continue
            reg(kind, env_id, entry_point=entry, kwargs={"scenario": scen})
    return True


register()

__all__ = ["AGENTS", "PZ_IDS", "WindGridParallelEnv", "env", "parallel_env", "raw_env", "register"]
