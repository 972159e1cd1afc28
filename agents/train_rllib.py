"""Train and evaluate RLlib PPO (new API stack) on the native vector env, on one machine or on a Ray cluster.

One command::

    OMP_NUM_THREADS=1 python -m agents.train_rllib WindGrid/TwoAreaRandom-v0 --out runs/rllib_ppo_two_area

writes ``checkpoint/`` (RLlib's ``Algorithm.save_to_path``: the algorithm, its learner and the RLModule; the
module alone loads with :meth:`RLlibPolicy.load`), ``progress.csv`` (one row per training iteration) and
``evaluation.json``: the post-fault cost of the deterministic policy and of the PI baseline on the fixed scenario
(a random env's paper scenario, or the fixed env itself), the steps trained and the throughput, the same record as
:func:`agents.train_sb3.train`. ``--ray-address auto|HOST:PORT`` trains on a running Ray cluster (the env runners
are Ray actors there; ``local``, the default, starts a Ray instance on this machine). Requires the ``rllib`` extra
(``pip install -e ".[rllib]"``).

How RLlib meets the env. RLlib's new API stack samples with ``SingleAgentEnvRunner``s, each of which builds its
env as ``gym.make_vec(env, num_envs=num_envs_per_env_runner, vectorization_mode=gym_env_vectorize_mode)``
(``AlgorithmConfig.env_runners``: "Set this to VECTOR_ENTRY_POINT in case your env creator [...] already returns a
gym.vector.VectorEnv and you don't need RLlib to vectorize the environments"; RLlib 2.61 docs of
``AlgorithmConfig.env_runners``). An env creator registered with ``ray.tune.registry.register_env`` (RLlib's
"Configuring environments" docs: a string name for a creator that takes the env config) is given by the runner a
``vector_entry_point`` that calls it with ``num_envs`` in its config, so :func:`make_env` returns the project's
native :class:`wind_grid_envs.envs.vector.WindGridVectorEnv` (all sub-envs in one engine call) through
``gym.make_vec(..., vectorization_mode="vector_entry_point")``. Its NEXT_STEP autoreset is the convention the
runner expects (the step after an episode's end returns the reset observation).

Hyperparameters: ``agents/hyperparams/rllib_ppo.yml`` (source and changes stated there). A budget smaller than
one train batch trains one batch of the budget's size (rounded up to whole vector steps): a smoke run.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import shutil
import time
from pathlib import Path

import numpy as np

from wind_grid_envs import ENV_IDS
from wind_grid_envs.optional import require

from .atomic_write import write_atomic
from .train_sb3 import EVAL_SCENARIO, post_fault_cost, write_record
from .train_sb3 import load_hyperparams as _load_entry

ALGO = "rllib-ppo"
#: keys of the yaml entry that are not PPOConfig.training / env_runners / rl_module arguments
_ENV_RUNNER_KEYS = ("num_env_runners", "num_envs_per_env_runner")
_MODULE_KEYS = ("fcnet_hiddens", "fcnet_activation")


def require_rllib(feature: str):
    """``import ray.rllib``, or a :class:`~wind_grid_envs.optional.MissingDependencyError` naming the ``rllib``
    extra (also when Ray is there without RLlib's own dependencies, e.g. ``ray[default]`` without ``dm_tree``)."""
    return require("ray.rllib", feature, extra="rllib")


def load_hyperparams(env_id: str) -> dict:
    """The entry of ``env_id`` in ``hyperparams/rllib_ppo.yml``."""
    return _load_entry("rllib_ppo", env_id)


def make_env(config: dict):
    """RLlib's env creator: ``gym.make_vec(env_id, num_envs, vectorization_mode="vector_entry_point")`` (the native
    vector env) when RLlib asks for ``num_envs``, else ``gym.make(env_id)``. Runs in every env-runner process, so it
    imports :mod:`wind_grid_envs` (which registers the ids) itself.

    :param config: RLlib's env config: ``env_id``, optional ``env_kwargs`` (``gym.make`` arguments) and
        ``num_envs`` (added by RLlib's vector entry point).
    """
    import gymnasium as gym

    import wind_grid_envs  # noqa: F401  (registers the ids in this process)

    kwargs = dict(config.get("env_kwargs") or {})
    if config.get("num_envs") is None:
        return gym.make(config["env_id"], **kwargs)
    return gym.make_vec(config["env_id"], num_envs=int(config["num_envs"]), vectorization_mode="vector_entry_point",
                        **kwargs)  # fmt: skip


def init_ray(address: str | None = None):
    """Connect to Ray unless this process already is: ``auto`` or ``HOST:PORT`` joins a running cluster, ``local``
    or None starts an instance on this machine (one per process; a second ``ray.init`` would fail), as Ray's
    ``address="local"``: a new one even where another cluster is running or ``RAY_ADDRESS`` is set."""
    ray = require("ray", "agents.train_rllib")
    if not ray.is_initialized():
        if address in (None, "local"):
            ray.init(address="local", num_cpus=os.cpu_count(), include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    return ray


class RLlibPolicy:
    """A trained RLlib RLModule as a fixed policy with SB3's ``predict(obs, deterministic)``, so that
    :class:`benchmarks.episodes.PolicyController` and the Gymnasium-API evaluation loops take it as they take an SB3
    model. The deterministic action is the mode of the module's inference action distribution (the mean of its
    diagonal Gaussian), mapped from RLlib's normalised [-1, 1] to the action space's bounds as RLlib's
    ``normalize_actions`` (the default) does before it sends an action to the env.

    :param module: the RLModule (e.g. ``DefaultPPOTorchRLModule``).
    """

    def __init__(self, module):
        self.torch = require("torch", "agents.train_rllib")
        self.module = module
        self.observation_space = module.observation_space
        self.action_space = module.action_space
        self.dist_cls = module.get_inference_action_dist_cls()

    @classmethod
    def load(cls, checkpoint: str | Path) -> RLlibPolicy:
        """The RLModule of an ``Algorithm.save_to_path`` checkpoint (or a module checkpoint folder itself)."""
        require_rllib("loading an RLlib policy")
        from ray.rllib.core import COMPONENT_LEARNER, COMPONENT_LEARNER_GROUP, COMPONENT_RL_MODULE, DEFAULT_MODULE_ID
        from ray.rllib.core.rl_module.rl_module import RLModule

        path = Path(checkpoint).resolve()  # (RLlib reads a relative path as a URI without scheme)
        if not path.is_dir():
            raise FileNotFoundError(f"{path}: no such checkpoint folder")
        module_dir = path / COMPONENT_LEARNER_GROUP / COMPONENT_LEARNER / COMPONENT_RL_MODULE / DEFAULT_MODULE_ID
        return cls(RLModule.from_checkpoint(str(module_dir if module_dir.is_dir() else path)))

    def check_env(self, env) -> None:
        """Refuse an env whose spaces are not the module's (naming both)."""
        if env.observation_space != self.observation_space or env.action_space != self.action_space:
            raise ValueError(f"the policy was trained on observation space {self.observation_space} and action "
                             f"space {self.action_space}; the env has {env.observation_space} and "
                             f"{env.action_space}")  # fmt: skip

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        """``(action, None)`` for one observation or a batch (SB3's signature)."""
        torch = self.torch
        x = np.asarray(obs, np.float32)
        single = x.ndim == len(self.observation_space.shape)
        with torch.no_grad():
            out = self.module.forward_inference({"obs": torch.from_numpy(x[None] if single else x)})
            dist = self.dist_cls.from_logits(out["action_dist_inputs"])
            a = (dist.to_deterministic() if deterministic else dist).sample().numpy()
        low, high = self.action_space.low, self.action_space.high
        a = (low + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * (high - low)).astype(self.action_space.dtype)
        return (a[0] if single else a), None


def _ppo_config(env_id: str, hp: dict, seed: int, batch: int, num_env_runners: int):
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.tune.registry import register_env

    name = f"wind_grid_envs/{env_id}"
    register_env(name, make_env)  # in Ray's registry, which the env-runner actors read

    n_envs = int(hp.pop("num_envs_per_env_runner"))
    hp.pop("num_env_runners", None)
    model = DefaultModelConfig(**{k: hp.pop(k) for k in _MODULE_KEYS if k in hp})
    hp["minibatch_size"] = min(int(hp["minibatch_size"]), batch)
    return (
        PPOConfig()
        .environment(env=name, env_config={"env_id": env_id})
        .env_runners(
            num_env_runners=num_env_runners, num_envs_per_env_runner=n_envs, gym_env_vectorize_mode="vector_entry_point"
        )
        .framework("torch")
        .training(train_batch_size_per_learner=batch, **hp)
        .rl_module(model_config=model)
        .learners(num_learners=0)  # one local learner in the driver (the process that calls train)
        .debugging(seed=seed, log_level="ERROR")
    )


def _train_batch(hp: dict, budget: int, num_env_runners: int) -> int:
    """The train batch: the yaml's, or the budget's (rounded up to whole steps of every sub-env) when smaller."""
    batch = int(hp.pop("train_batch_size_per_learner"))
    if budget >= batch:
        return batch
    width = max(1, num_env_runners) * int(hp["num_envs_per_env_runner"])
    return int(math.ceil(budget / width) * width)


def train(
    env_id: str,
    out: Path,
    timesteps: int | None = None,
    seed: int = 0,
    stdout_log: bool = True,
    curve_points: int = 0,
    ray_address: str | None = None,
    num_env_runners: int | None = None,
) -> dict:
    """Train RLlib PPO on ``env_id`` into ``out`` and evaluate it; returns the ``evaluation.json`` record (the
    fields of :func:`agents.train_sb3.train`'s, ``algo`` = ``rllib-ppo``).

    :param timesteps: the training budget in env steps (default: the yaml's ``n_timesteps``); RLlib trains whole
        iterations of ``train_batch_size_per_learner`` steps, so it may train a little more (``timesteps`` in the
        record is what it sampled and trained on, ``timesteps_requested`` the budget).
    :param stdout_log: print one line per training iteration.
    :param curve_points: evaluate the deterministic policy on the fixed scenario this many times during training
        (evenly spaced, from step 0) and once at the end, into ``learning_curve.csv`` (timesteps, post-fault cost).
    :param ray_address: the Ray cluster to train on (``auto``, ``HOST:PORT``; ``local`` or None: start one on this
        machine); ignored when this process is already connected to Ray.
    :param num_env_runners: remote env runners (Ray actors; default the yaml's); 0 samples in this process.
    """
    require_rllib("agents.train_rllib")
    torch = require("torch", "agents.train_rllib")
    from ray.rllib.utils.metrics import ENV_RUNNER_RESULTS, NUM_ENV_STEPS_SAMPLED_LIFETIME

    torch.set_num_threads(1)
    hp = load_hyperparams(env_id)
    budget = int(timesteps if timesteps is not None else float(hp.pop("n_timesteps")))
    hp.pop("n_timesteps", None)
    runners = int(hp["num_env_runners"] if num_env_runners is None else num_env_runners)
    n_envs = int(hp["num_envs_per_env_runner"])
    batch = _train_batch(hp, budget, runners)
    # compile the engine's kernels here first (numba caches them on disk): an env runner actor that compiles them
    # itself on a cold cache (a fresh clone: about 100 s) outlasts RLlib's sample timeout, and its first
    # iterations come back without any env steps
    make_env({"env_id": env_id, "num_envs": 1}).reset(seed=seed)
    init_ray(ray_address)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    eval_id = EVAL_SCENARIO.get(env_id, env_id)
    t_setup = time.perf_counter()
    algo = _ppo_config(env_id, hp, seed, batch, runners).build_algo()
    setup = time.perf_counter() - t_setup
    try:
        # the env class each sampling env runner built (the native vector env, not a SyncVectorEnv of copies)
        vector_env = sorted(set(algo.env_runner_group.foreach_env_runner(
            lambda er: type(er.env.unwrapped).__name__, local_env_runner=runners == 0)))  # fmt: skip
        # the local env runner's inference module: RLlib syncs the learner's weights into it after every train()
        policy = RLlibPolicy(algo.get_module())
        cost = lambda: post_fault_cost(lambda o: policy.predict(o)[0], eval_id)  # noqa: E731
        curve: list[tuple[int, float]] = []
        every = max(1, budget // curve_points) if curve_points > 0 else 0
        if curve_points > 0:
            curve.append((0, cost()))
        rows, trained, next_at, curve_s = [], 0, every, 0.0
        t0 = time.perf_counter()
        while trained < budget:
            res = algo.train()
            runner_stats = res.get(ENV_RUNNER_RESULTS, {})  # absent after an iteration that sampled nothing
            trained = int(runner_stats.get(NUM_ENV_STEPS_SAMPLED_LIFETIME, trained))
            ret = runner_stats.get("episode_return_mean", float("nan"))
            rows.append((len(rows) + 1, trained, time.perf_counter() - t0, ret))
            if stdout_log:
                print(f"iteration {len(rows)}: {trained} env steps, {rows[-1][2]:.1f} s, "
                      f"episode return mean {ret:.4g}", flush=True)  # fmt: skip
            if curve_points > 0 and trained >= next_at and trained < budget:
                t_c = time.perf_counter()
                curve.append((trained, cost()))
                curve_s += time.perf_counter() - t_c
                next_at = trained + every
        wall = time.perf_counter() - t0
        _save_checkpoint(algo, out / "checkpoint")
    finally:
        algo.stop()
    _write_progress(out / "progress.csv", rows)
    result = {
        "algo": ALGO, "train_env": env_id, "eval_env": eval_id, "timesteps": trained,
        "timesteps_requested": budget, "n_envs": n_envs * max(1, runners), "num_env_runners": runners,
        "num_envs_per_env_runner": n_envs, "vector_env": vector_env, "train_batch_size_per_learner": batch,
        "iterations": len(rows),
        # the whole training loop: sampling, gradient updates, weight syncs (and the learning-curve evaluations,
        # as in train_sb3's wall_s; their share is curve_eval_s); Algorithm construction is setup_s
        "wall_s": wall, "env_steps_per_s": trained / wall, "curve_eval_s": curve_s, "setup_s": setup,
        "ray_address": ray_address or "local",
        "post_fault_cost_trained": cost(),
        "post_fault_cost_pi": post_fault_cost(lambda o: np.zeros(policy.action_space.shape, np.float32), eval_id),
    }  # fmt: skip
    return write_record(out, result, curve if curve_points > 0 else None)


def _save_checkpoint(algo, path: Path) -> None:
    """``algo.save_to_path`` into a sibling folder, then renamed onto ``path``: a reader never sees half of one."""
    tmp = path.with_name(path.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    algo.save_to_path(str(tmp.resolve()))  # an absolute path: RLlib reads a relative one as a URI without scheme
    shutil.rmtree(path, ignore_errors=True)
    os.replace(tmp, path)


def _write_progress(path: Path, rows: list) -> None:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["iteration", "timesteps", "wall_s", "episode_return_mean"])
    w.writerows(rows)
    write_atomic(path, buf.getvalue().encode())


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m agents.train_rllib", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("env_id", choices=list(ENV_IDS), help="the env to train on (an entry of rllib_ppo.yml)")
    ap.add_argument("--out", type=Path, default=None, help="output folder (default: runs/rllib_ppo_ENV)")
    ap.add_argument("--timesteps", type=int, default=None, help="training budget (default: the yaml's n_timesteps)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the model and the envs (default 0)")
    ap.add_argument("--curve-points", type=int, default=0,
                    help="evaluations of the policy during training, into learning_curve.csv")  # fmt: skip
    ap.add_argument("--ray-address", default=None,
                    help="train on this Ray cluster: 'auto' or HOST:PORT (default: start one here)")  # fmt: skip
    ap.add_argument("--num-env-runners", type=int, default=None,
                    help="remote env runners (default: the yaml's; 0 samples in this process)")  # fmt: skip
    args = ap.parse_args(argv)
    if args.timesteps is not None and args.timesteps < 1:
        ap.error(f"--timesteps must be positive, got {args.timesteps}")
    if args.num_env_runners is not None and args.num_env_runners < 0:
        ap.error(f"--num-env-runners must be >= 0, got {args.num_env_runners}")
    out = args.out or Path("runs") / f"rllib_ppo_{args.env_id.split('/')[-1]}"
    res = train(args.env_id, out, args.timesteps, args.seed, curve_points=args.curve_points,
                ray_address=args.ray_address, num_env_runners=args.num_env_runners)  # fmt: skip
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
