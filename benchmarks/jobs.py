"""The comparison's jobs: one (agent, scenario, seed) each, plus the SB3 training jobs they depend on.

Scenarios (``wind-grid-bench compare --scenarios``):

* ``two-area-1``: ``WindGrid/TwoArea-v0`` (paper Scenario I);
* ``two-area-2``: ``WindGrid/TwoAreaWeak-v0`` (Scenario II);
* ``zhangdong``: ``WindGrid/Zhangdong-v0``;
* ``random-test``: every scenario of the held-out test split of ``WindGrid/TwoAreaRandom-v0`` (metrics are
  averaged over them; ``stable`` means all of them stayed stable);
* ``two-area-wecc``: ``WindGrid/TwoAreaWECC-v0`` (Scenario I with the farm a WECC type-3 plant, issue 15), not in
  the default set (``--scenarios two-area-wecc``): the family-trained SB3 agents meet it untrained (they train on
  the DFIG family), a transfer test; the online learners, POD (its own tuning) and LQR work on it as on the others.
* ``ieee39``: ``WindGrid/IEEE39Wind-v0`` (the 39-bus system with three DFIG farms, the bus-16 fault; issue 16),
  not in the default set: GrHDP and HDP as independent learners, one per farm (:mod:`agents.independent`), the
  POD with one channel per farm (its tuning in agents/pod_settings.toml), the LQR on all three inputs, and the
  family SB3 agents trained on ``WindGrid/IEEE39WindRandom-v0``.

Agents: ``pi`` (PI loops alone), ``hdp`` and ``grhdp`` (online, paper Sec. III-C: trial 1 from random weights,
trial 2 carries the weights on, trial 2 is reported), the engineer's baselines ``pod`` (a power-oscillation damper
tuned by the residue method on the linearisation, :class:`agents.POD`; the random family uses Scenario I's
settings, its network) and ``lqr`` (the discrete LQR on the linearised plant with the reward's weights, an ORACLE:
it reads the full state, :class:`agents.LQR`), and the SB3 agents, trained two ways and then evaluated as
fixed, deterministic policies:

* ``ppo``, ``sac``, ``td3`` (``--train-on family``): trained on the train split of the matching random env
  (``TwoAreaRandom`` or ``ZhangdongRandom``), evaluated on the paper scenarios and on the held-out test split;
* ``ppo-scn``, ``sac-scn``, ``td3-scn`` (``--train-on scenario``): trained on the paper scenario itself and
  evaluated on it, the analogue of the online protocol (not on ``random-test``: that would train on the test
  split).

``rllib-ppo`` is RLlib's PPO (:mod:`agents.train_rllib`, the ``rllib`` extra), trained like ``ppo`` on the train
split of the matching random env with the same budget (``--sb3-timesteps``), on the Ray cluster of
``--ray-address`` when one is given (in the driver process, its env runners Ray actors on the cluster).

Every SB3 and RLlib training records a learning curve (the deterministic policy's cost on the evaluation scenario at
``CURVE_POINTS`` points of the budget) in ``models/<train_key>/learning_curve.csv``.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

from agents.atomic_write import write_atomic
from wind_grid_envs.optional import require

from .episodes import PolicyController, post_fault_metrics, run_episode

SCENARIOS = {
    "two-area-1": ("WindGrid/TwoArea-v0", {}),
    "two-area-2": ("WindGrid/TwoAreaWeak-v0", {}),
    "zhangdong": ("WindGrid/Zhangdong-v0", {}),
    "random-test": ("WindGrid/TwoAreaRandom-v0", {"split": "test"}),
    "two-area-wecc": ("WindGrid/TwoAreaWECC-v0", {}),
    "ieee39": ("WindGrid/IEEE39Wind-v0", {}),
}
#: the scenarios ``compare`` runs by default (the paper's and the test split)
DEFAULT_SCENARIOS = ("two-area-1", "two-area-2", "zhangdong", "random-test")
FAMILY_AGENTS = ("ppo", "sac", "td3")
SCENARIO_AGENTS = ("ppo-scn", "sac-scn", "td3-scn")
SB3_AGENTS = FAMILY_AGENTS + SCENARIO_AGENTS
#: RLlib agents (trained on the random family, like FAMILY_AGENTS)
RLLIB_AGENTS = ("rllib-ppo",)
#: every agent trained before its evaluation (a ``models/<train_key>/`` folder)
TRAINED_AGENTS = SB3_AGENTS + RLLIB_AGENTS
AGENTS = ("pi", "hdp", "grhdp", "pod", "lqr") + SB3_AGENTS + RLLIB_AGENTS
#: agents that read the full state (``gym.make(..., oracle_state=True)``): bounds, not deployable controllers
ORACLE_AGENTS = ("lqr",)
RESULT_VERSION = 1
#: learning-curve evaluations per SB3 training (evenly spaced over the budget; the last at its end)
CURVE_POINTS = 20


def sb3_algo(agent: str) -> str:
    """The algorithm of a trained agent's name: SB3's (``ppo-scn`` -> ``ppo``), or the RLlib agent's own name."""
    return agent if agent in RLLIB_AGENTS else agent.split("-")[0]


def train_env_for(scenario: str, agent: str = "ppo") -> str:
    """The env an SB3 agent evaluated on ``scenario`` trains on: the scenario's own env for the ``-scn``
    agents, else the matching random env."""
    if agent in SCENARIO_AGENTS:
        return SCENARIOS[scenario][0]
    if scenario == "ieee39":
        return "WindGrid/IEEE39WindRandom-v0"
    return "WindGrid/ZhangdongRandom-v0" if scenario == "zhangdong" else "WindGrid/TwoAreaRandom-v0"


@dataclass(frozen=True)
class Job:
    """One evaluation: ``agent`` on ``scenario`` with ``seed`` (weights, training and env seeds)."""

    agent: str
    scenario: str
    seed: int
    sb3_timesteps: int | None = None  # None: the yaml budget
    n_test: int | None = None  # random-test: first n test scenarios (None: all)

    def __post_init__(self):
        if self.agent not in AGENTS:
            raise ValueError(f"agent must be one of {AGENTS}, got {self.agent!r}")
        if self.scenario not in SCENARIOS:
            raise ValueError(f"scenario must be one of {tuple(SCENARIOS)}, got {self.scenario!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        if self.agent in SCENARIO_AGENTS and self.scenario == "random-test":
            raise ValueError(f"{self.agent} trains on its evaluation scenario; random-test is the held-out split")

    @property
    def key(self) -> str:
        return f"{self.agent}__{self.scenario}__s{self.seed}"

    @property
    def train_key(self) -> str:
        fam = train_env_for(self.scenario, self.agent).split("/")[-1]
        return f"{sb3_algo(self.agent)}__{fam}__s{self.seed}__n{self.sb3_timesteps or 'yaml'}"


def _kind(env) -> str:
    return env.unwrapped.kind


def episodes(scenario: str, seed: int, env, n_test: int | None = None) -> list[dict]:
    """Reset kwargs of the evaluation episodes of ``scenario`` (the test split in order for ``random-test``)."""
    if scenario != "random-test":
        return [{"seed": seed}]
    n = len(env.unwrapped.distribution.split("test"))
    n = n if n_test is None else min(n, n_test)
    return [{"seed": seed, "options": {"scenario_index": k}} for k in range(n)]


def _controller(job: Job, env, model_dir: Path | None):
    from agents import HDP, LQR, POD, POWER_SYSTEM, GrHDP, PIBaseline
    from agents.independent import LAYOUT as INDEPENDENT_LAYOUT
    from agents.independent import IndependentADP

    if job.agent == "pi":
        return PIBaseline(env)
    if job.agent == "pod":
        return POD(env)
    if job.agent == "lqr":
        return LQR(env)
    if job.agent in ("hdp", "grhdp"):
        algo = GrHDP if job.agent == "grhdp" else HDP
        if env.unwrapped.kind in INDEPENDENT_LAYOUT:  # several farms: one learner each (agents/independent.py)
            return IndependentADP(env, algo, seed=job.seed, **POWER_SYSTEM)
        return algo(env, seed=job.seed, **POWER_SYSTEM)
    if job.agent in RLLIB_AGENTS:
        from agents.train_rllib import RLlibPolicy

        policy = RLlibPolicy.load(model_dir / job.train_key / "checkpoint")
        policy.check_env(env)
        return PolicyController(policy)
    sb3 = require("stable_baselines3", f"the {job.agent} agent")
    cls = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[sb3_algo(job.agent)]
    path = model_dir / job.train_key / "model.zip"
    return PolicyController(cls.load(path, device="cpu"))


def once(make):
    """``env -> make(env)`` made on the first call only, then returned again (a fixed policy, loaded once)."""
    made = []

    def get(env):
        if not made:
            made.append(make(env))
        return made[0]

    return get


def evaluate(scenario: str, new_controller, seed: int = 0, n_test: int | None = None, trials: int = 1,
             record_weights: bool = False, oracle: bool = False) -> tuple[str, str, list, list]:  # fmt: skip
    """Run a controller on ``scenario``'s evaluation episodes; returns (env id, kind, per-episode metrics, records).

    :param new_controller: ``env -> controller`` (see :func:`benchmarks.episodes.run_episode`), called once per
        episode: return a fresh online learner, or the same fixed policy every time.
    :param trials: trials per episode with the same controller; the last is reported (the online protocol: trial 1
        from random weights, trial 2 carries them on), an earlier trial's weights kept as ``weights_trial1``.
    :param oracle: make the env with ``oracle_state=True`` and wrap it in :class:`agents.InfoFeed` (for the LQR).
    """
    env_id, kw = SCENARIOS[scenario]
    env = gym.make(env_id, **kw, **({"oracle_state": True} if oracle else {}))
    if oracle:
        from agents import InfoFeed

        env = InfoFeed(env)
    kind = _kind(env)
    per, records = [], []
    for reset_kw in episodes(scenario, seed, env, n_test):
        ctl = new_controller(env)
        recs = [run_episode(env, ctl, reset_kw, record_weights=record_weights) for _ in range(trials)]
        rec = recs[-1]
        rec["steps_before"] = sum(len(r["t"]) - 1 for r in recs[:-1])  # env steps of the earlier trials
        if trials > 1 and record_weights:
            rec["weights_trial1"] = recs[0]["weights"]
        per.append(post_fault_metrics(kind, rec))
        records.append(rec)
    return env_id, kind, per, records


def run_job(job: Job, out: Path, trace: bool = True) -> dict:
    """Evaluate one job; write ``results/<key>.json`` (and ``traces/<key>.npz``) atomically; return the result."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    online = job.agent in ("hdp", "grhdp")  # an online learner starts afresh on every episode

    def new(env):
        return _controller(job, env, out / "models")

    env_id, kind, per, records = evaluate(job.scenario, new if online else once(new), job.seed, job.n_test,
                                          trials=2 if online else 1, record_weights=online,
                                          oracle=job.agent in ORACLE_AGENTS)  # fmt: skip
    metrics = average(per)
    result = {"version": RESULT_VERSION, "job": asdict(job), "key": job.key, "kind": kind, "env_id": env_id,
              "n_episodes": len(per), "metrics": metrics, "scenarios": [r["scenario"] for r in records],
              "steps_before": float(np.mean([r["steps_before"] for r in records]))}  # fmt: skip
    if trace and job.scenario != "random-test":
        rec = records[0]
        arrays = {"t": rec["t"], "reward": rec["reward"], **{f"sig_{k}": v for k, v in rec["signals"].items()}}
        for key in ("weights", "weights_trial1"):
            if key in rec:
                arrays[key] = rec[key]
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        (out / "traces").mkdir(parents=True, exist_ok=True)
        write_atomic(out / "traces" / f"{job.key}.npz", buf.getvalue())
    (out / "results").mkdir(parents=True, exist_ok=True)
    write_atomic(out / "results" / f"{job.key}.json", json.dumps(result, indent=1, default=_json).encode())
    return result


def _json(o):
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o)}")


def average(per: list[dict]) -> dict:
    """The metrics of several episodes: means of the finite values; ``stable`` if every one was (and the
    fraction, ``stable_fraction``)."""
    if len(per) == 1:
        return dict(per[0])
    out: dict = {}
    for k in per[0]:
        vals = [p[k] for p in per]
        if k == "stable":
            out["stable"] = bool(all(vals))
            out["stable_fraction"] = float(np.mean(vals))
        else:
            arr = np.array(vals, float)
            fin = arr[np.isfinite(arr)]
            out[k] = float(fin.mean()) if len(fin) else float("nan")
    return out


def train_sb3_job(job: Job, out: Path, ray_address: str | None = None) -> dict:
    """Train the SB3 or RLlib model a job needs (``models/<train_key>/``) unless a previous run left it there.

    :param ray_address: the Ray cluster an RLlib agent trains on (None: a Ray instance started in this process).
    """
    d = out / "models" / job.train_key
    model = d / ("checkpoint" if job.agent in RLLIB_AGENTS else "model.zip")
    if model.exists() and (d / "evaluation.json").exists():
        return json.loads((d / "evaluation.json").read_text())
    if job.agent in RLLIB_AGENTS:
        from agents.train_rllib import train as train_rllib

        return train_rllib(train_env_for(job.scenario, job.agent), d, job.sb3_timesteps, job.seed, stdout_log=False,
                           curve_points=CURVE_POINTS, ray_address=ray_address)  # fmt: skip
    from agents.train_sb3 import train

    return train(sb3_algo(job.agent), train_env_for(job.scenario, job.agent), d, job.sb3_timesteps, job.seed,
                 stdout_log=False, curve_points=CURVE_POINTS)  # fmt: skip


__all__ = [
    "AGENTS",
    "Job",
    "ORACLE_AGENTS",
    "RLLIB_AGENTS",
    "SCENARIOS",
    "DEFAULT_SCENARIOS",
    "TRAINED_AGENTS",
    "average",
    "episodes",
    "evaluate",
    "run_job",
    "sb3_algo",
    "train_sb3_job",
    "write_atomic",
]
