"""LQR: a discrete-time linear-quadratic regulator on the env's linearised plant, with the reward's weights as its
state cost. It reads the FULL state deviation from ``info["oracle_state"]`` (``gym.make(..., oracle_state=True)``),
so it is an oracle, a reference for the other agents and not a deployable controller.

Design, per network the scenario puts in force (``info["oracle_network"]``: pre-fault, fault on, after clearing):

* plant: ``env.unwrapped.linear_model(network)`` (A, B, C at the pre-fault operating point; inputs the action
  elements), discretised at the control interval with a zero-order hold (the env holds each action over its
  interval), in coordinates without the marginal modes (:func:`agents.linear_control.without_marginal_modes`);
* stage cost: eq. (9)/(11), r_k = -sum_i w_i |y(t_k - i)|^2 (- 3 d_delta12(t_k)^2), w = (1, 0.5, 0.1), on the
  outputs y = C x. Summed over an infinite horizon every output sample y_j is weighted w_0 + w_1 + w_2 = 1.6 in
  total; the terms with samples before the current step are fixed by the past. So the lagged terms collapse
  exactly, without augmenting the state with the delayed outputs: Q = C' diag(1.6, 1.6, 1.6, 3) C (two-area;
  Zhangdong diag(1.6, 1.6)). ``tests/test_baselines.py`` checks that the augmented formulation gives the same gain;
* input cost: ``rho`` |a_k|^2 on the Box [-1, 1] action (default 0.01: a full-range action costs what a
  deviation of 0.08 pu in one signal costs);
* after a disturbance the network's equilibrium moves (Zhangdong trips a circuit at clearing; a fault shunt moves
  it while it is on): the LQR regulates to that network's optimal steady state and input (target calculation,
  Muske & Rawlings 1993), u_k = u_s - K (xi_k - xi_s), the reward measuring deviations from the pre-fault values.

The action is clipped to the Box (the only nonlinearity it knows of).
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .atomic_write import write_atomic
from .linear_control import lqr_design

#: eq. (9)/(11) weights of the signals at t, t-1, t-2, and of the angle term (WindGridEnv docstring, Rewards)
REWARD_LAG_WEIGHTS = (1.0, 0.5, 0.1)
REWARD_ANGLE_WEIGHT = 3.0
FORMAT = "wind_grid_envs.lqr"


def reward_output_weights(output_names) -> np.ndarray:
    """The collapsed eq. (9)/(11) weight of each output of the env's linear model (see the module docstring)."""
    lag = float(sum(REWARD_LAG_WEIGHTS))
    return np.array([REWARD_ANGLE_WEIGHT if n.startswith("delta") else lag for n in output_names])


class InfoFeed(gym.Wrapper):
    """Keeps the latest ``info`` of ``reset``/``step`` in ``last_info``, for episode loops that hand a controller
    the observation only (``step(obs, reward, terminated)``): an :class:`LQR` built on an env wrapped in it reads
    ``info`` from here when ``step`` gets none."""

    def __init__(self, env):
        super().__init__(env)
        self.last_info: dict | None = None

    def reset(self, **kwargs):
        obs, self.last_info = self.env.reset(**kwargs)
        return obs, self.last_info

    def step(self, action):
        obs, reward, terminated, truncated, self.last_info = self.env.step(action)
        return obs, reward, terminated, truncated, self.last_info


class LQR:
    """Full-state discrete LQR (an oracle), with the agents' interface: ``reset_trial``,
    ``step(obs, reward, terminated, info)``, ``predict``, ``learn``, ``save``, ``load``.

    :param env: a WindGrid env made with ``oracle_state=True`` (or a wrapper of one, e.g. :class:`InfoFeed`).
    :param rho: input cost per squared action element (dimensionless, the reward's units).
    """

    algorithm = "lqr"
    #: ``step`` needs the env's ``info`` (``info["oracle_state"]``, ``info["oracle_network"]``)
    needs_info = True

    def __init__(self, env, *, rho: float = 0.01):
        u = env.unwrapped
        if not getattr(u, "oracle_state", False):
            raise ValueError("LQR reads info['oracle_state']: make the env with gym.make(..., oracle_state=True)")
        if not (isinstance(rho, (int, float)) and np.isfinite(rho) and rho > 0):
            raise ValueError(f"rho must be a positive number, got {rho!r}")
        if not isinstance(env.action_space, spaces.Box):
            raise TypeError(f"LQR needs a Box action space, got {env.action_space!r}")
        self.env, self.rho, self.action_space = env, float(rho), env.action_space
        self._feed = _find_feed(env)
        self._designed_for = None
        self.designs: list = []
        self._design()

    def _design(self) -> None:
        u = self.env.unwrapped
        lm0 = u.linear_model(0)
        w = reward_output_weights(lm0.output_names)
        dt = u.control_dt
        self.designs = [lqr_design(lm0 if k == 0 else u.linear_model(k), w, self.rho, dt, y_ref=lm0.y0)
                        for k in range(u.network_count)]  # fmt: skip
        self._designed_for = u.scenario

    def reset_trial(self) -> None:
        """Redesign if the env's scenario changed (the random envs draw one per reset)."""
        if self.env.unwrapped.scenario != self._designed_for:
            self._design()

    def step(self, obs, reward: float = 0.0, terminated: bool = False, info: dict | None = None) -> np.ndarray:
        """The action u = u_s - K (xi - xi_s) of the network in force, from ``info`` (or the latest info of an
        :class:`InfoFeed` around the env); ``obs`` is not used."""
        if info is None:
            info = self._feed.last_info if self._feed is not None else None
        if info is None or "oracle_state" not in info:
            raise ValueError("LQR.step needs the env's info with 'oracle_state' (pass info=, or wrap the env in "
                             "agents.lqr.InfoFeed before making the LQR)")  # fmt: skip
        d = self.designs[int(info["oracle_network"])]
        a = np.clip(d.action(np.asarray(info["oracle_state"], dtype=float)), -1.0, 1.0)
        return np.clip(a.astype(self.action_space.dtype), self.action_space.low, self.action_space.high)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True, info=None):
        return self.step(observation, info=info), None

    def learn(self, total_timesteps: int, callback=None, progress_bar: bool = False):
        return self

    def save(self, path) -> None:
        write_atomic(path, json.dumps({"format": FORMAT, "version": 1, "rho": self.rho}).encode())

    @classmethod
    def load(cls, path, env) -> LQR:
        """The LQR of a checkpoint (its ``rho``), designed anew on ``env``."""
        meta = json.loads(Path(path).read_text())
        if meta.get("format") != FORMAT or meta.get("version") != 1:
            raise ValueError(f"{path} is not a version-1 LQR checkpoint")
        return cls(env, rho=float(meta["rho"]))


def _find_feed(env):
    while env is not None:
        if isinstance(env, InfoFeed):
            return env
        env = getattr(env, "env", None)
    return None
