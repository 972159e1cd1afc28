"""Train and evaluate the stable-baselines3 baselines (PPO, SAC, TD3) on the randomised training distribution,
through the native vector env; evaluate on the paper's fixed scenarios.

One command::

    OMP_NUM_THREADS=1 python -m agents.train_sb3 ppo WindGrid/TwoAreaRandom-v0 --out runs/ppo_two_area

writes ``model.zip``, ``progress.csv`` (SB3's CSV logger), ``tensorboard/`` when the ``tensorboard`` package is
installed, and ``evaluation.json`` (post-fault cost of the trained policy and of the PI baseline on the fixed
scenario). Hyperparameters come from ``agents/hyperparams/<algo>.yml`` (rl-zoo3 format); ``--timesteps``
overrides the budget (a smoke run). The run's wall time and throughput are printed and stored, which is the
documented training budget on this machine.
"""

from __future__ import annotations

import argparse
import io
import json
import time
from pathlib import Path

import numpy as np
import yaml

from .atomic_write import write_atomic

HERE = Path(__file__).resolve().parent
EVAL_SCENARIO = {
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


def train(
    algo: str, env_id: str, out: Path, timesteps: int | None = None, seed: int = 0, stdout_log: bool = True
) -> dict:
    import torch
    from stable_baselines3 import PPO, SAC, TD3
    from stable_baselines3.common.logger import configure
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
    cls = {"ppo": PPO, "sac": SAC, "td3": TD3}[algo]
    out.mkdir(parents=True, exist_ok=True)
    model = cls(policy, venv, seed=seed, device="cpu", verbose=0, **hp)
    fmts = ["csv", "stdout"] if stdout_log else ["csv"]
    try:
        import tensorboard  # noqa: F401

        fmts.append("tensorboard")
    except ImportError:
        pass
    model.set_logger(configure(str(out), fmts))
    t0 = time.perf_counter()
    model.learn(total_timesteps=budget, progress_bar=stdout_log and _has_progress_bar())
    wall = time.perf_counter() - t0
    buf = io.BytesIO()
    model.save(buf)
    write_atomic(out / "model.zip", buf.getvalue())
    eval_id = EVAL_SCENARIO.get(env_id, env_id)
    result = {
        "algo": algo, "train_env": env_id, "eval_env": eval_id, "timesteps": budget, "n_envs": n_envs,
        "wall_s": wall, "env_steps_per_s": budget / wall,
        "post_fault_cost_trained": post_fault_cost(lambda o: model.predict(o, deterministic=True)[0], eval_id),
        "post_fault_cost_pi": post_fault_cost(lambda o: np.zeros(venv.action_space.shape, np.float32), eval_id),
    }  # fmt: skip
    write_atomic(out / "evaluation.json", json.dumps(result, indent=2).encode())
    return result


def _has_progress_bar() -> bool:
    try:
        import rich  # noqa: F401
        import tqdm  # noqa: F401

        return True
    except ImportError:
        return False


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("algo", choices=["ppo", "sac", "td3"])
    ap.add_argument("env_id", choices=sorted(EVAL_SCENARIO))
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--timesteps", type=int, default=None, help="override the yaml budget")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    out = args.out or Path("runs") / f"{args.algo}_{args.env_id.split('/')[-1]}"
    res = train(args.algo, args.env_id, out, args.timesteps, args.seed)
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
