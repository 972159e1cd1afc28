"""Model-HDP's levers, one change at a time, on the paper's three scenarios over seeds; and its sample cost.

Every row runs Model-HDP (:class:`agents.model_hdp.ModelHDP`) with the defaults except the row's change, its
seeds batched (:func:`benchmarks.jobs.train_trial`: the native vector env and the batched learners), the last
trial noise-free and reported, as ``wind-grid-bench compare`` runs it. Per scenario: the mean post-fault cost
relative to the PI loops alone, the seeds better than PI, the worst seed (cost / PI cost), the fraction of the
POD's cost cut reached, and the spread of the learned gain over seeds (Frobenius norm of K, in action units per
observation unit). The "K = k trials" rows give the sample cost: the noise-free k-th trial after k - 1
exploring ones.

``python benchmarks/studies/model_hdp_ablation.py`` (about 10 minutes on 2 cores) writes docs/results/model_hdp.md;
``--seeds 2 --rows default --out /tmp/x.md`` is a smoke run.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import wind_grid_envs  # noqa: E402, F401
from agents import POD, PIBaseline  # noqa: E402
from agents.atomic_write import write_atomic  # noqa: E402
from agents.model_hdp import ModelHDPBatch  # noqa: E402
from benchmarks.episodes import post_fault_metrics, run_episode  # noqa: E402
from benchmarks.jobs import SCENARIOS, train_trial  # noqa: E402

SCENARIO_NAMES = ("two-area-1", "two-area-2", "zhangdong")
#: row -> (settings changed, trials K)
ROWS = {
    "default": ({}, 41),
    "clip only (no gate)": ({"gate_reject": False}, 41),
    "no supervisor": ({"supervise": False}, 41),
    "clip only and no supervisor": ({"gate_reject": False, "supervise": False}, 41),
    "decide every 20 ms": ({"hold_steps": 1}, 41),
    "gamma 0.9": ({"gamma": 0.9}, 41),
    "r_ratio 1e-2": ({"r_ratio": 1e-2}, 41),
    "exploration std 0.1": ({"explore_std": 0.1}, 41),
    "K = 1 trial": ({"explore_trials": 0}, 1),
    "K = 2 trials": ({"explore_trials": 1}, 2),
    "K = 5 trials": ({"explore_trials": 4}, 5),
    "K = 10 trials": ({"explore_trials": 9}, 10),
}
DEFAULT_OUT = ROOT / "docs" / "results" / "model_hdp.md"


def references(scenario: str) -> tuple[float, float]:
    """(PI cost, POD cost) of a scenario, seed 0 (both are deterministic)."""
    env_id, kw = SCENARIOS[scenario]
    env = gym.make(env_id, **kw)
    kind = env.unwrapped.kind
    return tuple(post_fault_metrics(kind, run_episode(env, c(env), {"seed": 0}))["cost"] for c in (PIBaseline, POD))


def run_cell(scenario: str, settings: dict, trials: int, seeds: list[int]) -> dict:
    """One row on one scenario: each seed's reported cost and gain norm, the learners' counts, the wall time."""
    env_id, kw = SCENARIOS[scenario]
    t0 = time.perf_counter()
    venv = gym.make_vec(env_id, num_envs=len(seeds), vectorization_mode="vector_entry_point", **kw)
    batch = ModelHDPBatch(venv.single_observation_space, venv.single_action_space, seeds, **settings)
    for _ in range(trials - 1):
        train_trial(venv, batch, seeds)
    venv.close()
    env = gym.make(env_id, **kw)
    kind = env.unwrapped.kind
    costs, gains, fallbacks = [], [], []
    for i, s in enumerate(seeds):
        agent = batch.learner(i)
        costs.append(post_fault_metrics(kind, run_episode(env, agent, {"seed": s}))["cost"])
        gains.append(float(np.linalg.norm(agent.gain)))
        fallbacks.append(agent.counts["fallback"])
    return {"costs": costs, "gains": gains, "fallbacks": fallbacks, "wall_s": time.perf_counter() - t0}


def cell_text(res: dict, pi: float, pod: float) -> str:
    r = np.array(res["costs"]) / pi
    frac = (1 - r.mean()) / (1 - pod / pi)
    g = np.array(res["gains"])
    return (f"{100 * (r.mean() - 1):+.1f} %, {int((r < 1).sum())}/{len(r)}, worst {r.max():.3f}, "
            f"{100 * frac:.0f} % of POD, \\|K\\| {np.median(g):.0f} [{g.min():.0f}-{g.max():.0f}]")  # fmt: skip


def markdown(table: dict, refs: dict, seeds: int, wall_s: float) -> str:
    lines = ["# Model-HDP: levers and sample cost", "",
             f"Made by `python benchmarks/studies/model_hdp_ablation.py` ({seeds} seeds per cell, {wall_s:.0f} s on "
             f"{os.cpu_count()} cores). Each cell: the mean post-fault cost against the PI loops alone, the seeds "
             "better than PI, the worst seed's cost / PI cost, the share of the POD's cost cut reached, and the "
             "learned gain's Frobenius norm over seeds, median [min-max]. One setting for every scenario: the "
             "defaults of `agents.model_hdp.DEFAULTS` with the row's change.", "",
             "References (post-fault cost): " + "; ".join(f"{s}: PI {pi:.4g}, POD {100 * (pod / pi - 1):+.1f} %"
                                                          for s, (pi, pod) in refs.items()) + ".", "",
             "| row | " + " | ".join(SCENARIO_NAMES) + " |",
             "|---|" + "---|" * len(SCENARIO_NAMES)]  # fmt: skip
    for row, cells in table.items():
        lines.append(f"| {row} | " + " | ".join(cell_text(cells[s], *refs[s]) for s in SCENARIO_NAMES) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=10, help="seeds per cell (default 10)")
    ap.add_argument("--rows", default=",".join(ROWS), help="comma-separated row names (default all)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"markdown table (default {DEFAULT_OUT})")
    args = ap.parse_args(argv)
    rows = [r.strip() for r in args.rows.split(",")]
    unknown = [r for r in rows if r not in ROWS]
    if unknown or args.seeds < 1:
        ap.error(f"unknown rows {unknown}; known: {list(ROWS)}" if unknown else "--seeds must be positive")
    t0 = time.perf_counter()
    refs = {s: references(s) for s in SCENARIO_NAMES}
    table = {}
    for row in rows:
        settings, trials = ROWS[row]
        table[row] = {s: run_cell(s, settings, trials, list(range(args.seeds))) for s in SCENARIO_NAMES}
        print(f"{row:28s} " + " | ".join(cell_text(table[row][s], *refs[s]) for s in SCENARIO_NAMES), flush=True)
    md = markdown(table, refs, args.seeds, time.perf_counter() - t0)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(args.out, md.encode())
    print(f"wrote {args.out}")
    return table


if __name__ == "__main__":
    main()
