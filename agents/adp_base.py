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

from . import adp_kernel
from .action_box import box_mid_half
from .adp_fused import adapt_fused, workspace_size
from .atomic_write import write_atomic
from .protocol import Protocol

FORMAT = "wind_grid_envs.adp"
FORMAT_VERSION = 2  # 2: networks without bias terms, per-trial schedule clock


#: observation / reward magnitude above which a trial counts as disturbed (``lr_clock="disturbance"``)
DISTURBANCE_TOL = 1e-6
_INT_PARAMS = ("n_hidden", "lr_decay_every", "n_action_iters", "n_critic_iters", "n_reference_iters")


class CheckpointError(ValueError):
    """A checkpoint is corrupt, truncated, of another algorithm or of an incompatible format version."""


class ADPAgent:
    """Base of :class:`~agents.grhdp.GrHDP` and :class:`~agents.hdp.HDP` (see their docstrings for the arguments
    and the published conventions they follow).

    Online use (the paper's deployment, Fig. 6): ``reset_trial()`` at the start of a trial, then every control
    step ``action = agent.step(obs, reward, terminated)``, which adapts the networks with the reward of the last
    transition and returns the next action. Trial 1 starts from random weights; later trials carry them on
    (paper Sec. III-C); the learning-rate schedule restarts with every trial.
    """

    algorithm = "adp"
    uses_reference = False
    #: the paper's protocol (Sec. III-C): trial 1 from random weights, trial 2 carries them on and is reported
    PROTOCOL = Protocol(trials=2, exploration="none", decision_dt_s=None)
    #: published defaults of the algorithm (the subclass's paper); ``None`` arguments take these
    PUBLISHED: dict = {}

    def __init__(
        self,
        env=None,
        *,
        observation_space: spaces.Space | None = None,
        action_space: spaces.Space | None = None,
        n_hidden: int | None = None,
        alpha: float | None = None,
        lr_action: float | None = None,
        lr_critic: float | None = None,
        lr_reference: float | None = None,
        lr_final: float | None = None,
        lr_decay: float | None = None,
        lr_decay_every: int | None = None,
        n_action_iters: int | None = None,
        n_critic_iters: int | None = None,
        n_reference_iters: int | None = None,
        tol_action: float | None = None,
        tol_critic: float | None = None,
        tol_reference: float | None = None,
        init_range: float | None = None,
        reward_scale: float | None = None,
        obs_scale: float | None = None,
        cooperative: bool | None = None,
        s_path: bool | None = None,
        lr_clock: str | None = None,
        seed: int | None = None,
    ):
        self.env = env
        obs_space = observation_space if observation_space is not None else getattr(env, "observation_space", None)
        act_space = action_space if action_space is not None else getattr(env, "action_space", None)
        for name, sp in (("observation", obs_space), ("action", act_space)):
            if not isinstance(sp, spaces.Box):
                raise TypeError(f"{type(self).__name__} needs a Box {name} space, got {sp!r}")
        self.observation_space, self.action_space = obs_space, act_space
        given = dict(n_hidden=n_hidden, alpha=alpha, lr_action=lr_action, lr_critic=lr_critic,
                     lr_reference=lr_reference, lr_final=lr_final, lr_decay=lr_decay, lr_decay_every=lr_decay_every,
                     n_action_iters=n_action_iters, n_critic_iters=n_critic_iters,
                     n_reference_iters=n_reference_iters, tol_action=tol_action, tol_critic=tol_critic,
                     tol_reference=tol_reference, init_range=init_range, reward_scale=reward_scale,
                     obs_scale=obs_scale)  # fmt: skip
        hp = {}
        for k, v in given.items():
            v = self.PUBLISHED[k] if v is None else v
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise TypeError(f"{k} must be a number, got {v!r}")
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{k} must be a finite non-negative number, got {v!r}")
            hp[k] = int(v) if k in _INT_PARAMS else float(v)
        for k in ("n_hidden", "lr_decay_every"):
            if hp[k] < 1:
                raise ValueError(f"{k} must be >= 1, got {hp[k]}")
        for k in ("reward_scale", "obs_scale", "init_range"):
            if hp[k] <= 0:
                raise ValueError(f"{k} must be > 0, got {hp[k]}")
        if not hp["alpha"] <= 1:
            raise ValueError(f"alpha must be in [0, 1], got {hp['alpha']}")
        hp["cooperative"] = bool(self.PUBLISHED.get("cooperative", False) if cooperative is None else cooperative)
        hp["s_path"] = bool(self.PUBLISHED.get("s_path", True) if s_path is None else s_path)
        lr_clock = self.PUBLISHED.get("lr_clock", "trial") if lr_clock is None else lr_clock
        if lr_clock not in ("disturbance", "trial"):
            raise ValueError(f"lr_clock must be 'disturbance' or 'trial', got {lr_clock!r}")
        hp["lr_clock"] = lr_clock
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
            raise ValueError(f"seed must be an integer or None, got {seed!r}")
        hp["seed"] = None if seed is None else int(seed)  # a plain int: the checkpoint's JSON header holds it
        self.hp = hp
        self.nx = int(np.prod(obs_space.shape))
        self.m = int(np.prod(act_space.shape))
        self._a_mid, self._a_half = box_mid_half(act_space)
        self.rng = np.random.default_rng(seed)
        nh, r0 = hp["n_hidden"], hp["init_range"]
        nc_in = self.nx + self.m + (1 if self.uses_reference else 0)

        def init(shape):
            return np.ascontiguousarray(self.rng.uniform(-r0, r0, shape))

        # no bias terms (He 2012 eqs. (9)-(12), (17)-(19)); the reference net exists (unused) in HDP too, so that
        # both agents draw the same action weights from one seed (the critics differ: GrHDP's also takes s)
        self.w = {
            "wa1": init((nh, self.nx)), "wa2": init((self.m, nh)),
            "wf1": init((nh, self.nx + self.m)), "wf2": init((1, nh)),
            "wc1": init((nh, nc_in)), "wc2": init((1, nh)),
        }  # fmt: skip
        self.num_timesteps = 0  # control steps over the agent's life
        self.trial_steps = 0  # adaptation steps in the current trial: the clock of the learning-rate schedule
        # the clock runs from the trial's first step (``lr_clock="trial"``), or once the trial has left the zero
        # state (``"disturbance"``); as reset_trial sets it, so a first trial without reset_trial() runs it too
        self._disturbed = hp["lr_clock"] == "trial"
        self.trial = 0
        self._j_prev = 0.0
        self._started = False
        self.last_counts = np.zeros(3, np.int64)
        self._work = None  # the fused update's workspace (:meth:`_workspace`)
        self.weight_history: list[np.ndarray] = []

    # -- schedule ----------------------------------------------------------------------------------------------
    def learning_rates(self) -> tuple[float, float, float]:
        """(action, reference, critic) rates: the start values lowered by ``lr_decay`` every ``lr_decay_every``
        steps of the current trial down to ``lr_final`` (He 2012 Sec. 3.2: "decreased by 0.05 every five time
        steps until it reach l(f) and stay thereafter"; Si & Wang 2001 Sec. IV). The clock restarts with each
        trial (:meth:`reset_trial`) at the trial's first step (``lr_clock="trial"``, the papers' schedule).
        ``lr_clock="disturbance"`` (an ablation) starts it at the trial's first step whose observation or reward
        exceeds :data:`DISTURBANCE_TOL` in magnitude: in the power-system envs, whose pre-fault samples are the
        steady state (deviations of 1e-13 from float rounding), that is the fault, so the rates are 0.3 there
        instead of having decayed over the 25 pre-fault steps; a cart-pole trial starts disturbed, so there
        the two clocks are the same."""
        k = self.trial_steps // self.hp["lr_decay_every"]
        dec = self.hp["lr_decay"] * k
        f = self.hp["lr_final"]
        return (max(self.hp["lr_action"] - dec, f), max(self.hp["lr_reference"] - dec, f),
                max(self.hp["lr_critic"] - dec, f))  # fmt: skip

    # -- online controller -------------------------------------------------------------------------------------
    def reset_trial(self) -> None:
        """Start a new trial: the weights carry on (trial 1 uses the initial random weights), J(t-1) is forgotten
        and the learning-rate schedule restarts."""
        self.trial += 1
        self.trial_steps = 0
        self._disturbed = self.hp["lr_clock"] == "trial"
        self._j_prev = 0.0
        self._started = False

    def _x(self, obs) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64).ravel()
        if x.shape[0] != self.nx:
            raise ValueError(f"observation must have {self.nx} elements, got {np.shape(obs)}")
        if not np.all(np.isfinite(x)):
            raise ValueError("observation contains non-finite values")
        if self.hp["obs_scale"] != 1.0:
            x = x * self.hp["obs_scale"]
        return np.ascontiguousarray(x)

    def _workspace(self) -> tuple[np.ndarray, np.ndarray]:
        """The buffers of :func:`agents.adp_fused.adapt_fused` for the current weights, made once."""
        w = self.w
        n = workspace_size(self.nx, self.m, w["wa1"].shape[0], w["wf1"].shape[0], w["wc1"].shape[0],
                           self.uses_reference)  # fmt: skip
        if self._work is None or self._work.shape[0] != n:
            self._work, self._u = np.empty(n), np.empty(self.m)
        return self._work, self._u

    def _to_action(self, u: np.ndarray) -> np.ndarray:
        return (self._a_mid + self._a_half * u).astype(self.action_space.dtype).reshape(self.action_space.shape)

    def step(self, obs, reward: float = 0.0, terminated: bool = False) -> np.ndarray:
        """Adapt with the reward r(t) of the transition into ``obs`` = x(t) and return the next action u(t).

        The first step of a trial only acts (there is no J(t-1) yet). Every later step runs the three updates
        of :func:`agents.adp_fused.adapt_fused` (the equations: :mod:`agents.adp_kernel`), the failure step
        (``terminated``) included: the papers adapt there like anywhere else, and that is where r = -1 reaches
        the weights. After a ``terminated`` step J(t-1) is
        forgotten, so a next step (a reset env's first observation) only acts, even without :meth:`reset_trial`
        (which also restarts the schedule; call it at every episode start)."""
        x = self._x(obs)
        if not np.isfinite(reward):
            raise ValueError(f"reward must be finite, got {reward!r}")
        w = self.w
        self.num_timesteps += 1
        if not self._disturbed and (abs(reward) > DISTURBANCE_TOL or np.any(np.abs(x) > DISTURBANCE_TOL)):
            self._disturbed = True
        if not self._started:
            u, _, j = adp_kernel.evaluate(
                w["wa1"], w["wa2"], w["wf1"], w["wf2"], w["wc1"], w["wc2"], x, self.uses_reference
            )
            self._j_prev = float(j)
            self._started = True
            return self._to_action(u)
        la, lf, lc = self.learning_rates()
        hp = self.hp
        r = float(reward) * hp["reward_scale"]
        work, u = self._workspace()
        j = adapt_fused(w["wa1"], w["wa2"], w["wf1"], w["wf2"], w["wc1"], w["wc2"], x, r, self._j_prev,
                        self.uses_reference, hp["alpha"], 0.0, la, lf, lc, hp["n_action_iters"],
                        hp["n_reference_iters"], hp["n_critic_iters"], hp["tol_action"], hp["tol_reference"],
                        hp["tol_critic"], hp["cooperative"], hp["s_path"], self.last_counts, work, u)  # fmt: skip
        if not (np.isfinite(j) and np.all(np.isfinite(u))):
            raise FloatingPointError(
                f"{type(self).__name__}: the adaptation diverged (J = {j}) at trial {self.trial}, step "
                f"{self.trial_steps}; lower the learning rates or the reward/observation scale"
            )
        self._j_prev = float(j)
        if self._disturbed:
            self.trial_steps += 1
        if terminated:  # no transition leads out of a terminal state
            self._j_prev, self._started = 0.0, False
        return self._to_action(u)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """SB3-style action without learning: (action, None)."""
        u = adp_kernel.act(self.w["wa1"], self.w["wa2"], self._x(observation))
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
            "trial_steps": self.trial_steps, "disturbed": self._disturbed,
            "j_prev": self._j_prev, "started": self._started,
            "rng": self.rng.bit_generator.state,
            "action_low": np.asarray(self.action_space.low).tolist(),
            "action_high": np.asarray(self.action_space.high).tolist(),
            "obs_shape": list(self.observation_space.shape), "act_shape": list(self.action_space.shape),
            "obs_dtype": str(self.observation_space.dtype), "act_dtype": str(self.action_space.dtype),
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
        meta, payload = _read_checkpoint(path)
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
        # the spaces as saved (checkpoints from before the dtypes were stored: float32, the envs' Box)
        obs_dt, act_dt = np.dtype(meta.get("obs_dtype", "float32")), np.dtype(meta.get("act_dtype", "float32"))
        obs_space = spaces.Box(-np.inf, np.inf, tuple(meta["obs_shape"]), obs_dt)
        act_space = spaces.Box(np.array(meta["action_low"], act_dt), np.array(meta["action_high"], act_dt),
                               tuple(meta["act_shape"]), act_dt)  # fmt: skip
        if env is not None:
            _check_env_spaces(path, env, obs_space, act_space)
            obs_space, act_space = env.observation_space, env.action_space
        hp = dict(meta["hp"])
        agent = cls(env, observation_space=obs_space, action_space=act_space, **hp)
        shapes = {k: v.shape for k, v in agent.w.items()}
        if set(w) != set(shapes) or any(w[k].shape != shapes[k] for k in shapes):
            raise CheckpointError(f"checkpoint {path}: weight arrays {sorted(w)} do not match the agent's {shapes}")
        agent.w = w
        agent.num_timesteps = int(meta["num_timesteps"])
        agent.trial_steps = int(meta["trial_steps"])
        agent._disturbed = bool(meta["disturbed"])
        agent.trial = int(meta["trial"])
        agent._j_prev = float(meta["j_prev"])
        agent._started = bool(meta["started"])
        agent.rng.bit_generator.state = meta["rng"]
        return agent


def _read_checkpoint(path) -> tuple[dict, bytes]:
    """(header, weights payload) of a checkpoint file; :class:`CheckpointError` if it cannot be one."""
    try:
        blob = Path(path).read_bytes()
    except OSError as exc:
        raise CheckpointError(f"cannot read checkpoint {path}: {exc}") from exc
    try:
        n = int.from_bytes(blob[:8], "little")
        if not 0 < n < len(blob):
            raise ValueError("bad header length")
        meta = json.loads(blob[8 : 8 + n].decode())
        if not isinstance(meta, dict):
            raise ValueError("header is not a JSON object")
    except (ValueError, UnicodeDecodeError) as exc:
        raise CheckpointError(f"checkpoint {path} is corrupt or truncated ({exc})") from None
    return meta, blob[8 + n :]


def checkpoint_algorithm(path: str | os.PathLike) -> str | None:
    """The algorithm (``"grhdp"``, ``"hdp"``) of an ADP checkpoint written by :meth:`ADPAgent.save`, or None if
    ``path`` is not one (so that a caller can try other formats)."""
    try:
        meta, _ = _read_checkpoint(path)
    except CheckpointError:
        return None
    return meta.get("algorithm") if meta.get("format") == FORMAT else None


def _check_env_spaces(path, env, obs_space: spaces.Box, act_space: spaces.Box) -> None:
    """Refuse an env whose spaces differ from the checkpoint's (SB3's ``load`` check), naming what differs."""
    for name, saved, given in (("observation", obs_space, env.observation_space),
                               ("action", act_space, env.action_space)):  # fmt: skip
        if not isinstance(given, spaces.Box):
            raise CheckpointError(f"checkpoint {path} needs a Box {name} space; the env has {given!r}")
        if tuple(given.shape) != tuple(saved.shape):
            raise CheckpointError(
                f"checkpoint {path} was saved for {name} shape {tuple(saved.shape)}; the env's is {tuple(given.shape)}"
            )
    if not (np.array_equal(np.asarray(env.action_space.low, np.float32), act_space.low)
            and np.array_equal(np.asarray(env.action_space.high, np.float32), act_space.high)):  # fmt: skip
        raise CheckpointError(
            f"checkpoint {path} was saved for action bounds [{act_space.low.tolist()}, {act_space.high.tolist()}]; "
            f"the env's are [{env.action_space.low.tolist()}, {env.action_space.high.tolist()}]"
        )
