"""Train and evaluate the stable-baselines3 baselines (PPO, SAC, TD3) through the native vector env, on the
randomised training distribution or on a fixed paper scenario; evaluate on the paper's fixed scenario.

One command::

    OMP_NUM_THREADS=1 python -m agents.train_sb3 ppo WindGrid/TwoAreaRandom-v0 --out runs/ppo_two_area

writes ``model.zip``, ``progress.csv`` (SB3's CSV logger), ``tensorboard/`` (event files, when the
``tensorboard`` package is installed) and ``evaluation.json``: the post-fault cost of the trained policy and of
the PI baseline on the fixed scenario (a random env's paper scenario, or the fixed env itself), the steps
trained and the throughput. Any ``WindGrid/...`` id with an entry in ``agents/hyperparams/<algo>.yml``
(rl-zoo3 format, read by rl-zoo3 too) can be trained. ``--timesteps`` overrides the budget (a smoke run); SB3
trains whole rollouts, so PPO trains at least ``n_steps x n_envs`` steps (4,096 with the yaml's settings), and
``evaluation.json`` reports the steps actually trained beside the budget asked for.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import time
from pathlib import Path

import numpy as np

from wind_grid_envs import ENV_IDS
from wind_grid_envs.optional import require

from .atomic_write import write_atomic

yaml = require("yaml", "agents.train_sb3")

HERE = Path(__file__).resolve().parent
#: the fixed scenario a random env's policy is evaluated on (a fixed env is evaluated on itself)
EVAL_SCENARIO = {
    "WindGrid/TwoAreaRandom-v1": "WindGrid/TwoArea-v1",
    "WindGrid/ZhangdongRandom-v1": "WindGrid/Zhangdong-v1",
    "WindGrid/TwoAreaRandom-v0": "WindGrid/TwoArea-v0",
    "WindGrid/ZhangdongRandom-v0": "WindGrid/Zhangdong-v0",
}


def load_hyperparams(algo: str, env_id: str) -> dict:
    """The rl-zoo3-format entry of ``env_id`` in ``hyperparams/<algo>.yml``."""
    path = HERE / "hyperparams" / f"{algo}.yml"
    data = yaml.safe_load(path.read_text())
    if env_id not in data:
        raise KeyError(f"{path} has no entry for {env_id}; entries: {sorted(data)}")
    return dict(data[env_id])


def post_fault_cost(policy, env_id: str, seed: int = 0) -> float:
    """Sum of -r after the fault on a fixed scenario, with ``policy(obs) -> action``."""
    import gymnasium as gym

    import wind_grid_envs  # noqa: F401

    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    t_fault = env.unwrapped.core.t_start + 0.5
    cost = 0.0
    while True:
        obs, r, term, trunc, info = env.step(policy(obs))
        if info["t"] > t_fault:
            cost -= r
        if term or trunc:
            return float(cost)


def _curve_callback(base, eval_id: str, every: int, rows: list):
    """An SB3 callback: every ``every`` env steps, the deterministic policy's post-fault cost on ``eval_id``
    appended to ``rows`` as (timesteps, cost): the learning curve."""

    class Curve(base):
        def __init__(self):
            super().__init__()
            self.next_at = 0

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_at:
                policy = self.model
                rows.append((int(self.num_timesteps),
                             post_fault_cost(lambda o: policy.predict(o, deterministic=True)[0], eval_id)))  # fmt: skip
                self.next_at = self.num_timesteps + every
            return True

    return Curve()


def train(
    algo: str,
    env_id: str,
    out: Path,
    timesteps: int | None = None,
    seed: int = 0,
    stdout_log: bool = True,
    curve_points: int = 0,
) -> dict:
    """Train ``algo`` on ``env_id`` into ``out`` and evaluate it; returns the ``evaluation.json`` record.

    :param timesteps: the training budget (default: the yaml's ``n_timesteps``); SB3 may train a little more to
        finish its last rollout (``timesteps`` in the record is what it trained, ``timesteps_requested`` the budget).
    :param stdout_log: also print SB3's log tables and a progress bar.
    :param curve_points: evaluate the deterministic policy on the fixed scenario this many times during training
        (evenly spaced, from step 0) and once at the end, into ``learning_curve.csv`` (timesteps, post-fault cost).
    """
    sb3 = require("stable_baselines3", "agents.train_sb3")
    torch = require("torch", "agents.train_sb3")
    from stable_baselines3.common.logger import Logger, make_output_format
    from stable_baselines3.common.noise import NormalActionNoise
    from stable_baselines3.common.vec_env import VecMonitor

    from wind_grid_envs.sb3 import VecEnvAdapter

    torch.set_num_threads(1)
    hp = load_hyperparams(algo, env_id)
    n_envs = int(hp.pop("n_envs", 1))
    budget = int(timesteps if timesteps is not None else float(hp.pop("n_timesteps")))
    hp.pop("n_timesteps", None)
    policy = hp.pop("policy", "MlpPolicy")
    venv = VecMonitor(VecEnvAdapter(env_id, num_envs=n_envs, seed=seed))  # episode returns in the logs
    if "noise_type" in hp:
        std = float(hp.pop("noise_std"))
        hp.pop("noise_type")
        m = venv.action_space.shape[0]
        hp["action_noise"] = NormalActionNoise(np.zeros(m), std * np.ones(m))
    cls = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[algo]
    out.mkdir(parents=True, exist_ok=True)
    model = cls(policy, venv, seed=seed, device="cpu", verbose=0, **hp)
    formats = [make_output_format("csv", str(out))]
    if stdout_log:
        formats.append(make_output_format("stdout", str(out)))
    try:
        import tensorboard  # noqa: F401

        formats.append(make_output_format("tensorboard", str(out / "tensorboard")))
    except ImportError:
        pass
    model.set_logger(Logger(folder=str(out), output_formats=formats))
    eval_id = EVAL_SCENARIO.get(env_id, env_id)
    curve: list[tuple[int, float]] = []
    callback = None
    if curve_points > 0:
        from stable_baselines3.common.callbacks import BaseCallback

        callback = _curve_callback(BaseCallback, eval_id, max(1, budget // curve_points), curve)
    t0 = time.perf_counter()
    model.learn(total_timesteps=budget, progress_bar=stdout_log and _has_progress_bar(), callback=callback)
    wall = time.perf_counter() - t0
    model.logger.close()
    buf = io.BytesIO()
    model.save(buf)
    write_atomic(out / "model.zip", buf.getvalue())
    trained = int(model.num_timesteps)
    result = {
        "algo": algo, "train_env": env_id, "eval_env": eval_id, "timesteps": trained,
        "timesteps_requested": budget, "n_envs": n_envs, "wall_s": wall,
        # the whole learn() call: rollouts and gradient updates
        "env_steps_per_s": trained / wall,
        # SB3's own "time/fps" at its last log: steps over the time up to that log (for PPO, before the last
        # gradient update, so it reads higher than the figure above)
        "sb3_logged_fps": _last_logged(out / "progress.csv", "time/fps"),
        "post_fault_cost_trained": post_fault_cost(lambda o: model.predict(o, deterministic=True)[0], eval_id),
        "post_fault_cost_pi": post_fault_cost(lambda o: np.zeros(venv.action_space.shape, np.float32), eval_id),
    }  # fmt: skip
    return write_record(out, result, curve if curve_points > 0 else None)


def write_record(out: Path, result: dict, curve: list | None) -> dict:
    """Write a training's ``evaluation.json`` (``result``) and, with a ``curve`` of (timesteps, cost) rows, its
    ``learning_curve.csv`` ending at the trained policy's cost, both atomically; returns ``result``."""
    if curve is not None:
        curve.append((result["timesteps"], result["post_fault_cost_trained"]))
        lines = ["timesteps,post_fault_cost"] + [f"{k},{c:.10g}" for k, c in curve]
        write_atomic(out / "learning_curve.csv", ("\n".join(lines) + "\n").encode())
        result["learning_curve"] = "learning_curve.csv"
    write_atomic(out / "evaluation.json", json.dumps(result, indent=2).encode())
    return result


def _last_logged(path: Path, key: str) -> float | None:
    """The last value of ``key`` in an SB3 ``progress.csv`` (None if it never logged it)."""
    try:
        with open(path, newline="") as fh:
            values = [row[key] for row in csv.DictReader(fh) if row.get(key)]
    except (OSError, KeyError):
        return None
    return float(values[-1]) if values else None


def _has_progress_bar() -> bool:
    try:
        import rich  # noqa: F401
        import tqdm  # noqa: F401

        return True
    except ImportError:
        return False


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m agents.train_sb3", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("algo", choices=["ppo", "sac", "td3"], help="the SB3 algorithm")
    ap.add_argument("env_id", choices=list(ENV_IDS), help="the env to train on")
    ap.add_argument("--out", type=Path, default=None, help="output folder (default: runs/ALGO_ENV)")
    ap.add_argument("--timesteps", type=int, default=None, help="training budget (default: the yaml's n_timesteps)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the model and the envs (default 0)")
    ap.add_argument("--curve-points", type=int, default=0,
                    help="evaluations of the policy during training, into learning_curve.csv")  # fmt: skip
    args = ap.parse_args(argv)
    if args.timesteps is not None and args.timesteps < 1:
        ap.error(f"--timesteps must be positive, got {args.timesteps}")
    out = args.out or Path("runs") / f"{args.algo}_{args.env_id.split('/')[-1]}"
    res = train(args.algo, args.env_id, out, args.timesteps, args.seed, curve_points=args.curve_points)
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
