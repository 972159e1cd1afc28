"""Native batched vector env: ``gym.make_vec(id, num_envs=N)`` steps all N systems in one engine call."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .core import EnvCore, NonFiniteActionError
from .grid_env import WindGridEnv, check_reset_options


class WindGridVectorEnv(VectorEnv):
    """N copies of :class:`WindGridEnv` (same arguments) in one batched simulation.

    Sub-env i behaves exactly as a single env reset with seed ``seed + i``, and after every autoreset as a single
    env reset then: same scenario sampling, noise and trajectory (tests/test_envs.py checks it). Autoreset modes
    NEXT_STEP (default) and SAME_STEP follow Gymnasium 1.x's conventions: ``info`` holds one array per key with
    its ``_key`` mask; on a NEXT_STEP reset step a reset slot's entries describe its reset state; SAME_STEP adds
    ``info["final_obs"]`` and ``info["final_info"]`` (a dict of arrays with masks, as SyncVectorEnv's).
    """

    def __init__(
        self,
        num_envs: int = 1,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        **kwargs: Any,
    ) -> None:
        """:param num_envs: number of sub-envs. :param autoreset_mode: NEXT_STEP or SAME_STEP.
        :param max_episode_steps: truncate episodes after this many steps if that is before the env's own end
            (``gym.make_vec`` passes the registered value). :param kwargs: :class:`WindGridEnv` arguments."""
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if max_episode_steps is not None and (
            isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, (int, np.integer))
            or max_episode_steps < 1
        ):  # fmt: skip
            raise ValueError(f"max_episode_steps must be a positive integer or None, got {max_episode_steps!r}")
        if kwargs.get("oracle_state"):
            raise ValueError("oracle_state is a single-env option (gym.make); the vector env does not provide it")
        self.num_envs = int(num_envs)
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        if self.autoreset_mode == AutoresetMode.DISABLED:
            raise ValueError("autoreset_mode DISABLED is not supported; use NEXT_STEP or SAME_STEP")
        self.metadata = {"autoreset_mode": self.autoreset_mode, "render_modes": []}
        # one template env per slot (scenario sampling, RNG and spaces); their own simulations stay unused
        self.envs = [WindGridEnv(**kwargs) for _ in range(self.num_envs)]
        t = self.envs[0]
        self.kind = t.kind
        self.task = t.task  # the env family's published spec (tasks.py)
        self.single_action_space = t.action_space
        self.single_observation_space = t.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        c = t.core
        self.core = EnvCore([e.scenario.system() for e in self.envs], [e.scenario.events() for e in self.envs],
                            t.kind, c.t_start, c.t_end, c.dt, c.sim.h, c.dq_max, c.dv_max, c.delay, c.noise_std,
                            max_topologies=4, coarse_step_multiple=c.sim.coarse_step_multiple,
                            event_window_s=c.sim.event_window_s)  # fmt: skip
        if max_episode_steps is not None:  # the TimeLimit of a single env, applied by the core's truncation
            self.core.n_steps = min(self.core.n_steps, int(max_episode_steps))
        self._autoreset = np.zeros(self.num_envs, bool)
        self._rngs = [np.random.default_rng() for _ in range(self.num_envs)]

    def _reset_slots(self, idx, seeds=None, indices=None) -> None:
        for j, i in enumerate(idx):
            e = self.envs[i]
            seed = None if seeds is None else seeds[j]
            gym.Env.reset(e, seed=seed)
            self._rngs[i] = np.random.default_rng(e.np_random.integers(2**63))
            scen = e.draw_scenario(None if indices is None else indices[j])
            if scen is not None:
                self.core.sim.replace_system(i, scen.system(), scen.events())
                e.scenario = scen
        self.core.reset(idx)

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        """Reset every sub-env: sub-env i with ``seed + i`` (an int) or ``seed[i]`` (a list of ``num_envs``).

        ``options={"scenario_index": k}`` (random envs): every sub-env takes the k-th scenario of the split, or
        sub-env i the ``k[i]``-th with a list of ``num_envs`` indices (None: drawn as usual).
        """
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed: got a list of {len(seeds)} seeds for {n} sub-envs")
        index = check_reset_options(options).get("scenario_index")
        if isinstance(index, (list, tuple, np.ndarray)):
            indices = list(index)
            if len(indices) != n:
                raise ValueError(f"options['scenario_index']: got {len(indices)} indices for {n} sub-envs")
        else:
            indices = [index] * n
        for k in {k for k in indices if k is not None}:  # check every index before any slot changes
            self.envs[0].draw_scenario(k)  # an indexed pick draws nothing at random
        self._reset_slots(np.arange(n), seeds, indices)
        self._autoreset[:] = False
        infos = self._infos(self.core.ref.copy(), np.zeros(n, bool), [""] * n, np.zeros(n, np.int64))
        infos["scenario"] = np.array([e.scenario.name for e in self.envs], dtype=object)
        return self.core.observation(), _with_masks(infos, np.ones(n, bool))

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        raw = np.asarray(actions)
        n, n_act = self.action_space.shape
        if raw.dtype.kind not in "fiu":  # complex, bool, object, str
            raise ValueError(f"actions must be real numbers, got dtype {raw.dtype}")
        if raw.shape != (n, n_act) and not (n_act == 1 and raw.shape == (n,)):
            raise ValueError(f"actions must have shape {(n, n_act)} (the action space's), got {raw.shape}")
        a = raw.astype(np.float64).reshape(n, n_act)
        if not np.isfinite(a).all():  # before any slot is reset (the compiled step checks again)
            i, k = np.argwhere(~np.isfinite(a))[0]
            raise NonFiniteActionError(int(i), int(k), float(a[i, k]))
        resetting = self.autoreset_mode == AutoresetMode.NEXT_STEP and self._autoreset.any()
        if resetting:
            idx = np.nonzero(self._autoreset)[0]
            self._reset_slots(idx)
            # the step below draws the reset slots' measurement noise too; the slots take no step, so their noise
            # streams are put back afterwards (their next step then draws what a single env's first step would)
            rng_states = [self._rngs[i].bit_generator.state for i in idx]
        obs, rew, term, trunc, meas, reasons, clipped = self.core.step(a, self._rngs)
        if resetting:
            rew[idx] = 0.0
            term[idx] = False
            trunc[idx] = False
            # the reset slots took no step: put them back to their reset state, and report that state
            self.core.reset(idx)
            obs[idx] = self.core.last_obs[idx]
            meas[idx] = self.core.ref[idx]
            clipped[idx] = 0
            for i, st in zip(idx, rng_states, strict=True):
                self._rngs[i].bit_generator.state = st
        infos = self._infos(meas, term, reasons, clipped)
        done = term | trunc
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            idx = np.nonzero(done)[0]
            final_obs = np.empty(self.num_envs, dtype=object)  # one observation array per finished slot
            for i in idx:
                final_obs[i] = obs[i].copy()
            infos["final_obs"] = final_obs
            infos["_final_obs"] = done.copy()
            # the finished slots' last info, as SyncVectorEnv batches it: one array per key, masked by ``done``
            infos["final_info"] = _with_masks({k: v.copy() for k, v in infos.items() if not k.startswith("_")
                                               and k != "final_obs"}, done)  # fmt: skip
            infos["_final_info"] = done.copy()
            self._reset_slots(idx)
            obs[idx] = self.core.last_obs[idx]
        self._autoreset = done
        return obs, rew, term, trunc, _with_masks(infos, np.ones(self.num_envs, bool))

    def _infos(self, meas, term, reasons, clipped) -> dict:
        """The single env's ``info`` keys as arrays over the batch (computed column-wise, same formulas)."""
        core = self.core
        m = meas
        base = core.sim.systems[0].case.base_mva
        infos: dict = {"t": core.t_start + core.k * core.dt}
        infos.update(core.task.infos(core, m, base))
        infos["clipped"] = clipped
        for i, key in enumerate(core.task.action_keys[: core.n_act]):
            infos[key] = core.applied[:, i] * core.act_scale[i]
        infos["reason"] = np.array([reasons[i] if term[i] else "" for i in range(self.num_envs)], dtype=object)
        return infos


def _with_masks(infos: dict, mask: np.ndarray) -> dict:
    """``infos`` with Gymnasium's ``_key`` mask beside every key that has none (``mask``: the slots it holds; one
    read-only array shared by this call's keys, new at every call)."""
    mask = mask.copy()
    mask.flags.writeable = False
    for k in [k for k in infos if not k.startswith("_") and f"_{k}" not in infos]:
        infos[f"_{k}"] = mask
    return infos


__all__ = ["WindGridVectorEnv"]
