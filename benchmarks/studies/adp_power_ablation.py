"""Why the faithful ADP agents do or do not reproduce the paper's claim: an ablation of the online protocol.

Every row is one setting of both agents (:data:`agents.POWER_SYSTEM` with the row's changes), run by the paper's
online protocol on its three scenarios (trial 1 from random weights, trial 2 carries them on and is reported;
cost = sum of -r after the fault, as ``wind-grid-bench compare``) for seeds 0 .. N-1. Per scenario and agent the
table gives:

* the mean trial-2 cost against PI's (%) and the seeds with a lower cost than PI;
* ``div``: runs whose critic diverged (max |J| over trial 2 above 1e3; the true |J| is below 1 / (1 - alpha)
  times the largest |r|, about 25 here);
* ``lock``: runs whose trial 2 costs more than five times PI's (in Zhangdong: the action net saturated at
  Delta Q_ref = -0.1 pu through the fault and after it, bus 15 held near 0.8 pu);
* ``crit``: the mean number of post-fault steps of trial 2 at which the critic's E_c exceeded Tc (where it
  updates, unless the rates are 0).

Rows (``--rows`` picks some by name):

* ``power-system``: :data:`agents.POWER_SYSTEM`, the benchmark's setting; ``cart-pole defaults``: the agents'
  published cart-pole defaults (caps 50/100/80, GrHDP's init_range 1.5, sequential order);
* ``no learning``: every rate 0 (the random initial nets act, frozen);
* ``reward x 0.3 / x 3 / x 10``: ``reward_scale`` (equivalently, thresholds divided by it);
* ``schedule from the fault``: ``lr_clock="disturbance"`` (rates 0.3 at the fault instead of 0.05);
* ``init 0.5 / 1.5``, ``sequential``, ``lr floor 0.005``;
* ``limits small / large``: the env's supplementary-signal limits 0.05 / 0.01 pu and 0.3 / 0.05 pu (default
  0.1 / 0.02);
* ``oracle start frozen / learning``: the action net set to a saturating negative proportional feedback of the
  signal a small grid search found best (two-area: Delta P12 onto the STATCOM's Delta V_ref; Zhangdong:
  Delta V_B15 onto the farm's Delta Q_ref), the other nets random; frozen (rates 0) or learning as usual. It
  tells whether the online adaptation keeps, improves or unlearns a controller known to be good.

Usage: ``OMP_NUM_THREADS=1 python benchmarks/studies/adp_power_ablation.py [--seeds 10] [--rows NAME ...]
[--out docs/results/adp_ablation.md]``; per-row results are cached in ``<out>.d/`` (re-runs skip them).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

SCENARIOS = {"two-area-1": "WindGrid/TwoArea-v0", "two-area-2": "WindGrid/TwoAreaWeak-v0",
             "zhangdong": "WindGrid/Zhangdong-v0"}  # fmt: skip
NO_LEARNING = dict(lr_action=0.0, lr_critic=0.0, lr_reference=0.0, lr_final=0.0)
#: name -> (agent overrides of POWER_SYSTEM, or None for the published defaults; env kwargs; oracle start)
ROWS: dict[str, tuple[dict | None, dict, bool]] = {
    "power-system": ({}, {}, False),
    "cart-pole defaults": (None, {}, False),
    "no learning": (NO_LEARNING, {}, False),
    "reward x 0.3": ({"reward_scale": 0.3}, {}, False),
    "reward x 3": ({"reward_scale": 3.0}, {}, False),
    "reward x 10": ({"reward_scale": 10.0}, {}, False),
    "schedule from the fault": ({"lr_clock": "disturbance"}, {}, False),
    "init 0.5": ({"init_range": 0.5}, {}, False),
    "init 1.5": ({"init_range": 1.5}, {}, False),
    "sequential": ({"cooperative": False}, {}, False),
    "lr floor 0.005": ({"lr_final": 0.005}, {}, False),
    "limits small": ({}, {"dq_max_pu": 0.05, "dv_max_pu": 0.01}, False),
    "limits large": ({}, {"dq_max_pu": 0.3, "dv_max_pu": 0.05}, False),
    "oracle start frozen": (NO_LEARNING, {}, True),
    "oracle start learning": ({}, {}, True),
}
DIVERGED_J = 1e3
LOCK_FACTOR = 5.0


class Tracker:
    """An online ADP agent with a record of its post-fault trial: max |J| and the steps the critic updated."""

    def __init__(self, agent, t_fault_step: int):
        self.agent, self.t_fault_step = agent, t_fault_step
        self.w = agent.w

    def reset_trial(self):
        self.agent.reset_trial()
        self.k, self.max_j, self.critic_steps = 0, 0.0, 0

    def step(self, obs, reward=0.0, terminated=False):
        action = self.agent.step(obs, reward, terminated)
        if self.k > self.t_fault_step:
            self.max_j = max(self.max_j, abs(self.agent._j_prev))
            self.critic_steps += int(self.agent.last_counts[1] > 0)
        self.k += 1
        return action


def oracle_start(agent, kind: str) -> None:
    """Set the action net to u_j = phi(6 phi(-4 x_i)): a saturating negative feedback of observation i (module
    docstring), hidden unit 0 only."""
    i, j = (0, 0) if kind == "zhangdong" else (6, 1)
    agent.w["wa1"][:] = 0.0
    agent.w["wa2"][:] = 0.0
    agent.w["wa1"][0, i] = -4.0
    agent.w["wa2"][j, 0] = 6.0


def _job(args) -> dict:
    row, scen, agent_name, seed = args
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import gymnasium as gym

    import wind_grid_envs  # noqa: F401
    from agents import HDP, POWER_SYSTEM, GrHDP, PIBaseline
    from benchmarks.episodes import post_fault_metrics, run_episode

    over, env_kw, oracle = ROWS[row]
    env = gym.make(SCENARIOS[scen], **env_kw)
    kind = env.unwrapped.kind
    if agent_name == "pi":
        rec = run_episode(env, PIBaseline(env), {"seed": seed})
        return {"cost": post_fault_metrics(kind, rec)["cost"]}
    cls = GrHDP if agent_name == "grhdp" else HDP
    kw = {} if over is None else {**POWER_SYSTEM, **over}
    agent = cls(env, seed=seed, **kw)
    if oracle:
        oracle_start(agent, kind)
    t_fault_step = int(round(0.5 / env.unwrapped.core.dt))  # the env starts 0.5 s before the fault
    ctl = Tracker(agent, t_fault_step)
    out, rec = {}, None
    try:
        for trial in (1, 2):
            rec = run_episode(env, ctl, {"seed": seed})
            out[f"cost{trial}"] = post_fault_metrics(kind, rec)["cost"]
    except FloatingPointError as exc:
        out["error"] = str(exc)
        out.setdefault("cost2", float("nan"))
    out.update(max_j=ctl.max_j, critic_steps=ctl.critic_steps, stable=bool(rec is not None and rec["stable"]))
    return out


def run_row(row: str, seeds: int, workers: int) -> dict:
    """{scenario: {"pi": cost, agent: [per-seed result dicts]}} of one row."""
    jobs = [(row, s, "pi", 0) for s in SCENARIOS] + [(row, s, a, k) for s in SCENARIOS for a in ("grhdp", "hdp")
                                                     for k in range(seeds)]  # fmt: skip
    with ProcessPoolExecutor(workers) as pool:
        res = list(pool.map(_job, jobs))
    out: dict = {s: {"pi": None, "grhdp": [], "hdp": []} for s in SCENARIOS}
    for (_, scen, agent, _), r in zip(jobs, res, strict=True):
        if agent == "pi":
            out[scen]["pi"] = r["cost"]
        else:
            out[scen][agent].append(r)
    return out


def cells(res: dict) -> list[str]:
    """Per scenario and agent: 'mean% vs PI (better/n) div/lock crit'."""
    out = []
    for scen in SCENARIOS:
        pi = res[scen]["pi"]
        for agent in ("grhdp", "hdp"):
            runs = res[scen][agent]
            c = np.array([r["cost2"] for r in runs], float)
            fin = c[np.isfinite(c)]
            mean = 100.0 * (fin.mean() / pi - 1.0) if len(fin) else float("nan")
            better = int(np.sum(fin < pi))
            div = sum(1 for r in runs if not np.isfinite(r["cost2"]) or r["max_j"] > DIVERGED_J)
            lock = int(np.sum(c > LOCK_FACTOR * pi))
            crit = float(np.mean([r["critic_steps"] for r in runs]))
            out.append(f"{mean:+.1f} % ({better}/{len(runs)}) {div}/{lock} {crit:.0f}")
    return out


def markdown(table: dict, seeds: int) -> str:
    heads = [f"{s} {a}" for s in SCENARIOS for a in ("GrHDP", "HDP")]
    lines = ["# The online ADP protocol on the paper's scenarios: an ablation", "",
             f"Generated by `python benchmarks/studies/adp_power_ablation.py --seeds {seeds}` (module docstring: rows "
             "and columns). Each cell: mean trial-2 cost against PI (seeds with a lower cost than PI / seeds), then "
             "`div/lock` (diverged critics / runs above 5x PI's cost), then the mean number of post-fault steps "
             "at which the critic updated.", "",
             "PI costs: " + ", ".join(f"{s} {next(iter(table.values()))[s]['pi']:.4g}" for s in SCENARIOS), "",
             "| setting | " + " | ".join(heads) + " |", "|---|" + "---|" * len(heads)]  # fmt: skip
    for row, res in table.items():
        lines.append(f"| {row} | " + " | ".join(cells(res)) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=10, help="seeds 0 .. N-1 per agent and scenario (default 10)")
    ap.add_argument("--rows", nargs="+", default=list(ROWS), choices=list(ROWS), metavar="ROW",
                    help="rows to run (default all)")  # fmt: skip
    ap.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    ap.add_argument("--out", type=Path, default=Path("adp_ablation.md"),
                    help="Markdown table (default ./adp_ablation.md)")  # fmt: skip
    args = ap.parse_args(argv)
    if args.seeds < 1:
        ap.error("--seeds must be >= 1")
    from agents.atomic_write import write_atomic

    cache = args.out.with_suffix(".d")
    cache.mkdir(parents=True, exist_ok=True)
    table = {}
    for row in args.rows:
        f = cache / f"{row.replace(' ', '_')}__s{args.seeds}.json"
        if f.exists():
            table[row] = json.loads(f.read_text())
        else:
            t0 = time.perf_counter()
            table[row] = run_row(row, args.seeds, args.workers)
            write_atomic(f, json.dumps(table[row]).encode())
            print(f"{row}: {time.perf_counter() - t0:.0f} s", flush=True)
        print(f"| {row} | " + " | ".join(cells(table[row])) + " |", flush=True)
    write_atomic(args.out, markdown(table, args.seeds).encode())
    print(f"wrote {args.out}")
    return table


if __name__ == "__main__":
    main()
