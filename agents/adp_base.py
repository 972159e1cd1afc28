"""Shared machinery of the online ADP agents (GrHDP, direct HDP): spaces, schedule, trials, checkpoints.

Agents use the Gymnasium API only: Box observations in, Box actions out (any dimensions). The action net's
bipolar outputs u in (-1, 1) are mapped linearly onto the action Box.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from pathlib import Path

import numpy as np
from gymnasium import spaces

from . import adp_kernel as K
from .atomic_write import write_atomic

FORMAT = "wind_grid_envs.adp"
FORMAT_VERSION = 1


class CheckpointError(ValueError):
    """A checkpoint is corrupt, truncated, of another algorithm or of an incompatible format version."""


class ADPAgent:
    """Base of :class:`~agents.grhdp.GrHDP` and :class:`~agents.hdp.HDP` (see their docstrings for the arguments).

    Online use (the paper's deployment): ``reset_trial()`` at the start of a trial, then every control step
    ``action = agent.step(obs, reward, terminated)``, which adapts the networks with the latest reward and returns
    the next action. Trial 1 starts from random weights; later trials carry them on (paper Sec. III-C).
    """

    algorithm = "adp"
    uses_reference = False

    def __init__(
        self,
        env=None,
        *,
        observation_space: spaces.Space | None = None,
        action_space: spaces.Space | None = None,
        n_hidden: int = 6,
        alpha: float = 0.95,
        lr_action: float = 0.3,
        lr_critic: float = 0.3,
        lr_reference: float = 0.3,
        lr_final: float = 0.001,
        lr_decay: float = 0.05,
        lr_decay_every: int = 5,
        n_action_iters: int = 150,
        n_critic_iters: int = 120,
        n_reference_iters: int = 100,
        tol_action: float = 0.005,
        tol_critic: float = 0.05,
        tol_reference: float = 0.05,
        init_range: float = 0.5,
        max_weight: float = 10.0,
        reward_scale: float = 1.0,
        seed: int | None = None,
    ):
        self.env = env
        obs_space = observation_space if observation_space is not None else getattr(env, "observation_space", None)
        act_space = action_space if action_space is not None else getattr(env, "action_space", None)
        for name, sp in (("observation", obs_space), ("action", act_space)):
            if not isinstance(sp, spaces.Box):
                raise TypeError(f"{type(self).__name__} needs a Box {name} space, got {sp!r}")
        self.observation_space, self.action_space = obs_space, act_space
        self.hp = dict(n_hidden=int(n_hidden), alpha=float(alpha), lr_action=float(lr_action),
                       lr_critic=float(lr_critic), lr_reference=float(lr_reference), lr_final=float(lr_final),
                       lr_decay=float(lr_decay), lr_decay_every=int(lr_decay_every),
                       n_action_iters=int(n_action_iters), n_critic_iters=int(n_critic_iters),
                       n_reference_iters=int(n_reference_iters), tol_action=float(tol_action),
                       tol_critic=float(tol_critic), tol_reference=float(tol_reference),
                       init_range=float(init_range), max_weight=float(max_weight),
                       reward_scale=float(reward_scale), seed=seed)  # fmt: skip
        for k, v in self.hp.items():
            if k != "seed" and not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{k} must be a finite non-negative number, got {v!r}")
        if self.hp["n_hidden"] < 1 or self.hp["lr_decay_every"] < 1:
            raise ValueError("n_hidden and lr_decay_every must be >= 1")
        self.nx = int(np.prod(obs_space.shape))
        self.m = int(np.prod(act_space.shape))
        low, high = np.asarray(act_space.low, float).ravel(), np.asarray(act_space.high, float).ravel()
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise ValueError("the action Box must be bounded")
        self._a_mid, self._a_half = (high + low) / 2.0, (high - low) / 2.0
        self.rng = np.random.default_rng(seed)
        nh, r0 = self.hp["n_hidden"], self.hp["init_range"]
        nc_in = self.nx + self.m + (1 if self.uses_reference else 0)

        def init(shape):
            return np.ascontiguousarray(self.rng.uniform(-r0, r0, shape))

        self.w = {
            "wa1": init((nh, self.nx + 1)), "wa2": init((self.m, nh + 1)),
            "wf1": init((nh, self.nx + self.m + 1)), "wf2": init((1, nh + 1)),
            "wc1": init((nh, nc_in + 1)), "wc2": init((1, nh + 1)),
        }  # fmt: skip
        self.num_timesteps = 0  # drives the learning-rate schedule
        self.trial = 0
        self._j_prev = 0.0
        self._started = False
        self.last_counts = np.zeros(3, np.int64)
        self.weight_history: list[np.ndarray] = []

    # -- schedule ----------------------------------------------------------------------------------------------
    def learning_rates(self) -> tuple[float, float, float]:
        """(action, reference, critic) rates: start values lowered by ``lr_decay`` every ``lr_decay_every``
        steps down to ``lr_final`` (Si & Wang 2001; He, Ni & Fu 2012)."""
        k = self.num_timesteps // self.hp["lr_decay_every"]
        dec = self.hp["lr_decay"] * k
        f = self.hp["lr_final"]
        return (max(self.hp["lr_action"] - dec, f), max(self.hp["lr_reference"] - dec, f),
                max(self.hp["lr_critic"] - dec, f))  # fmt: skip

    # -- online controller -------------------------------------------------------------------------------------
    def reset_trial(self) -> None:
        """Start a new trial; the weights carry on (trial 1 uses the initial random weights)."""
        self.trial += 1
        self._j_prev = 0.0
        self._started = False

    def _x(self, obs) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64).ravel()
        if x.shape[0] != self.nx:
            raise ValueError(f"observation must have {self.nx} elements, got {np.shape(obs)}")
        if not np.all(np.isfinite(x)):
            raise ValueError("observation contains non-finite values")
        return np.ascontiguousarray(x)

    def _to_action(self, u: np.ndarray) -> np.ndarray:
        return (self._a_mid + self._a_half * u).astype(self.action_space.dtype).reshape(self.action_space.shape)

    def step(self, obs, reward: float = 0.0, terminated: bool = False) -> np.ndarray:
        """Adapt with the reward of the last transition and return the next action (paper Fig. 6)."""
        x = self._x(obs)
        if not np.isfinite(reward):
            raise ValueError(f"reward must be finite, got {reward!r}")
        w = self.w
        if not self._started:
            u, _, j = K.evaluate(w["wa1"], w["wa2"], w["wf1"], w["wf2"], w["wc1"], w["wc2"], x, self.uses_reference)
            self._j_prev = float(j)
            self._started = True
            return self._to_action(u)
        la, lf, lc = self.learning_rates()
        hp = self.hp
        r = float(reward) * hp["reward_scale"]
        j, u = K.adapt(w["wa1"], w["wa2"], w["wf1"], w["wf2"], w["wc1"], w["wc2"], x, r, self._j_prev,
                       bool(terminated), self.uses_reference, hp["alpha"], 0.0, la, lf, lc, hp["n_action_iters"],
                       hp["n_reference_iters"], hp["n_critic_iters"], hp["tol_action"], hp["tol_reference"],
                       hp["tol_critic"], hp["max_weight"], self.last_counts)  # fmt: skip
        self._j_prev = float(j)
        self.num_timesteps += 1
        return self._to_action(u)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """SB3-style action without learning: (action, None)."""
        u = K.act(self.w["wa1"], self.w["wa2"], self._x(observation))
        return self._to_action(u), None

    # -- training loop -----------------------------------------------------------------------------------------
    def learn(self, total_timesteps: int, callback=None, progress_bar: bool = False, record_weights: bool = False):
        """Run the online controller on ``self.env`` for ``total_timesteps`` control steps, one trial per episode.

        ``callback(locals_dict) -> bool`` is called every step; returning False stops. Returns self.
        """
        if self.env is None:
            raise ValueError("learn() needs an env")
        bar = None
        if progress_bar:
            from tqdm import tqdm

            bar = tqdm(total=int(total_timesteps))
        done, steps = True, 0
        obs, reward, term = None, 0.0, False
        while steps < total_timesteps:
            if done:
                obs, _ = self.env.reset(seed=None if self.hp["seed"] is None else int(self.hp["seed"]) + self.trial)
                self.reset_trial()
                reward, term = 0.0, False
            action = self.step(obs, reward, term)
            if record_weights:
                self.weight_history.append(self.w["wa1"][0].copy())
            obs, reward, term, trunc, _ = self.env.step(action)
            done = bool(term or trunc)
            if done:
                self.step(obs, reward, term)  # learn from the final transition
            steps += 1
            if bar is not None:
                bar.update(1)
            if callback is not None and callback(locals()) is False:
                break
        if bar is not None:
            bar.close()
        return self

    # -- checkpoints -------------------------------------------------------------------------------------------
    def _state(self) -> dict:
        return {
            "format": FORMAT, "version": FORMAT_VERSION, "algorithm": self.algorithm, "hp": self.hp,
            "nx": self.nx, "m": self.m, "num_timesteps": self.num_timesteps, "trial": self.trial,
            "j_prev": self._j_prev, "started": self._started,
            "rng": self.rng.bit_generator.state,
            "action_low": np.asarray(self.action_space.low).tolist(),
            "action_high": np.asarray(self.action_space.high).tolist(),
            "obs_shape": list(self.observation_space.shape), "act_shape": list(self.action_space.shape),
        }  # fmt: skip

    def save(self, path: str | os.PathLike) -> None:
        """Write weights, schedule and trial state atomically (temporary file, fsync, rename), with a checksum."""
        buf = io.BytesIO()
        np.savez(buf, **self.w)
        payload = buf.getvalue()
        meta = self._state()
        meta["sha256"] = hashlib.sha256(payload).hexdigest()
        head = json.dumps(meta).encode()
        blob = len(head).to_bytes(8, "little") + head + payload
        write_atomic(path, blob)

    @classmethod
    def load(cls, path: str | os.PathLike, env=None):
        """Load a checkpoint written by :meth:`save`; raises :class:`CheckpointError` on any inconsistency."""
        try:
            blob = Path(path).read_bytes()
        except OSError as exc:
            raise CheckpointError(f"cannot read checkpoint {path}: {exc}") from exc
        try:
            n = int.from_bytes(blob[:8], "little")
            if not 0 < n < len(blob):
                raise ValueError("bad header length")
            meta = json.loads(blob[8 : 8 + n].decode())
            payload = blob[8 + n :]
        except (ValueError, UnicodeDecodeError) as exc:
            raise CheckpointError(f"checkpoint {path} is corrupt or truncated ({exc})") from None
        if meta.get("format") != FORMAT:
            raise CheckpointError(f"{path} is not a {FORMAT} checkpoint")
        if meta.get("version") != FORMAT_VERSION:
            raise CheckpointError(f"{path} has format version {meta.get('version')}, this code reads {FORMAT_VERSION}")
        if meta.get("algorithm") != cls.algorithm:
            raise CheckpointError(f"{path} holds a {meta.get('algorithm')} agent, not {cls.algorithm}")
        if hashlib.sha256(payload).hexdigest() != meta.get("sha256"):
            raise CheckpointError(f"checkpoint {path} is corrupt (checksum mismatch)")
        with np.load(io.BytesIO(payload)) as z:
            w = {k: np.ascontiguousarray(z[k]) for k in z.files}
        obs_space = spaces.Box(-np.inf, np.inf, tuple(meta["obs_shape"]), np.float32)
        act_space = spaces.Box(np.array(meta["action_low"], np.float32), np.array(meta["action_high"], np.float32),
                               tuple(meta["act_shape"]), np.float32)  # fmt: skip
        hp = dict(meta["hp"])
        agent = cls(env, observation_space=env.observation_space if env is not None else obs_space,
                    action_space=env.action_space if env is not None else act_space, **hp)  # fmt: skip
        agent.w = w
        agent.num_timesteps = int(meta["num_timesteps"])
        agent.trial = int(meta["trial"])
        agent._j_prev = float(meta["j_prev"])
        agent._started = bool(meta["started"])
        agent.rng.bit_generator.state = meta["rng"]
        return agent
