"""``wind-grid-bench``: the paper's comparison and the performance suite.

Commands::

    wind-grid-bench compare [--agents pi,hdp,grhdp,ppo,sac,td3]
                            [--scenarios two-area-1,two-area-2,zhangdong,random-test] [--seeds 5]
                            [--sb3-seeds 1] [--sb3-timesteps N] [--out bench_out] [--workers N]
                            [--ray-address auto|HOST:PORT|local] [--quick]
    wind-grid-bench perf [--quick]

``compare`` writes ``<out>/results/<agent>__<scenario>__s<seed>.json`` (one per job, atomically),
``<out>/traces/*.npz``, ``<out>/report.md``, ``<out>/summary.json`` and ``<out>/figures/*.png``. Re-running
with the same ``--out`` skips finished jobs. ``--quick``: a smoke run (every scenario, PI/HDP/GrHDP/PPO, one
seed, PPO trained for 1,024 steps, two test scenarios) in under 2 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from .jobs import AGENTS, SB3_AGENTS, SCENARIOS, Job


def _csv(value: str, allowed, name: str) -> list[str]:
    items = [v.strip() for v in value.split(",") if v.strip()]
    bad = [v for v in items if v not in allowed]
    if bad or not items:
        raise argparse.ArgumentTypeError(f"--{name}: unknown {bad or value!r}; choose from {','.join(allowed)}")
    return items


def build_jobs(agents, scenarios, seeds: int, sb3_seeds: int, sb3_timesteps: int | None, n_test: int | None):
    jobs = []
    for scen in scenarios:
        for agent in agents:
            n = sb3_seeds if agent in SB3_AGENTS else seeds
            jobs += [Job(agent, scen, s, sb3_timesteps if agent in SB3_AGENTS else None, n_test) for s in range(n)]
    return jobs


def compare(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="wind-grid-bench compare", description="the paper's comparison")
    ap.add_argument("--agents", type=lambda v: _csv(v, AGENTS, "agents"), default=list(AGENTS))
    ap.add_argument("--scenarios", type=lambda v: _csv(v, tuple(SCENARIOS), "scenarios"), default=list(SCENARIOS))
    ap.add_argument("--seeds", type=int, default=5, help="seeds of pi/hdp/grhdp (default 5)")
    ap.add_argument("--sb3-seeds", type=int, default=1, help="training seeds of ppo/sac/td3 (default 1)")
    ap.add_argument("--sb3-timesteps", type=int, default=None, help="SB3 training budget (default: the yaml's)")
    ap.add_argument("--n-test", type=int, default=None, help="random-test: first N test scenarios (default all)")
    ap.add_argument("--out", type=Path, default=Path("bench_out"))
    ap.add_argument("--workers", type=int, default=None, help="local processes (default: the CPU count)")
    ap.add_argument("--ray-address", default=None, help="run on Ray: 'auto', HOST:PORT, or 'local' (start one)")
    ap.add_argument("--quick", action="store_true", help="smoke run, < 2 min on 2 cores")
    args = ap.parse_args(argv)
    for name in ("seeds", "sb3_seeds", "sb3_timesteps", "n_test", "workers"):
        v = getattr(args, name)
        if v is not None and v < (0 if name == "sb3_seeds" else 1):
            ap.error(f"--{name.replace('_', '-')} must be positive, got {v}")
    if args.quick:
        args.agents = [a for a in args.agents if a in ("pi", "hdp", "grhdp", "ppo")]
        args.seeds, args.sb3_seeds = 1, 1
        args.sb3_timesteps = args.sb3_timesteps or 1024
        args.n_test = args.n_test or 2
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from .figures import make_figures
    from .report import write_report
    from .runner import run_jobs

    jobs = build_jobs(args.agents, args.scenarios, args.seeds, args.sb3_seeds, args.sb3_timesteps, args.n_test)
    t0 = time.perf_counter()
    stats = run_jobs(jobs, args.out, args.workers, args.ray_address)
    wall = time.perf_counter() - t0
    meta = {"command": "wind-grid-bench compare " + " ".join(argv if argv is not None else sys.argv[2:]),
            "jobs": f"{len(jobs)} ({stats['ran']} run now, {stats['skipped']} from a previous run)",
            "wall time of this run": f"{wall:.0f} s on {os.cpu_count()} cores"}  # fmt: skip
    report = write_report(args.out, meta)
    figs = make_figures(args.out)
    print(f"{stats['ran']} jobs run, {stats['skipped']} skipped (done before), {stats['trained']} SB3 models trained")
    print(f"report: {report}")
    print(f"figures: {', '.join(str(f) for f in figs) or 'none (no traces of the paper scenarios)'}")
    return 0


def perf(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="wind-grid-bench perf", description="the whole performance suite")
    ap.add_argument("--quick", action="store_true", help="fewer repeats (noisier)")
    ap.add_argument("--num-envs", type=int, default=256)
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from . import perf_agents, perf_envs, perf_sim

    rows = []
    print("== engine vs ANDES (benchmarks/perf_sim.py) ==")
    rows += perf_sim.main(["--repeat", "2" if args.quick else "5"])
    print("\n== environments (benchmarks/perf_envs.py) ==")
    rows += perf_envs.main(["--num-envs", str(args.num_envs), "--steps", "50" if args.quick else "300"])
    print("\n== agents (benchmarks/perf_agents.py) ==")
    rows += perf_agents.main(["--steps", "50" if args.quick else "200"])
    print("\n== summary ==")
    print(f"{'measure':58s} {'value':>14s} {'ratio':>10s}  target")
    for name, value, ratio, target in rows:
        print(f"{name:58s} {value:>14s} {ratio:>10s}  {target}")
    return 0


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    cmd, rest = argv[0], argv[1:]
    if cmd == "compare":
        return compare(rest)
    if cmd == "perf":
        return perf(rest)
    print(f"wind-grid-bench: unknown command {cmd!r} (compare, perf)", file=sys.stderr)
    return 2


__all__ = ["build_jobs", "main"]
