"""PettingZoo environments of the two-area systems: agents ``wind_farm`` (Delta Q_ref) and ``statcom``
(Delta V_ref) share the eq. (9) reward and both see the eq. (8) observation; and of the IEEE 39-bus system with
three farms (``ieee39_parallel_env``, ``ieee39_env``, ``ieee39_raw_env``): one agent per farm.

The factories every PettingZoo env ships: ``parallel_env(scenario="two_area_1", **kwargs)`` (a ``ParallelEnv``),
``env(...)`` (the AEC form, wrapped in PettingZoo's order-enforcing wrapper) and ``raw_env(...)`` (the AEC form
without it). The arguments are :class:`~wind_grid_envs.envs.grid_env.WindGridEnv`'s. Importing this module
registers ``WindGrid/TwoArea-v1`` and ``WindGrid/TwoAreaWeak-v1`` (and their ``-v0`` with uniform steps, and the
39-bus ids) with ``pettingzoo.register`` (PettingZoo 1.27+) as ``"parallel"`` and ``"aec"`` envs, once per
process. Needs the ``marl`` extra (PettingZoo).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from gymnasium import spaces

from .envs import UNIFORM_STEP
from .envs.core import OBS_LIMIT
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
        self._spaces(self.env.observation_space)

    def _spaces(self, obs_space: spaces.Box) -> None:
        """One observation and one action space object per agent (each seeds and samples on its own)."""
        self._obs = {a: spaces.Box(obs_space.low, obs_space.high, obs_space.shape, obs_space.dtype)
                     for a in self.possible_agents}  # fmt: skip
        self._act = {a: spaces.Box(-1.0, 1.0, (1,), np.float32) for a in self.possible_agents}

    def observation_space(self, agent: str) -> spaces.Box:
        if agent not in self._obs:
            raise KeyError(f"no agent {agent!r}; agents: {self.possible_agents}")
        return self._obs[agent]

    def action_space(self, agent: str) -> spaces.Box:
        if agent not in self._act:
            raise KeyError(f"no agent {agent!r}; agents: {self.possible_agents}")
        return self._act[agent]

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
        self.agents = list(self.possible_agents)
        return self._split(obs), {a: dict(info) for a in self.agents}

    def _split(self, obs: np.ndarray) -> dict:
        """Each agent's observation from the single env's (here every agent sees all of it)."""
        return {a: obs.copy() for a in self.agents}

    def step(self, actions: dict) -> tuple[dict, dict, dict, dict, dict]:
        if not self.agents:
            raise RuntimeError("step() called after the episode ended; call reset()")
        if set(actions) != set(self.agents):
            raise ValueError(f"step() needs one action per agent {self.agents}, got {sorted(actions, key=str)}")
        act = np.empty(len(self.possible_agents))
        for i, a in enumerate(self.possible_agents):
            v = np.asarray(actions[a], dtype=np.float64)
            if v.size != 1:
                raise ValueError(f"agent {a!r}: an action is one value (Box(-1, 1, (1,))), got shape {v.shape}")
            act[i] = v.reshape(-1)[0]
        obs, r, term, trunc, info = self.env.step(act)
        out = (
            self._split(obs),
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


class IEEE39ParallelEnv(WindGridParallelEnv):
    """One agent per wind farm of the IEEE 39-bus wind env (``WindGrid/IEEE39Wind-v0``; ``scenario=
    "ieee39_wind_random"`` for its random faults, with ``split``): agents ``farm_1``, ``farm_2``, ``farm_3``, each
    acting on its farm's Delta Q_ref (``Box(-1, 1, (1,))``) and observing its own farm's dV and dP and the two
    wide-area tie powers (dP_tie, dP_G10), each at t, t-1, t-2 (12 values, in the single env's scaling). They
    share the wide-area reward (a cooperative team, as independent learners would be trained)."""

    metadata = {"name": "wind_grid_ieee39_v0", "render_modes": ["human", "rgb_array"], "is_parallelizable": True}

    def __init__(self, scenario: str = "ieee39_wind", render_mode: str | None = None, **kwargs: Any) -> None:
        if kwargs.get("statcom"):
            raise ValueError("the 39-bus multi-agent env has one agent per farm; statcom=True is for the single-agent "
                             "env (gym.make('WindGrid/IEEE39Wind-v0', statcom=True))")  # fmt: skip
        self.env = WindGridEnv(scenario=scenario, render_mode=render_mode, **kwargs)
        if self.env.kind != "ieee39_wind":
            raise ValueError(f"the 39-bus multi-agent env needs an ieee39_wind scenario, got {scenario!r}")
        n = self.env.core.n_act
        self.possible_agents = [f"farm_{j + 1}" for j in range(n)]
        self.agents: list[str] = []
        self.render_mode = render_mode
        sig = list(self.env.core.sig_names)
        wide = [sig.index("p_tie"), sig.index("p_g10")]
        #: each agent's observation: the single env's entries of its farm's V and P, then the tie powers
        self.obs_index = {a: np.array([3 * s + lag for s in (2 * j, 2 * j + 1, *wide) for lag in range(3)])
                          for j, a in enumerate(self.possible_agents)}  # fmt: skip
        self._spaces(spaces.Box(-OBS_LIMIT, OBS_LIMIT, (12,), np.float32))

    def _split(self, obs: np.ndarray) -> dict:
        return {a: obs[self.obs_index[a]].copy() for a in self.agents}


def ieee39_parallel_env(scenario: str = "ieee39_wind", **kwargs: Any) -> IEEE39ParallelEnv:
    """The 39-bus env with one agent per farm, a ``ParallelEnv``."""
    return IEEE39ParallelEnv(scenario=scenario, **kwargs)


def ieee39_raw_env(scenario: str = "ieee39_wind", **kwargs: Any) -> Any:
    """The 39-bus multi-agent env in PettingZoo's AEC form (farm_1 first), unwrapped."""
    return _conversions.parallel_to_aec_wrapper(ieee39_parallel_env(scenario, **kwargs))


def ieee39_env(scenario: str = "ieee39_wind", **kwargs: Any) -> Any:
    """The 39-bus AEC env in PettingZoo's order-enforcing wrapper."""
    return _wrappers.OrderEnforcingWrapper(ieee39_raw_env(scenario, **kwargs))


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
#: PettingZoo registry ids -> their factories' arguments: the two-area ids as the Gymnasium ones (``-v1`` the
#: cases' step schedule, ``-v0`` uniform steps; wind_grid_envs.envs), the 39-bus ids ``-v0`` only
PZ_IDS = {"WindGrid/TwoArea-v1": {"scenario": "two_area_1"}, "WindGrid/TwoAreaWeak-v1": {"scenario": "two_area_2"},
          "WindGrid/TwoArea-v0": {"scenario": "two_area_1", **UNIFORM_STEP},
          "WindGrid/TwoAreaWeak-v0": {"scenario": "two_area_2", **UNIFORM_STEP},
          "WindGrid/IEEE39Wind-v0": {"scenario": "ieee39_wind"},
          "WindGrid/IEEE39WindRandom-v0": {"scenario": "ieee39_wind_random"}}  # fmt: skip
_ENTRY = {"parallel": "wind_grid_envs.marl:parallel_env", "aec": "wind_grid_envs.marl:env"}
_ENTRY_39 = {"parallel": "wind_grid_envs.marl:ieee39_parallel_env", "aec": "wind_grid_envs.marl:ieee39_env"}


def register() -> bool:
    """Register the two-area envs (``"parallel"`` and ``"aec"``) with ``pettingzoo.register`` where this
    PettingZoo has it (1.27+); returns whether it has. Idempotent: an id already registered with this module's
    entry point is left alone (PettingZoo warns "Overriding environment" on a second registration). Called
    when this module is imported."""
    reg = getattr(_pz, "register", None)
    if reg is None:
        return False
    for kind in _ENTRY:
        registry = getattr(_pz, f"{kind}_registry", {})
        for env_id, kwargs in PZ_IDS.items():
            entry = (_ENTRY_39 if kwargs["scenario"].startswith("ieee39") else _ENTRY)[kind]
            spec = registry.get(env_id)
            if spec is not None and spec.entry_point == entry and spec.kwargs == kwargs:
                continue
            reg(kind, env_id, entry_point=entry, kwargs=dict(kwargs))
    return True


register()

__all__ = ["AGENTS", "PZ_IDS", "IEEE39ParallelEnv", "WindGridParallelEnv", "env", "ieee39_env", "ieee39_parallel_env",
           "ieee39_raw_env", "parallel_env", "raw_env", "register"]  # fmt: skip
