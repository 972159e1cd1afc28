"""Independent learners: one online ADP agent (GrHDP or HDP) per wind farm of a multi-farm env.

The paper's GrHDP controls one farm. On the IEEE 39-bus env with three farms (``WindGrid/IEEE39Wind-v0``, env
kind ``ieee39_wind``), each farm gets its own GrHDP, as independent learners do in multi-agent RL (Tan 1993,
"Multi-agent reinforcement learning: independent vs. cooperative agents"): agent j sees what the PettingZoo env's
``farm_<j>`` sees (``wind_grid_envs.marl.IEEE39ParallelEnv``: its farm's dV and dP and the two tie powers, each at
t, t-1, t-2; 12 values), acts on its farm's Delta Q_ref alone, and every agent adapts with the shared reward. No
agent sees another's weights or actions.

The observation layout is the env's documented one (three values per signal, signals in the order v_w1, p_w1,
v_w2, p_w2, v_w3, p_w3, p_tie, p_g10), so this reads nothing but the Gymnasium observation, reward and spaces,
and the layout the env's task publishes (``env.unwrapped.task.agent_observations``).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces


def agent_observations(env) -> list[np.ndarray] | None:
    """Each farm learner's observation indices into the env's observation, as the env's task publishes them
    (``env.unwrapped.task.agent_observations``; None for a task with one learner)."""
    task = getattr(env.unwrapped, "task", None)
    layout = getattr(task, "agent_observations", None)
    return None if layout is None else [np.asarray(ix, np.int64) for ix in layout]


class IndependentADP:
    """One ``algo`` agent (:class:`agents.GrHDP` or :class:`agents.HDP`) per farm; ``step`` as theirs.

    :param env: a multi-farm WindGrid env (its task publishes ``agent_observations``).
    :param algo: the agent class.
    :param seed: agent j is seeded ``1000 * seed + j``.
    :param kwargs: the agents' settings (e.g. :data:`agents.POWER_SYSTEM`).
    """

    def __init__(self, env, algo, *, seed: int = 0, **kwargs):
        kind = getattr(env.unwrapped, "kind", None)
        layout = agent_observations(env)
        if layout is None:
            raise ValueError(f"IndependentADP needs a multi-farm env (a task with agent_observations), got {kind!r}")
        self.index = layout
        n = len(self.index)
        if env.action_space.shape != (n,):
            raise ValueError(f"a {kind} env has {n} actions, got an action space {env.action_space}")
        lo, hi = env.observation_space.low, env.observation_space.high
        self.agents = [
            algo(observation_space=spaces.Box(lo[ix], hi[ix], dtype=np.float32),
                 action_space=spaces.Box(env.action_space.low[j : j + 1], env.action_space.high[j : j + 1],
                                         dtype=np.float32),
                 seed=1000 * seed + j, **kwargs)
            for j, ix in enumerate(self.index)
        ]  # fmt: skip
        self.action_space = env.action_space

    @property
    def w(self) -> dict:
        """The first farm's agent's weights (the benchmark records its first hidden unit, paper Fig. 14)."""
        return self.agents[0].w

    def reset_trial(self) -> None:
        for a in self.agents:
            a.reset_trial()

    def step(self, obs, reward: float = 0.0, terminated: bool = False) -> np.ndarray:
        x = np.asarray(obs).ravel()
        u = [a.step(x[ix], reward, terminated) for a, ix in zip(self.agents, self.index, strict=True)]
        return np.concatenate(u).astype(self.action_space.dtype)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        x = np.asarray(observation).ravel()
        u = [a.predict(x[ix])[0] for a, ix in zip(self.agents, self.index, strict=True)]
        return np.concatenate(u).astype(self.action_space.dtype), None


__all__ = ["IndependentADP", "agent_observations"]
