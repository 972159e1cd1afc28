"""LS-HDP and LS-GrHDP: model-free action-dependent HDP with a critic quadratic in (observation, action), fitted by
recursive least-squares temporal differences; the actor greedy on the critic.

``LSHDP`` is the model-free counterpart of :class:`agents.model_hdp.ModelHDP` (no model network): the critic
Q(x, u) is learnt directly from the temporal differences of the reward, and the action minimises it. ``LSGrHDP``
keeps GrHDP's reference (goal) network: a second least-squares network that learns an internal reinforcement
signal s(x, u) from the reward, and the critic's temporal difference uses s in place of r (the place the
reference network has in He, Ni & Fu 2012's critic error e_c = alpha J(t) - [J(t-1) - s(t)]).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from . import lq_core as L
from .action_box import box_mid_half
from .protocol import Protocol

#: the defaults, one setting for every scenario (each value's reason in the :class:`LSHDP` docstring)
DEFAULTS = {"hold_steps": 5, "gamma": 0.95, "p0": 1e3, "gate": float("inf"), "err_rms0": 0.1, "obs_skip": 9.9,
            "explore_std": 0.3, "explore_trials": 40, "supervise": True, "u_cost": 0.1}  # fmt: skip


class LSHDP:
    """Online model-free action-dependent HDP (ADHDP, Prokhorov & Wunsch 1997) with a least-squares critic.

    * **Critic** Q(x, u) = theta' phi(x, u), phi the quadratic features of (x, u) with linear and constant terms
      (:func:`agents.lq_core.quad_features`), fitted by RLS-TD(0) (Xu, He & Hu 2002, "Efficient reinforcement
      learning using recursive least-squares methods", JAIR 16, eqs. (16)-(18) with lambda = 0; Bradtke & Barto
      1996's LSTD in recursive form) on the held transitions: the cost c = -r_sum / mean|r_sum| of the interval
      and the target c + gamma Q(x', pi(x')), pi the current greedy policy (Q-learning for LQR, Bradtke, Ydstie &
      Barto 1994).
    * **Cost**: the interval's reward normalised by its running mean |r|, plus ``u_cost`` |u|^2 on the [-1, 1]
      action: the reward has no action term, so without it the critic's action block H_uu is fitted from noise
      and is rarely positive definite (measured: every Scenario I trial then fell back to K = 0). 0.1 is the
      LQR baseline's idea (an input weight) in the normalised cost's units.
    * **Innovation gate** (``gate`` standard deviations of the TD error's predicted distribution; off by
      default, ``gate`` = inf): for the model network a fault's transitions are another system to keep out,
      but for the critic their TD errors carry the cost it must learn. Measured on Zhangdong (3 seeds): -28.9 %
      with a 3-sigma gate, -33.6 % without.
    * **Actor**: policy iteration by trials (Bradtke, Ydstie & Barto 1994; LSPI, Lagoudakis & Parr 2003): within
      a trial the gain K is fixed and the critic evaluates it (the TD target uses pi(x') = -K x'); at the start
      of the next trial K becomes greedy on the critic, K = H_uu^-1 H_ux from its quadratic form H. The action
      is clipped to the Box.
    * **Supervisor**: if H_uu is not positive definite the critic has no minimum in u, and the next trial does
      not act (K = 0, the PI loops alone).

    Departures from Si & Wang 2001 and He, Ni & Fu 2012: an action-dependent critic Q(x, u) instead of J(x); a
    least-squares critic linear in its parameters instead of a bias-free sigmoid net with gradient steps; a greedy
    actor instead of an action net trained through dJ/du; a decision every ``hold_steps`` control steps; the
    reward normalised by its running mean |r|; exploration N(0, ``explore_std``^2) for ``explore_trials``
    trials; an input penalty in the cost; the protocol :data:`PROTOCOL` (41 trials). Settings as
    :class:`agents.ModelHDP`'s where they apply. The first study's LS-HDP had an action net (6 tanh units, one
    dQ/du step per decision); this one is greedy on the quadratic critic, the variant that study measured
    better on Scenario I (-4.4 % against -3.1 %).

    :param env: a Gymnasium env with Box observations and actions (or pass the spaces).
    :param seed: the exploration noise's seed.
    """

    algorithm = "ls-hdp"
    uses_reference = False
    PROTOCOL = Protocol(trials=41, exploration="N(0, 0.3^2) on the action in trials 1-40", decision_dt_s=0.1)

    def __init__(self, env=None, *, observation_space=None, action_space=None, seed: int | None = None,
                 **settings):  # fmt: skip
        obs_space = observation_space if observation_space is not None else getattr(env, "observation_space", None)
        act_space = action_space if action_space is not None else getattr(env, "action_space", None)
        for name, sp in (("observation", obs_space), ("action", act_space)):
            if not isinstance(sp, spaces.Box):
                raise TypeError(f"{type(self).__name__} needs a Box {name} space, got {sp!r}")
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
            raise ValueError(f"seed must be an integer or None, got {seed!r}")
        unknown = sorted(set(settings) - set(DEFAULTS))
        if unknown:
            raise TypeError(f"unknown setting(s) {', '.join(unknown)}; known: {', '.join(DEFAULTS)}")
        hp = dict(DEFAULTS, **settings)
        for k in ("hold_steps", "explore_trials"):
            if isinstance(hp[k], bool) or int(hp[k]) != hp[k] or hp[k] < (1 if k == "hold_steps" else 0):
                raise ValueError(f"{k} must be a non-negative integer (hold_steps >= 1), got {hp[k]!r}")
        if not 0.0 < hp["gamma"] <= 1.0:
            raise ValueError(f"gamma must be in (0, 1], got {hp['gamma']!r}")
        self.hp = dict(hp, seed=None if seed is None else int(seed))
        self.env, self.observation_space, self.action_space = env, obs_space, act_space
        self.n = n = int(np.prod(obs_space.shape))
        self.m = m = int(np.prod(act_space.shape))
        self._a_mid, self._a_half = box_mid_half(act_space)
        self.rng = np.random.default_rng(seed)
        nq = L.n_quad_features(n + m)
        self.theta = np.zeros((nq, 1))
        self.p = np.eye(nq) * hp["p0"]
        self.td_ms = hp["err_rms0"] ** 2
        self.n_td = 1
        self.theta_s = np.zeros((nq, 1))  # the reference network (LS-GrHDP)
        self.p_s = np.eye(nq) * hp["p0"]
        self.mean_abs_r, self.n_r = 0.0, 0
        self.k = np.zeros((m, n))
        self.counts = {"learnt": 0, "gated": 0, "skipped": 0, "fallback": 0}
        self.trial = 0
        self._started = False

    @property
    def gain(self) -> np.ndarray:
        return self.k.copy()

    def reset_trial(self) -> None:
        """Start a new trial: the policy-improvement step (the greedy gain on the critic, which has evaluated the
        last trial's policy), then the trial runs that policy."""
        self.trial += 1
        self._started = False
        if self.trial > 1:
            k = self._policy_gain()
            if k is not None and np.all(np.isfinite(k)):
                self.k = k
            else:
                self.counts["fallback"] += 1
                self.k = np.zeros_like(self.k)

    def _policy_gain(self) -> np.ndarray | None:
        """K of the greedy action u = -K x on the critic, or None if H_uu is not positive definite."""
        n, m = self.n, self.m
        h = L.quad_matrix(self.theta[:, 0], n + m)
        huu, hux = h[n:, n:], h[n:, :n]
        if not np.all(np.isfinite(h)) or np.linalg.eigvalsh(huu).min() <= 0.0:
            return None
        return np.linalg.solve(huu, hux)

    def _learn(self, x0, u0, r_sum, x1) -> None:
        hp = self.hp
        if max(np.max(np.abs(x0)), np.max(np.abs(x1))) >= hp["obs_skip"]:
            self.counts["skipped"] += 1
            return
        self.n_r += 1
        self.mean_abs_r += (abs(r_sum) - self.mean_abs_r) / self.n_r
        if self.mean_abs_r <= 0.0:
            return
        phi = L.quad_features(np.concatenate([x0, u0]))
        cost = -r_sum / self.mean_abs_r + hp["u_cost"] * float(u0 @ u0)
        if self.uses_reference:  # the reference network: s(x, u), fitted to the cost by RLS
            es = cost - self.theta_s[:, 0] @ phi
            L.rls_update(self.theta_s, self.p_s, phi, np.array([es]))
            cost = float(self.theta_s[:, 0] @ phi)
        u1 = np.clip(-(self.k @ x1), -1.0, 1.0)
        d = phi - hp["gamma"] * L.quad_features(np.concatenate([x1, u1]))
        td = cost - self.theta[:, 0] @ d
        s_pred = 1.0 + d @ (self.p @ d)
        if abs(td) > hp["gate"] * np.sqrt(self.td_ms * s_pred):
            self.counts["gated"] += 1
            return
        td = float(np.clip(td, -hp["gate"] * np.sqrt(self.td_ms), hp["gate"] * np.sqrt(self.td_ms)))
        self.n_td += 1
        self.td_ms += (td * td - self.td_ms) / self.n_td
        L.rls_update(self.theta, self.p, d, np.array([td]))
        self.counts["learnt"] += 1

    def _decide(self, x) -> np.ndarray:
        u = -(self.k @ x)
        if self.trial <= self.hp["explore_trials"] and self.hp["explore_std"] > 0:
            u = u + self.rng.normal(0.0, self.hp["explore_std"], self.m)
        return np.clip(u, -1.0, 1.0)

    def step(self, obs, reward: float = 0.0, terminated: bool = False) -> np.ndarray:
        """Learn from the transition into ``obs`` (every ``hold_steps`` steps) and return the held action."""
        x = np.asarray(obs, dtype=np.float64).ravel()
        if x.shape[0] != self.n or not np.all(np.isfinite(x)):
            raise ValueError(f"observation must be {self.n} finite values, got {obs!r}")
        if not np.isfinite(reward):
            raise ValueError(f"reward must be finite, got {reward!r}")
        if not self._started:
            self._started = True
            self._x0, self._u0, self._r_acc, self._n_acc = x, self._decide(x), 0.0, 0
            return self._to_action(self._u0)
        self._r_acc += float(reward)
        self._n_acc += 1
        if terminated:
            self._started = False
        elif self._n_acc >= self.hp["hold_steps"]:
            self._learn(self._x0, self._u0, self._r_acc, x)
            self._x0, self._u0, self._r_acc, self._n_acc = x, self._decide(x), 0.0, 0
        return self._to_action(self._u0)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        x = np.asarray(observation, float).ravel()
        return self._to_action(np.clip(-(self.k @ x), -1.0, 1.0)), None

    def _to_action(self, u):
        return (self._a_mid + self._a_half * u).astype(self.action_space.dtype).reshape(self.action_space.shape)


class LSGrHDP(LSHDP):
    """:class:`LSHDP` with GrHDP's reference (goal) network kept (He, Ni & Fu 2012): a least-squares network s(x, u)
    on the same quadratic features, fitted to the interval's normalised cost by RLS, whose output replaces the
    reward in the critic's temporal difference (He 2012's e_c = alpha J(t) - [J(t-1) - s(t)]). In the faithful
    GrHDP the reference net is trained through the critic (its error e_f); here it is fitted to the reward
    directly, the least-squares solution of the same role: a smooth internal reinforcement signal in place of
    the raw reward (whose angle term the observation does not contain)."""

    algorithm = "ls-grhdp"
    uses_reference = True


__all__ = ["DEFAULTS", "LSGrHDP", "LSHDP"]
