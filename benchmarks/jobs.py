"""The comparison's jobs: one (agent, scenario, seed) each, plus the SB3 training jobs they depend on.

Scenarios (``wind-grid-bench compare --scenarios``). A scenario's name is its env's: the scenario the env id is
registered with (``wind_grid_envs.envs.ENV_IDS``, the name ``wind_grid_envs.marl`` takes too) with hyphens for
underscores, and ``-test`` for a random family's held-out test split (:func:`scenario_alias`):

* ``two-area-1``: ``WindGrid/TwoArea-v1`` (paper Scenario I);
* ``two-area-2``: ``WindGrid/TwoAreaWeak-v1`` (Scenario II);
* ``zhangdong``: ``WindGrid/Zhangdong-v1``;
* ``two-area-random-test``: every scenario of the held-out test split of ``WindGrid/TwoAreaRandom-v1`` (metrics
  are averaged over them; ``stable`` means all of them stayed stable);
* ``two-area-wecc``: ``WindGrid/TwoAreaWECC-v0`` (Scenario I with the farm a WECC type-3 plant), not in
  the default set (``--scenarios two-area-wecc``): the family-trained SB3 agents meet it untrained (they train on
  the DFIG family), a transfer test; the online learners, POD (its own tuning) and LQR work on it as on the others.
* ``ieee39-wind``: ``WindGrid/IEEE39Wind-v0`` (the 39-bus system with three DFIG farms, the bus-16 fault),
  not in the default set: GrHDP and HDP as independent learners, one per farm (:mod:`agents.independent`), the
  POD with one channel per farm (its tuning in agents/pod_settings.toml), the LQR on all three inputs, and the
  family SB3 agents trained on ``WindGrid/IEEE39WindRandom-v0``.

Agents: ``pi`` (PI loops alone), ``hdp`` and ``grhdp`` (online, paper Sec. III-C: trial 1 from random weights,
trial 2 carries the weights on, trial 2 is reported), ``model-hdp`` (HDP with a model network and least-squares
networks, :class:`agents.ModelHDP`: 40 exploring trials, the 41st reported; its seeds run batched, see
:func:`run_batch`), ``ls-hdp`` and ``ls-grhdp`` (model-free, a least-squares quadratic critic,
:mod:`agents.ls_hdp`; the same protocol), each online agent under its class's ``PROTOCOL``
(:mod:`agents.protocol`; ``--protocol family`` draws the trials before the reported one from the random
training family), the engineer's baselines
``pod`` (a power-oscillation damper tuned by the residue method on the linearisation, :class:`agents.POD`; the
random family uses Scenario I's settings, its network) and ``lqr`` (the discrete LQR on the linearised plant with
the reward's weights, an ORACLE: it reads the full state, :class:`agents.LQR`), and the SB3 agents, trained two
ways and then evaluated as fixed, deterministic policies:

* ``ppo``, ``sac``, ``td3`` (``--train-on family``): trained on the train split of the matching random env
  (``TwoAreaRandom`` or ``ZhangdongRandom``), evaluated on the paper scenarios and on the held-out test split;
* ``ppo-scn``, ``sac-scn``, ``td3-scn`` (``--train-on scenario``): trained on the paper scenario itself and
  evaluated on it, the analogue of the online protocol (not on a test split: that would train on it).

``rllib-ppo`` is RLlib's PPO (:mod:`agents.train_rllib`, the ``rllib`` extra), trained like ``ppo`` on the train
split of the matching random env with the same budget (``--sb3-timesteps``), on the Ray cluster of
``--ray-address`` when one is given (in the driver process, its env runners Ray actors on the cluster).

Every SB3 and RLlib training records a learning curve (the deterministic policy's cost on the evaluation scenario at
``CURVE_POINTS`` points of the budget) in ``models/<train_key>/learning_curve.csv``.
"""

from __future__ import annotations

import functools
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


def scenario_alias(env_id: str, split: str | None = None) -> str:
    """The benchmark's name of ``env_id`` (with ``split``, that split of a random family, evaluated in order): the
    scenario the id is registered with, hyphens for underscores, ``-<split>`` appended."""
    from wind_grid_envs.envs import ENV_IDS

    if env_id not in ENV_IDS:
        raise ValueError(f"unknown env id {env_id!r}; known: {sorted(ENV_IDS)}")
    name = ENV_IDS[env_id]["scenario"].replace("_", "-")
    return f"{name}-{split}" if split else name


@dataclass(frozen=True)
class BenchScenario:
    """A scenario of the comparison: the env ``env_id`` (its own scenario), or with ``split`` every scenario of
    that split of a random family in order; ``family_env``: the random env the family-trained agents train on."""

    env_id: str
    family_env: str
    split: str | None = None

    @property
    def name(self) -> str:
        return scenario_alias(self.env_id, self.split)

    @property
    def kwargs(self) -> dict:
        """The env's kwargs (``gym.make(env_id, **kwargs)``)."""
        return {"split": self.split} if self.split else {}


_TWO_AREA_FAMILY, _ZHANGDONG_FAMILY = "WindGrid/TwoAreaRandom-v1", "WindGrid/ZhangdongRandom-v1"
#: every scenario by name
BENCH_SCENARIOS = {
    b.name: b
    for b in (
        BenchScenario("WindGrid/TwoArea-v1", _TWO_AREA_FAMILY),
        BenchScenario("WindGrid/TwoAreaWeak-v1", _TWO_AREA_FAMILY),
        BenchScenario("WindGrid/Zhangdong-v1", _ZHANGDONG_FAMILY),
        BenchScenario(_TWO_AREA_FAMILY, _TWO_AREA_FAMILY, split="test"),
        BenchScenario("WindGrid/TwoAreaWECC-v0", _TWO_AREA_FAMILY),
        BenchScenario("WindGrid/IEEE39Wind-v0", "WindGrid/IEEE39WindRandom-v0"),
    )
}
#: name -> (env id, env kwargs)
SCENARIOS = {name: (b.env_id, b.kwargs) for name, b in BENCH_SCENARIOS.items()}
#: the scenarios ``compare`` runs by default (the paper's and the two-area family's test split)
DEFAULT_SCENARIOS = ("two-area-1", "two-area-2", "zhangdong", "two-area-random-test")
FAMILY_AGENTS = ("ppo", "sac", "td3")
SCENARIO_AGENTS = ("ppo-scn", "sac-scn", "td3-scn")
SB3_AGENTS = FAMILY_AGENTS + SCENARIO_AGENTS
#: RLlib agents (trained on the random family, like FAMILY_AGENTS)
RLLIB_AGENTS = ("rllib-ppo",)
#: every agent trained before its evaluation (a ``models/<train_key>/`` folder)
TRAINED_AGENTS = SB3_AGENTS + RLLIB_AGENTS
#: the online learners: trial after trial on a fresh agent, their protocol their class's ``PROTOCOL``
ONLINE_AGENTS = ("hdp", "grhdp", "model-hdp", "ls-hdp", "ls-grhdp")
AGENTS = ("pi", "hdp", "grhdp", "model-hdp", "ls-hdp", "ls-grhdp", "pod", "lqr") + SB3_AGENTS + RLLIB_AGENTS
#: where an online learner's trials before the reported one come from (``--protocol``; agents.protocol)
PROTOCOLS = ("scenario", "family")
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
    b = BENCH_SCENARIOS[scenario]
    return b.env_id if agent in SCENARIO_AGENTS else b.family_env


@dataclass(frozen=True)
class Job:
    """One evaluation: ``agent`` on ``scenario`` with ``seed`` (weights, training and env seeds)."""

    agent: str
    scenario: str
    seed: int
    sb3_timesteps: int | None = None  # None: the yaml budget
    n_test: int | None = None  # a test split: its first n scenarios (None: all)
    protocol: str = "scenario"  # an online learner's training trials: the scenario's own, or the random family

    def __post_init__(self):
        if self.agent not in AGENTS:
            raise ValueError(f"agent must be one of {AGENTS}, got {self.agent!r}")
        if self.scenario not in SCENARIOS:
            raise ValueError(f"scenario must be one of {tuple(SCENARIOS)}, got {self.scenario!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        if self.protocol not in PROTOCOLS:
            raise ValueError(f"protocol must be one of {PROTOCOLS}, got {self.protocol!r}")
        if self.protocol != "scenario" and self.agent not in ONLINE_AGENTS:
            raise ValueError(f"--protocol {self.protocol} applies to the online agents {ONLINE_AGENTS}, "
                             f"not {self.agent}")  # fmt: skip
        if self.agent in SCENARIO_AGENTS and BENCH_SCENARIOS[self.scenario].split:
            raise ValueError(f"{self.agent} trains on its evaluation scenario; {self.scenario} is a held-out split")

    @property
    def key(self) -> str:
        tail = "" if self.protocol == "scenario" else f"__{self.protocol}"
        return f"{self.agent}__{self.scenario}__s{self.seed}{tail}"

    @property
    def train_key(self) -> str:
        fam = train_env_for(self.scenario, self.agent).split("/")[-1]
        return f"{sb3_algo(self.agent)}__{fam}__s{self.seed}__n{self.sb3_timesteps or 'yaml'}"


def _kind(env) -> str:
    return env.unwrapped.kind


def episodes(scenario: str, seed: int, env, n_test: int | None = None) -> list[dict]:
    """Reset kwargs of the evaluation episodes of ``scenario`` (a split's scenarios in order)."""
    split = BENCH_SCENARIOS[scenario].split
    if not split:
        return [{"seed": seed}]
    n = len(env.unwrapped.distribution.split(split))
    n = n if n_test is None else min(n, n_test)
    return [{"seed": seed, "options": {"scenario_index": k}} for k in range(n)]


def online_class(agent: str):
    """The class of an online agent (:data:`ONLINE_AGENTS`); its ``PROTOCOL`` is the protocol it is compared
    under."""
    from agents import HDP, LSHDP, GrHDP, LSGrHDP, ModelHDP

    return {"hdp": HDP, "grhdp": GrHDP, "model-hdp": ModelHDP, "ls-hdp": LSHDP, "ls-grhdp": LSGrHDP}[agent]


def protocol_of(job: Job):
    """The :class:`agents.protocol.Protocol` a job's online agent runs (its class's, with the job's training)."""
    return online_class(job.agent).PROTOCOL.with_training(job.protocol)


def _controller(job: Job, env, model_dir: Path | None):
    from agents import HDP, LQR, POD, POWER_SYSTEM, GrHDP, PIBaseline
    from agents.independent import IndependentADP, agent_observations

    if job.agent == "pi":
        return PIBaseline(env)
    if job.agent == "pod":
        return POD(env)
    if job.agent == "lqr":
        return LQR(env)
    if job.agent in ONLINE_AGENTS:
        algo = online_class(job.agent)
        kw = POWER_SYSTEM if algo in (GrHDP, HDP) else {}
        if agent_observations(env) is not None:  # several farms: one learner each (agents/independent.py)
            return IndependentADP(env, algo, seed=job.seed, **kw)
        return algo(env, seed=job.seed, **kw)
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
             record_weights: bool = False, oracle: bool = False,
             training: str = "scenario") -> tuple[str, str, list, list]:  # fmt: skip
    """Run a controller on ``scenario``'s evaluation episodes; returns (env id, kind, per-episode metrics, records).

    :param new_controller: ``env -> controller`` (see :func:`benchmarks.episodes.run_episode`), called once per
        episode: return a fresh online learner, or the same fixed policy every time.
    :param trials: trials per episode with the same controller; the last is reported (the online protocol: trial 1
        from random weights, trial 2 carries them on), an earlier trial's weights kept as ``weights_trial1``.
    :param oracle: make the env with ``oracle_state=True`` and wrap it in :class:`agents.InfoFeed` (for the LQR).
    :param training: ``"family"``: trials 1 .. trials-1 are episodes of the scenario's random training family
        (:func:`train_env_for`, split ``train``, reset with seeds ``1000 * seed + k``), the last the scenario's
        (the ``family`` protocol, :mod:`agents.protocol`); ``"scenario"``: every trial is the scenario's.
    """
    env_id, kw = SCENARIOS[scenario]
    env = gym.make(env_id, **kw, **({"oracle_state": True} if oracle else {}))
    if oracle:
        from agents import InfoFeed

        env = InfoFeed(env)
    kind = _kind(env)
    fam = None
    if training == "family" and trials > 1:
        fam_id = train_env_for(scenario)
        fam = gym.make(fam_id, **({"split": "train"} if "Random" in fam_id else {}))
    per, records = [], []
    for reset_kw in episodes(scenario, seed, env, n_test):
        ctl = new_controller(env)
        if fam is None:
            recs = [run_episode(env, ctl, reset_kw, record_weights=record_weights) for _ in range(trials)]
        else:
            recs = [run_episode(fam, ctl, {"seed": 1000 * seed + k}, record_weights=record_weights)
                    for k in range(trials - 1)]  # fmt: skip
            recs.append(run_episode(env, ctl, reset_kw, record_weights=record_weights))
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
    online = job.agent in ONLINE_AGENTS  # an online learner starts afresh on every episode
    protocol = protocol_of(job) if online else None

    def new(env):
        return _controller(job, env, out / "models")

    env_id, kind, per, records = evaluate(job.scenario, new if online else once(new), job.seed, job.n_test,
                                          trials=protocol.trials if online else 1,
                                          record_weights=job.agent in ("hdp", "grhdp"),
                                          oracle=job.agent in ORACLE_AGENTS,
                                          training=protocol.training if online else "scenario")  # fmt: skip
    return write_result(job, out, env_id, kind, per, records, protocol, trace)


def write_result(job: Job, out: Path, env_id: str, kind: str, per: list, records: list, protocol=None,
                 trace: bool = True, extra: dict | None = None) -> dict:  # fmt: skip
    """Write one job's ``results/<key>.json`` (and ``traces/<key>.npz``) atomically from its episodes' metrics
    ``per`` and ``records``; return the result."""
    metrics = average(per)
    result = {"version": RESULT_VERSION, "job": asdict(job), "key": job.key, "kind": kind, "env_id": env_id,
              "n_episodes": len(per), "metrics": metrics, "scenarios": [r["scenario"] for r in records],
              "steps_before": float(np.mean([r["steps_before"] for r in records]))}  # fmt: skip
    if protocol is not None:
        result["protocol"] = protocol.as_dict()
    result.update(extra or {})
    if trace and not BENCH_SCENARIOS[job.scenario].split:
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


def batchable(job: Job) -> bool:
    """Whether a job runs in a batch with the other seeds of its agent and scenario (:func:`run_batch`): a
    Model-HDP learner (:class:`agents.model_hdp.ModelHDPBatch`) on a fixed single-controller scenario (neither a
    split nor a task of several learners, ``agent_observations``) under the scenario protocol."""
    if job.agent != "model-hdp" or job.protocol != "scenario" or BENCH_SCENARIOS[job.scenario].split:
        return False
    from wind_grid_envs.envs.tasks import task_named

    return task_named(scenario_kind(job.scenario)).agent_observations is None


@functools.cache
def scenario_kind(scenario: str) -> str:
    """The kind (task name) of a scenario's env, from the env itself."""
    env_id, kwargs = SCENARIOS[scenario]
    return gym.make(env_id, **kwargs).unwrapped.task.name


def run_batch(jobs: list[Job], out: Path, trace: bool = True) -> list[dict]:
    """Run the jobs of one agent and scenario, every seed's learner in one batch: the training trials on the
    native vector env (N systems in one engine call) with N learners adapting in one compiled call
    (:class:`agents.model_hdp.ModelHDPBatch`), then each seed's reported trial alone on the single env, recorded
    as :func:`run_job` records it. Seed i's learner and env are bit-identical to the seed run alone (its
    sub-env equals a single env reset with its seed; its learner's row does not depend on the others), so each
    result equals :func:`run_job`'s; tests/test_model_hdp.py checks it."""
    from agents.model_hdp import ModelHDPBatch

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if not jobs or len({(j.agent, j.scenario, j.protocol, j.n_test) for j in jobs}) != 1:
        raise ValueError("run_batch needs jobs of one agent, scenario and protocol")
    if not all(batchable(j) for j in jobs):
        raise ValueError(f"not batchable: {[j.key for j in jobs if not batchable(j)]}")
    seeds = [j.seed for j in jobs]
    protocol = protocol_of(jobs[0])
    env_id, kw = SCENARIOS[jobs[0].scenario]
    venv = gym.make_vec(env_id, num_envs=len(seeds), vectorization_mode="vector_entry_point", **kw)
    batch = ModelHDPBatch(venv.single_observation_space, venv.single_action_space, seeds)
    steps_before = np.zeros(len(seeds))
    for _ in range(protocol.trials - 1):
        steps_before += train_trial(venv, batch, seeds)
    venv.close()
    env = gym.make(env_id, **kw)
    results = []
    for i, job in enumerate(jobs):
        rec = run_episode(env, batch.learner(i), {"seed": job.seed})
        rec["steps_before"] = float(steps_before[i])
        results.append(write_result(job, out, env_id, _kind(env), [post_fault_metrics(_kind(env), rec)], [rec],
                                    protocol, trace, {"batched_with": seeds}))  # fmt: skip
    return results


def train_trial(venv, batch, seeds) -> np.ndarray:
    """One trial of every learner of ``batch`` on the vector env (sub-env i reset with ``seeds[i]``), each learning
    until its own episode ends, as :func:`benchmarks.episodes.run_episode` runs one; returns each one's steps."""
    n = len(seeds)
    obs, _ = venv.reset(seed=list(seeds))
    batch.reset_trial()
    active = np.ones(n, bool)
    steps = np.zeros(n)
    action = batch.step(obs, 0.0, False, active=active)
    while True:
        obs, reward, term, trunc, _ = venv.step(action)
        steps += active
        done = (term | trunc) & active
        action = batch.step(obs, reward, term, active=active)  # the ended ones learn their final transition
        active &= ~done
        if not active.any():
            return steps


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
    "ONLINE_AGENTS",
    "ORACLE_AGENTS",
    "PROTOCOLS",
    "RLLIB_AGENTS",
    "SCENARIOS",
    "DEFAULT_SCENARIOS",
    "TRAINED_AGENTS",
    "average",
    "batchable",
    "run_batch",
    "train_trial",
    "write_result",
    "episodes",
    "evaluate",
    "online_class",
    "protocol_of",
    "run_job",
    "sb3_algo",
    "train_sb3_job",
    "write_atomic",
]
