"""One evaluation episode of a controller on a registered env, recorded for the metrics and the figures.

A controller is anything with ``reset_trial()`` and ``step(obs, reward, terminated) -> action`` (the online
interface of :mod:`agents`); :class:`PolicyController` gives a fixed SB3 policy that shape.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

import wind_grid_envs  # noqa: F401  (registers the env IDs)
from wind_grid_envs.metrics import episode_metrics


class PolicyController:
    """A fixed policy (``predict(obs, deterministic=True)``, e.g. a trained SB3 model) as an online controller."""

    def __init__(self, model):
        self.model = model

    def reset_trial(self) -> None:
        pass

    def step(self, obs, reward: float = 0.0, terminated: bool = False):
        return self.model.predict(obs, deterministic=True)[0]


def run_episode(env: gym.Env, controller, reset_kwargs: dict | None = None, record_weights: bool = False) -> dict:
    """Run ``controller`` online for one episode (one trial); return the record.

    The record holds ``t`` and every numeric ``info`` signal per control step (the reset sample first, with
    reward 0 and zero action), ``reward``, the pre-fault references ``ref``, ``stable``, ``reason``, the fault
    times, the wall time, and with ``record_weights`` the first hidden unit's input weights of the action net
    after every adaptation (``weights``, paper Fig. 14).
    """
    obs, info = env.reset(**(reset_kwargs or {}))
    controller.reset_trial()
    scen = env.unwrapped.scenario
    rows, rewards, weights = [info], [0.0], []
    reward, term, trunc = 0.0, False, False
    t0 = time.perf_counter()
    while not (term or trunc):
        action = controller.step(obs, reward, term)
        if record_weights:
            weights.append(np.array(controller.w["wa1"][0], copy=True))
        obs, reward, term, trunc, info = env.step(action)
        rows.append(info)
        rewards.append(float(reward))
    controller.step(obs, reward, term)  # the online learners adapt on the final transition too
    wall = time.perf_counter() - t0
    keys = [k for k, v in rows[-1].items() if isinstance(v, float)]
    for key in env.unwrapped.core.task.action_keys:  # the applied actions: zero at the reset sample
        if key in rows[-1]:
            rows[0].setdefault(key, 0.0)
    signals = {k: np.array([r.get(k, np.nan) for r in rows], float) for k in keys}
    rec = {
        "t": signals.pop("t"),
        "signals": signals,
        "reward": np.array(rewards),
        "ref": dict(rows[0]["ref"]),
        "stable": not bool(term),
        "reason": str(info.get("reason", "")),
        "fault_on_s": float(scen.t_fault_s if scen.fault_bus is not None else scen.events()[0].t_on_s),
        "fault_clear_s": float(scen.t_clear_s),
        "wall_time_s": wall,
        "scenario": scen.name,
    }
    if record_weights:
        rec["weights"] = np.array(weights)
    return rec


def post_fault_metrics(kind: str, rec: dict) -> dict:
    """:func:`wind_grid_envs.metrics.episode_metrics` of a record, the cost summed over the post-fault window
    (the steps that end after the fault is applied, as in the agents' tests)."""
    t = rec["t"]
    post = t > rec["fault_on_s"] + 1e-9
    return episode_metrics(kind, t, rec["signals"], rec["reward"][post], rec["ref"], rec["fault_on_s"],
                           rec["fault_clear_s"], rec["stable"], rec["wall_time_s"])  # fmt: skip


__all__ = ["PolicyController", "post_fault_metrics", "run_episode"]
