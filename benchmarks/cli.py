"""``wind-grid-bench``: the paper's comparison, the evaluation of a saved agent and the performance suite.

Commands (``wind-grid-bench COMMAND --help`` for each one's options):

* ``compare``: agents x scenarios x seeds; writes ``<out>/results/<agent>__<scenario>__s<seed>.json`` (one per job,
  atomically), ``<out>/traces/*.npz``, ``<out>/report.md``, ``<out>/summary.json`` and ``<out>/figures/*.png``.
  Re-running with the same ``--out`` skips finished jobs.
* ``evaluate``: one saved SB3 model (``model.zip``), RLlib checkpoint folder, ADP checkpoint or the PI baseline on
  a scenario, with the report's metrics.
* ``perf``: the performance suite (engine, envs, agents) with a summary table of ratios.
* ``warmup``: compile every kernel (engine, env, agents) once; numba caches them on disk.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import zipfile
from pathlib import Path

from wind_grid_envs.optional import require

from .jobs import (
    AGENTS,
    BENCH_SCENARIOS,
    DEFAULT_SCENARIOS,
    FAMILY_AGENTS,
    ONLINE_AGENTS,
    PROTOCOLS,
    RLLIB_AGENTS,
    SCENARIOS,
    TRAINED_AGENTS,
    Job,
)

#: what ``--quick`` does, and how long it takes (the README says the same)
QUICK_HELP = (
    "a smoke run: agents pi, hdp, grhdp, model-hdp, ls-hdp, pod, lqr and ppo only (ppo in each --train-on mode; "
    "rllib-ppo too when named), one seed, an SB3 budget of 1,024 steps (PPO trains one rollout), the first two test "
    "scenarios; about 35 s per scenario on 2 cores"
)


def _csv(value: str, allowed, name: str) -> list[str]:
    items = [v.strip() for v in value.split(",") if v.strip()]
    bad = [v for v in items if v not in allowed]
    if bad or not items:
        raise argparse.ArgumentTypeError(f"--{name}: unknown {bad or value!r}; choose from {','.join(allowed)}")
    return items


TRAIN_MODES = ("family", "scenario")


def expand_train_modes(agents: list[str], modes: list[str]) -> list[str]:
    """``ppo``/``sac``/``td3`` in ``agents`` become one agent per training mode (``family``: as named,
    ``scenario``: ``<algo>-scn``); the other agents (and explicit ``-scn`` names) stay as they are."""
    out: list[str] = []
    for a in agents:
        names = [a if m == "family" else f"{a}-scn" for m in modes] if a in FAMILY_AGENTS else [a]
        out += [n for n in names if n not in out]
    return out


def build_jobs(agents, scenarios, seeds: int, sb3_seeds: int, sb3_timesteps: int | None, n_test: int | None,
               protocol: str = "scenario"):  # fmt: skip
    """Every (agent, scenario, seed) job; a scenario-trained SB3 agent skips a test split (its training env
    would be the held-out split); the online agents run ``protocol`` (their training trials' source)."""
    jobs = []
    for scen in scenarios:
        for agent in agents:
            if agent.endswith("-scn") and BENCH_SCENARIOS[scen].split:
                continue
            trained = agent in TRAINED_AGENTS
            n = sb3_seeds if trained else seeds
            prot = protocol if agent in ONLINE_AGENTS else "scenario"
            jobs += [Job(agent, scen, s, sb3_timesteps if trained else None, n_test, prot) for s in range(n)]
    return jobs


def compare_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="wind-grid-bench compare",
        description="The paper's comparison: every agent on every scenario over seeds, a report and the figures.",
    )
    default = [a for a in AGENTS if a not in RLLIB_AGENTS]  # those need the rllib extra: asked for by name
    ap.add_argument("--agents", type=lambda v: _csv(v, AGENTS, "agents"), default=default, metavar="LIST",
                    help=f"comma-separated agents, from {','.join(AGENTS)} (default: all but "
                    f"{','.join(RLLIB_AGENTS)}, which needs the rllib extra)")  # fmt: skip
    ap.add_argument("--scenarios", type=lambda v: _csv(v, tuple(SCENARIOS), "scenarios"),
                    default=list(DEFAULT_SCENARIOS), metavar="LIST",
                    help=f"comma-separated scenarios, from {','.join(SCENARIOS)} (default: "
                    f"{','.join(DEFAULT_SCENARIOS)}; each its env's scenario name with hyphens: "
                    "two-area-random-test = the held-out test split of WindGrid/TwoAreaRandom-v1; two-area-wecc = "
                    "Scenario I with the WECC type-3 plant; ieee39-wind = the 39-bus system with three "
                    "farms)")  # fmt: skip
    ap.add_argument("--train-on", type=lambda v: _csv(v, TRAIN_MODES, "train-on"), default=["family"],
                    metavar="LIST", help="how ppo/sac/td3 train: 'family' (the random train split, evaluated on the "
                    "paper scenarios and the held-out test split), 'scenario' (the paper scenario itself, evaluated "
                    "on it: agents ppo-scn, sac-scn, td3-scn) or both, comma-separated (default family)")  # fmt: skip
    ap.add_argument("--seeds", type=int, default=5, help="seeds of pi and the online agents (default 5)")
    ap.add_argument("--protocol", choices=PROTOCOLS, default="scenario",
                    help="the online agents' trials before the reported one: 'scenario' (each agent's own protocol, "
                    "its PROTOCOL: K trials of the scenario's fault) or 'family' (K-1 trials drawn from the "
                    "scenario's random training family, then the scenario; default scenario)")  # fmt: skip
    ap.add_argument("--sb3-seeds", type=int, default=1, help="training seeds of ppo/sac/td3/rllib-ppo (default 1)")
    ap.add_argument("--sb3-timesteps", type=int, default=None,
                    help="training budget of the SB3 and RLlib agents (default: their yaml's)")  # fmt: skip
    ap.add_argument("--n-test", type=int, default=None, help="a test split: its first N scenarios (default all)")
    ap.add_argument("--out", type=Path, default=Path("bench_out"),
                    help="output folder; a re-run skips its finished jobs (default bench_out)")  # fmt: skip
    ap.add_argument("--workers", type=int, default=None, help="local processes (default: the CPU count)")
    ap.add_argument("--ray-address", default=None,
                    help="run on Ray: 'auto', HOST:PORT, or 'local' (start one); rllib-ppo then trains on that "
                    "cluster (its env runners are Ray actors there)")  # fmt: skip
    ap.add_argument(
        "--batch",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="run model-hdp's seeds of a scenario as one batch (the vector env and the batched learners; "
        "each seed's result is the same either way); --no-batch runs every seed alone (default batch)",
    )
    ap.add_argument("--quick", action="store_true", help=QUICK_HELP)
    return ap


def compare(argv: list[str] | None = None) -> int:
    ap = compare_parser()
    args = ap.parse_args(argv)
    for name in ("seeds", "sb3_seeds", "sb3_timesteps", "n_test", "workers"):
        v = getattr(args, name)
        if v is not None and v < (0 if name == "sb3_seeds" else 1):
            ap.error(f"--{name.replace('_', '-')} must be positive, got {v}")
    if args.quick:
        # (rllib-ppo only if named)
        keep = ("pi", "hdp", "grhdp", "model-hdp", "ls-hdp", "pod", "lqr", "ppo", "ppo-scn") + RLLIB_AGENTS
        args.agents = [a for a in args.agents if a in keep]
        args.seeds, args.sb3_seeds = 1, 1
        args.sb3_timesteps = min(args.sb3_timesteps or 1024, 1024)
        args.n_test = min(args.n_test or 2, 2)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from .figures import make_figures
    from .report import write_report
    from .runner import run_jobs

    agents = expand_train_modes(args.agents, args.train_on)
    jobs = build_jobs(agents, args.scenarios, args.seeds, args.sb3_seeds, args.sb3_timesteps, args.n_test,
                      args.protocol)  # fmt: skip
    t0 = time.perf_counter()
    stats = run_jobs(jobs, args.out, args.workers, args.ray_address, batch=args.batch)
    wall = time.perf_counter() - t0
    meta = {"command": "wind-grid-bench compare " + " ".join(argv if argv is not None else sys.argv[2:]),
            "jobs": f"{len(jobs)} ({stats['ran']} run now, {stats['skipped']} from a previous run)",
            "wall time of this run": f"{wall:.0f} s on {os.cpu_count()} cores"}  # fmt: skip
    figs = make_figures(args.out)
    report = write_report(args.out, meta, figures=figs)
    print(f"{stats['ran']} jobs run, {stats['skipped']} skipped (done before), {stats['trained']} SB3/RLlib models "
          "trained")  # fmt: skip
    print(f"report: {report}")
    print(f"figures: {', '.join(str(f) for f in figs) or 'none (no traces of the paper scenarios)'}")
    return 0


# -- evaluate ------------------------------------------------------------------------------------------------------
def _sb3_algorithm(path: Path) -> str:
    """ppo, sac or td3, from the policy class stored in an SB3 model zip."""
    with zipfile.ZipFile(path) as z:
        data = json.loads(z.read("data"))
    module = str(data.get("policy_class", {}).get("__module__", ""))
    for algo in ("sac", "td3"):
        if f".{algo}." in module:
            return algo
    if module == "stable_baselines3.common.policies":  # ActorCriticPolicy: PPO (the only on-policy agent here)
        return "ppo"
    raise ValueError(f"{path}: cannot tell the SB3 algorithm from its policy class {module!r}; pass --algo")


def load_controller(model: str, algo: str | None = None, frozen: bool = False):
    """``(name, env -> controller)`` for ``wind-grid-bench evaluate``: ``pi`` (the PI baseline), an RLlib
    checkpoint folder (``rllib-ppo``: ``models/<train_key>/checkpoint``, the ``rllib`` extra), an SB3 model
    zip (``algo`` ppo/sac/td3, else read from the zip) or an ADP checkpoint (GrHDP or HDP from its header).

    An ADP agent adapts online from the checkpoint's weights (restored for every episode) unless ``frozen``, when
    it acts with ``predict`` only. A model whose spaces differ from the env's is refused naming both.
    """
    from agents import HDP, GrHDP, PIBaseline
    from agents.adp_base import checkpoint_algorithm

    from .episodes import PolicyController

    if model == "pi":
        return "pi", PIBaseline
    path = Path(model)
    if path.is_dir() and (path / "rllib_checkpoint.json").is_file():
        from agents.train_rllib import RLlibPolicy

        rllib_policy = RLlibPolicy.load(path)

        def rllib_controller(env):
            rllib_policy.check_env(env)
            return PolicyController(rllib_policy)

        return "rllib-ppo", rllib_controller
    give = "give 'pi', an SB3 model.zip, an RLlib checkpoint folder or an ADP checkpoint"
    if path.is_dir():
        inside = [p.name for p in sorted(path.iterdir())[:6]]
        raise FileNotFoundError(f"MODEL {model!r} is a folder but not an RLlib checkpoint (it has no "
                                f"rllib_checkpoint.json; it holds {inside or 'nothing'}): {give}")  # fmt: skip
    if not path.is_file():
        raise FileNotFoundError(f"MODEL {model!r}: no such file ({give})")
    adp = checkpoint_algorithm(path)  # (an ADP checkpoint's payload is a zip too: read its header first)
    if adp is None and zipfile.is_zipfile(path):
        algo = algo or _sb3_algorithm(path)
        sb3 = require("stable_baselines3", f"evaluating a {algo.upper()} model")
        from stable_baselines3.common.utils import check_for_correct_spaces

        policy = getattr(sb3, algo.upper()).load(path, device="cpu")

        def sb3_controller(env):
            check_for_correct_spaces(env, policy.observation_space, policy.action_space)
            return PolicyController(policy)

        return algo, sb3_controller
    if adp not in ("grhdp", "hdp"):
        raise ValueError(f"MODEL {model!r} is neither an SB3 model zip nor a GrHDP/HDP checkpoint")
    cls = GrHDP if adp == "grhdp" else HDP

    def adp_controller(env):
        agent = cls.load(path, env=env)
        return PolicyController(agent) if frozen else agent

    return adp, adp_controller


def metric_rows(kind: str, metrics: dict) -> list[tuple[str, str]]:
    """(report column name, value) of every report column of ``kind`` present in ``metrics``."""
    from .report import COLUMNS

    rows = []
    for key, name, _better in COLUMNS[kind]:
        if key not in metrics:
            continue
        v = metrics[key]
        if key == "stable":
            text = "yes" if v else "no"
            if "stable_fraction" in metrics:
                text += f" ({metrics['stable_fraction']:.0%} of the episodes)"
        else:
            text = f"{v:.4g}" if isinstance(v, float) and math.isfinite(v) else "n/a"
        rows.append((name, text))
    return rows


def evaluate_cmd(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="wind-grid-bench evaluate",
        description="Evaluate a saved agent on a scenario and print the report's metrics.",
    )
    ap.add_argument("model", metavar="MODEL", help="'pi', an SB3 model zip (PPO/SAC/TD3), an RLlib checkpoint "
                    "folder (rllib-ppo) or a GrHDP/HDP checkpoint")  # fmt: skip
    ap.add_argument("--scenario", choices=list(SCENARIOS), default="two-area-1",
                    help="the scenario (default two-area-1; two-area-random-test: the held-out test "
                    "split)")  # fmt: skip
    ap.add_argument("--seed", type=int, default=0, help="env seed (default 0)")
    ap.add_argument("--n-test", type=int, default=None, help="a test split: its first N scenarios (default all)")
    ap.add_argument("--algo", choices=list(FAMILY_AGENTS), default=None,
                    help="the SB3 algorithm of a model zip (default: read from the zip)")  # fmt: skip
    ap.add_argument("--frozen", action="store_true",
                    help="an ADP agent acts without adapting (default: it adapts online, as deployed)")  # fmt: skip
    ap.add_argument("--json", type=Path, default=None, help="also write the metrics to this JSON file")
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from agents import CheckpointError

    from .jobs import average, evaluate
    from .report import cell

    try:
        name, new = load_controller(args.model, args.algo, args.frozen)
        env_id, kind, per, records = evaluate(args.scenario, new, args.seed, args.n_test)
    except (OSError, ValueError, CheckpointError) as exc:
        print(f"wind-grid-bench evaluate: error: {exc}", file=sys.stderr)
        return 2
    metrics = average(per)
    print(f"{name} ({args.model}) on {args.scenario} ({env_id}), seed {args.seed}, {len(per)} episode(s)")
    print("| metric | value |\n|---|---|")
    for metric, text in metric_rows(kind, metrics):
        print(f"| {cell(metric)} | {text} |")
    if args.json is not None:
        args.json.write_text(json.dumps({"model": args.model, "agent": name, "scenario": args.scenario,
                                         "env_id": env_id, "metrics": metrics}, indent=1))  # fmt: skip
    return 0


# -- perf, warmup --------------------------------------------------------------------------------------------------
def perf(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="wind-grid-bench perf", description="The whole performance suite.")
    ap.add_argument(
        "--quick", action="store_true", help="a smoke run: one repeat, batches of 16, 20 steps (the ratios mean little)"
    )
    ap.add_argument("--num-envs", type=int, default=256, help="sub-envs of the vector-env benchmark (default 256)")
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from .studies import lane_major_probe, perf_agents, perf_envs, perf_floor, perf_learners, perf_sim

    num_envs = min(args.num_envs, 16) if args.quick else args.num_envs
    rows = []
    print("== engine vs ANDES (benchmarks/studies/perf_sim.py) ==")
    rows += perf_sim.main(["--repeat", "1", "--batch", "16"] if args.quick else ["--repeat", "5"])
    print("\n== environments (benchmarks/studies/perf_envs.py) ==")
    rows += perf_envs.main(["--num-envs", str(num_envs), "--steps", "20" if args.quick else "300"])
    print("\n== agents (benchmarks/studies/perf_agents.py) ==")
    rows += perf_agents.main(["--steps", "20" if args.quick else "200"])
    print("\n== a seed study of an online learner (benchmarks/studies/perf_learners.py) ==")
    rows += perf_learners.main(["--seeds", "2", "--rounds", "1"] if args.quick else [])
    print("\n== the floors behind the targets (benchmarks/studies/perf_floor.py) ==")
    rows += perf_floor.main([])
    print("\n== a lane-major batch layout, probed (benchmarks/studies/lane_major_probe.py) ==")
    rows += lane_major_probe.main(["--batch", "256"])
    print("\n== summary ==")
    print(f"{'measure':58s} {'value':>14s} {'ratio':>10s}  target")
    for name, value, ratio, target in rows:
        print(f"{name:58s} {value:>14s} {ratio:>10s}  {target}")
    return 0


def warmup(argv: list[str] | None = None) -> int:
    argparse.ArgumentParser(
        prog="wind-grid-bench warmup",
        description="Compile every kernel once (the engine's, the envs' step update, the ADP agents' adaptation); "
        "numba caches the machine code on disk, so later processes start in about a second.",
    ).parse_args(argv)
    import gymnasium as gym
    import numpy as np

    import wind_grid_envs  # noqa: F401
    from agents import GrHDP
    from wind_grid_envs.sim.engine.warmup import warmup as warmup_engine

    t0 = time.perf_counter()
    warmup_engine(report=lambda name, s: print(f"engine, {name}: {s:.1f} s", flush=True))
    t1 = time.perf_counter()
    env = gym.make("WindGrid/TwoArea-v0")
    obs, _ = env.reset(seed=0)
    agent = GrHDP(env, seed=0)
    reward = 0.0
    for _ in range(3):
        obs, reward, *_ = env.step(agent.step(obs, reward, False))
    agent.predict(obs)
    env.step(np.zeros(env.action_space.shape, np.float32))
    print(f"env step update and ADP adaptation: {time.perf_counter() - t1:.1f} s")
    print(f"every kernel compiled and cached in {time.perf_counter() - t0:.1f} s")
    return 0


COMMANDS = {
    "compare": (compare, "the paper's comparison: agents x scenarios x seeds, report and figures"),
    "evaluate": (evaluate_cmd, "a saved SB3 model, ADP checkpoint or the PI baseline on a scenario"),
    "perf": (perf, "the performance suite (engine, envs, agents) with a table of ratios"),
    "warmup": (warmup, "compile every kernel once (about 2 min from a cold cache; then cached on disk)"),
}


def main(argv: list[str] | None = None) -> int:
    from wind_grid_envs.sim.cli import plain_warnings

    plain_warnings("wind-grid-bench")
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(
        prog="wind-grid-bench",
        description="The paper's comparison, the evaluation of saved agents and the performance suite.",
        epilog="'wind-grid-bench COMMAND --help' lists a command's options.",
    )
    sub = ap.add_subparsers(dest="cmd", metavar="COMMAND")
    for name, (_fn, text) in COMMANDS.items():
        sub.add_parser(name, help=text, add_help=False)
    if not argv or argv[0] in ("-h", "--help"):
        ap.print_help()
        return 0
    cmd, rest = argv[0], argv[1:]
    if cmd not in COMMANDS:
        print(f"wind-grid-bench: unknown command {cmd!r} ({', '.join(COMMANDS)})", file=sys.stderr)
        return 2
    return COMMANDS[cmd][0](rest)


__all__ = ["build_jobs", "compare_parser", "load_controller", "main", "metric_rows"]
