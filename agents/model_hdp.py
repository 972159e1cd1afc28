"""Model-HDP: the paper's HDP architecture with a model network added, every network linear in its parameters and
fitted by recursive least squares; the critic from Riccati sweeps on the model, the actor greedy on the critic.

This is indirect adaptive LQR (certainty-equivalence adaptive control), written in the adaptive critic's terms.
:class:`ModelHDP` is one learner; :class:`ModelHDPBatch` is N independent learners adapting in one compiled call
(:func:`agents.lq_kernel.decide_batch`), for a study over seeds beside the native vector env.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from .action_box import box_mid_half
from .lq_kernel import COUNT_NAMES, STATE_FIELDS, decide_batch, new_state
from .protocol import Protocol

#: the defaults, one setting for every scenario (each value's reason in the :class:`ModelHDP` docstring)
DEFAULTS = {"hold_steps": 5, "gamma": 0.95, "p0": 1e3, "gate": 3.0, "err_rms0": 0.1, "obs_skip": 9.9,
            "r_ratio": 1e-3, "sweeps": 3, "explore_std": 0.3, "explore_trials": 40, "supervise": True,
            "gate_reject": True, "gate_max_run": 5}  # fmt: skip
_INT = ("hold_steps", "sweeps", "explore_trials", "gate_max_run")


def _check_hp(hp: dict) -> dict:
    out = {}
    for k, default in DEFAULTS.items():
        v = hp.get(k, default)
        if k in ("supervise", "gate_reject"):
            if not isinstance(v, (bool, np.bool_)):
                raise TypeError(f"{k} must be a bool, got {v!r}")
            out[k] = bool(v)
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not np.isfinite(v):
            raise ValueError(f"{k} must be a finite number, got {v!r}")
        if k in _INT:
            low = 0 if k in ("explore_trials", "gate_max_run") else 1
            if v != int(v) or v < low:
                raise ValueError(f"{k} must be an integer >= {low}, got {v!r}")
            out[k] = int(v)
        else:
            if v < 0 or (v == 0 and k not in ("explore_std",)):
                raise ValueError(f"{k} must be > 0, got {v!r}")
            out[k] = float(v)
    if not out["gamma"] <= 1.0:
        raise ValueError(f"gamma must be in (0, 1], got {out['gamma']}")
    unknown = sorted(set(hp) - set(DEFAULTS))
    if unknown:
        raise TypeError(f"unknown setting(s) {', '.join(unknown)}; known: {', '.join(DEFAULTS)}")
    return out


class ModelHDPBatch:
    """N independent Model-HDP learners (see :class:`ModelHDP` for the algorithm), stepped together.

    ``step(obs (N, n), reward (N,), terminated (N,)) -> actions (N, m)`` in the action Box's units; learner i is
    seeded ``seeds[i]`` and is bit-identical to a :class:`ModelHDP` with that seed. ``reset_trial()`` starts a
    trial for every learner.
    """

    algorithm = "model-hdp"

    def __init__(self, observation_space: spaces.Box, action_space: spaces.Box, seeds, **settings):
        for name, sp in (("observation", observation_space), ("action", action_space)):
            if not isinstance(sp, spaces.Box):
                raise TypeError(f"Model-HDP needs a Box {name} space, got {sp!r}")
        seeds = [int(s) if s is not None else None for s in seeds]
        if not seeds:
            raise ValueError("seeds must name at least one learner")
        self.hp = _check_hp(settings)
        self.observation_space, self.action_space = observation_space, action_space
        self.n = int(np.prod(observation_space.shape))
        self.m = int(np.prod(action_space.shape))
        self._a_mid, self._a_half = box_mid_half(action_space)
        self.seeds = seeds
        self.rngs = [np.random.default_rng(s) for s in seeds]
        nl = len(seeds)
        self.state = new_state(nl, self.n, self.m, self.hp["p0"], self.hp["err_rms0"])
        self.trial = 0
        self.num_timesteps = 0
        self._x0 = np.zeros((nl, self.n))
        self._u0 = np.zeros((nl, self.m))
        self._r_acc = np.zeros(nl)
        self._n_acc = np.zeros(nl, np.int64)
        self._started = np.zeros(nl, bool)
        self._u_new = np.zeros((nl, self.m))

    @property
    def n_learners(self) -> int:
        return len(self.seeds)

    @property
    def exploring(self) -> bool:
        """Whether the current trial explores (trials 1 .. explore_trials)."""
        return self.trial <= self.hp["explore_trials"]

    @property
    def gains(self) -> np.ndarray:
        """Each learner's current gain K (N, m, n), in action units per observation unit (u = -K x)."""
        return self.state["k"].copy()

    @property
    def counts(self) -> dict:
        """Per learner: transitions learnt, gated (rejected by the innovation gate), skipped, supervisor fallbacks."""
        c = self.state["counts"]
        return {name: c[:, j].copy() for j, name in enumerate(COUNT_NAMES)}

    def reset_trial(self) -> None:
        """Start a new trial: the networks carry on; the held transition is dropped."""
        self.trial += 1
        self._started[:] = False

    def _obs(self, obs) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64).reshape(self.n_learners, -1)
        if x.shape[1] != self.n:
            raise ValueError(f"observations must have {self.n} elements each, got {np.shape(obs)}")
        if not np.all(np.isfinite(x)):
            raise ValueError("observation contains non-finite values")
        return x

    def step(self, obs, reward=0.0, terminated=False, active=None) -> np.ndarray:
        """Learn from the reward of the transition into ``obs`` and return the next actions (held between
        decisions: a learner decides at its trial's first step and then every ``hold_steps`` steps).

        :param active: (N,) bool, the learners this step is for (None: all); the others are left untouched
            (a sub-env whose episode ended while the others run on)."""
        x = self._obs(obs)
        nl = self.n_learners
        act = np.ones(nl, bool) if active is None else np.asarray(active, bool).reshape(nl)
        r = np.broadcast_to(np.asarray(reward, float), (nl,))
        if not np.all(np.isfinite(r)):
            raise ValueError(f"reward must be finite, got {reward!r}")
        term = np.broadcast_to(np.asarray(terminated, bool), (nl,))
        self.num_timesteps += 1
        started = self._started
        on = started & act
        self._r_acc[on] += r[on]
        self._n_acc[on] += 1
        due = act & (~started | (self._n_acc >= self.hp["hold_steps"]))
        due &= ~(started & term)  # no transition leads out of a terminal state: hold, then restart
        if np.any(due):
            learn = due & started
            noise = np.zeros((nl, self.m))
            if self.exploring and self.hp["explore_std"] > 0:
                for i in np.flatnonzero(due):
                    noise[i] = self.rngs[i].normal(0.0, self.hp["explore_std"], self.m)
            hp, st = self.hp, self.state
            arrays = [st[f] for f in STATE_FIELDS]
            decide_batch(due, learn, self._x0, self._u0, self._r_acc, x, x, noise, *arrays, hp["gamma"], hp["r_ratio"],
                         hp["sweeps"], hp["gate"], hp["gate_reject"], hp["gate_max_run"], hp["obs_skip"],
                         hp["supervise"], self._u_new)  # fmt: skip
            self._x0[due], self._u0[due] = x[due], self._u_new[due]
            self._r_acc[due], self._n_acc[due] = 0.0, 0
            started |= due
        started &= ~(term & act)
        return self._to_action(self._u0)

    def learner(self, i: int) -> ModelHDP:
        """Learner i as a :class:`ModelHDP` (its state copied, its noise generator handed over): how a batched
        study continues one seed alone, e.g. for its recorded final trial."""
        agent = ModelHDP(observation_space=self.observation_space, action_space=self.action_space,
                         seed=self.seeds[i], **{k: v for k, v in self.hp.items()})  # fmt: skip
        b = agent.batch
        for f, v in self.state.items():
            b.state[f][0] = v[i]
        b.rngs[0] = self.rngs[i]
        b.trial, b.num_timesteps = self.trial, self.num_timesteps
        for f in ("_x0", "_u0", "_r_acc", "_n_acc", "_started"):
            getattr(b, f)[0] = getattr(self, f)[i]
        return agent

    def _to_action(self, u: np.ndarray) -> np.ndarray:
        a = self._a_mid + self._a_half * u
        return a.astype(self.action_space.dtype).reshape((self.n_learners,) + self.action_space.shape)


class ModelHDP:
    """Online HDP with a model network (Werbos 1992), its three networks linear in their parameters and fitted by
    recursive least squares: indirect adaptive LQR in the adaptive critic's terms.

    The architecture is the paper's HDP (an action network, a critic, the reward r of eq. (9)/(11)) with a model
    network added, as in Werbos's original HDP ("Approximate dynamic programming for real-time control and neural
    modeling", Handbook of Intelligent Control, 1992, ch. 13) and Prokhorov & Wunsch's model-based HDP (IEEE TNN
    8(5), 1997). Every network is linear in its parameters, which is what makes it work on the paper's systems
    (the faithful nets of :class:`agents.HDP` update too rarely to learn, see docs/results/adp_ablation.md):

    * **Model network** x' = A x + B u + c, fitted by RLS (P0 = ``p0`` I, no forgetting) on the held transitions
      (x at a decision, the action held until the next, x' there). An innovation gate rejects transitions the
      model cannot have produced (a fault applied or cleared within the interval is another system): the Kalman
      filter's validation gate (Bar-Shalom & Fortmann 1988) on RLS read as a Kalman filter for constant
      parameters (Ljung & Söderström 1983). Transitions with a clipped observation (|obs| >= ``obs_skip``) are
      skipped. :func:`agents.lq_core.model_hdp_learn` states it.
    * **Reward network**: the interval's summed reward, divided by its running mean |r|, fitted by RLS on the
      quadratic features of (x, u); its state block is the stage cost Q (made positive semi-definite). Its
      action block is not used: fitted, it acts as a large control penalty (an earlier exploratory study measured
      Scenario I -3 % with it and -10 % without; not re-measured here). R = ``r_ratio`` tr(Q)/n I instead.
    * **Critic** V(x) = x'Px: ``sweeps`` discounted Riccati sweeps per decision (value iteration, Bertsekas 2005
      sec. 4.1; for ADP on linear-quadratic models, Lewis & Vrabie 2009, IEEE Circuits Syst. Mag. 9(3), eqs.
      (21)-(22)), warm-started from the last decision's P; gamma = ``gamma`` per decision (the paper's alpha).
    * **Actor**: greedy on the critic and the model, u = clip(-K x), K = (R + gamma B'PB)^-1 gamma B'PA (as in
      Bradtke, Ydstie & Barto 1994's Q-learning for LQR, from the model instead of a Q-function).
    * **Supervisor** (``supervise``): a gain whose closed loop A - BK the model itself predicts to be unstable and
      less stable than the open loop is not applied (u = 0: the PI loops alone);
      :func:`agents.lq_core.model_hdp_decide` states the rule, ``counts`` says how often it acts. With the
      innovation gate it is one of the two "do no harm" mechanisms (docs/results/model_hdp.md has the measured
      effect of each).

    Departures from Si & Wang 2001 (direct HDP) and He, Ni & Fu 2012 (GrHDP), each on purpose:

    * a model network (neither paper has one; Werbos's HDP does);
    * networks linear in their parameters, fitted by RLS, instead of bias-free sigmoid nets trained by gradient
      steps with E thresholds and learning-rate schedules;
    * the critic V(x) is quadratic in x and obtained by Riccati sweeps on the model, not by the temporal
      difference alpha J(t) - [J(t-1) - r(t)] of eq. (6): the Bellman equation is solved on the model instead;
    * the actor is greedy on the critic and the model (no gradient step through dJ/du);
    * it decides every ``hold_steps`` control steps (100 ms at 20 ms) and holds the action in between: the
      reward of the interval is summed;
    * the reward is normalised by its running mean |r| (the fit's scale, not the policy, depends on it);
    * exploration N(0, ``explore_std``^2) on the action for the first ``explore_trials`` trials (the papers add
      none; He 2012's cart-pole noise is actuator noise of the plant, not the learner's);
    * the protocol (:data:`PROTOCOL`): 41 trials of the scenario, the 41st reported and still learning; the
      faithful agents' protocol is 2 trials.

    Why there is no ``model-grhdp``: GrHDP's reference (goal) network learns an internal reinforcement s(x, u) that
    the critic uses in place of r (He, Ni & Fu 2012). Here the reward network already is that: a learnt, smooth
    function of (x, u) standing in for the raw reward, and the critic uses nothing else. A reference network
    beside it would fit the same quadratic (at the least-squares optimum both regress the same signal on the same
    features), so a Model-GrHDP would be this agent under another name. The model-free agents, which have no
    reward network, do get one: :class:`agents.ls_hdp.LSGrHDP`.

    How it differs from plain adaptive LQR (Åström & Wittenmark 1995, ch. 4 and 7; Bradtke, Ydstie & Barto 1994):
    the stage cost is not given, it is learnt from the reward signal (the reward network); the Riccati equation is
    not solved to convergence at each decision but improved by a few sweeps (the critic adapts, value-iteration
    style, as an adaptive critic does); and it learns online through the same trial protocol as the paper's agents.

    :param env: a Gymnasium env with Box observations and actions (or pass the spaces).
    :param hold_steps: control steps per decision (5: 100 ms at the default 20 ms).
    :param gamma: discount per decision (0.95).
    :param p0: initial RLS covariance scale (1e3: an uninformative prior).
    :param gate: the innovation gate, in standard deviations (3).
    :param err_rms0: the prior RMS of the model's prediction error, in observation units (0.1).
    :param obs_skip: transitions with an |observation| at or above this are not learnt (9.9; the envs clip at 10).
    :param r_ratio: R = r_ratio tr(Q)/n (1e-3).
    :param sweeps: Riccati sweeps per decision (3).
    :param explore_std: exploration noise std on the [-1, 1] action (0.3).
    :param explore_trials: trials that explore, from the first (40; trial 41 is noise-free).
    :param supervise: the supervisor on (True).
    :param gate_reject: the innovation gate rejects a transition (True); False only clips its errors at ``gate``
        sigma (an ablation: the error clipping alone lets a fault's transitions bias the model).
    :param gate_max_run: after this many rejections in a row the gate lets the next transition through (5: half a
        second at 100 ms; a fault's own transitions are 1-3 in a row).
    :param seed: the exploration noise's seed.
    """

    algorithm = "model-hdp"
    PROTOCOL = Protocol(trials=41, exploration="N(0, 0.3^2) on the action in trials 1-40", decision_dt_s=0.1)

    def __init__(self, env=None, *, observation_space=None, action_space=None, seed: int | None = None,
                 **settings):  # fmt: skip
        obs_space = observation_space if observation_space is not None else getattr(env, "observation_space", None)
        act_space = action_space if action_space is not None else getattr(env, "action_space", None)
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
            raise ValueError(f"seed must be an integer or None, got {seed!r}")
        self.env = env
        self.batch = ModelHDPBatch(obs_space, act_space, [seed], **settings)
        self.hp = dict(self.batch.hp, seed=None if seed is None else int(seed))
        self.observation_space, self.action_space = obs_space, act_space

    @property
    def trial(self) -> int:
        return self.batch.trial

    @property
    def gain(self) -> np.ndarray:
        """The current gain K (m, n): u = -K x in the [-1, 1] action units per observation unit."""
        return self.batch.gains[0]

    @property
    def counts(self) -> dict:
        return {k: int(v[0]) for k, v in self.batch.counts.items()}

    def reset_trial(self) -> None:
        self.batch.reset_trial()

    def step(self, obs, reward: float = 0.0, terminated: bool = False) -> np.ndarray:
        """Learn from the transition into ``obs`` (every ``hold_steps`` steps) and return the action."""
        return self.batch.step(np.asarray(obs)[None], reward, terminated)[0]

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """SB3-style action without learning or exploration: (clip(-K x), None)."""
        x = np.asarray(observation, float).ravel()
        u = np.clip(-(self.gain @ x), -1.0, 1.0)
        return self.batch._to_action(u[None])[0], None


__all__ = ["DEFAULTS", "ModelHDP", "ModelHDPBatch"]
