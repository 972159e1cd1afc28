"""The IEEE 39-bus system with three DFIG farms (``WindGrid/IEEE39Wind-v0``, the bus-16 fault 1.0-1.1 s) with and
without supplementary control: the PI loops alone, the three-channel POD, the LQR oracle, and
the learned control, GrHDP as independent learners (one per farm; trial 2 of the online protocol, the weights
carried on from trial 1, as the comparison reports). Plots the area 1 -> 2 tie power, G10's export, the G5 - G10
angle and the farms' voltages and Delta Q_ref, and writes a CSV of each controller's post-fault cost and peaks.

Usage: ``python benchmarks/studies/ieee39_response.py [--out docs/figures] [--seed 0]``
"""

from __future__ import annotations

import argparse
import csv
import io
from pathlib import Path

import gymnasium as gym

import wind_grid_envs  # noqa: F401  (registers the ids)
from agents.atomic_write import write_atomic
from benchmarks.episodes import post_fault_metrics, run_episode

ENV_ID = "WindGrid/IEEE39Wind-v0"
CONTROLLERS = ("PI only", "POD (3 channels)", "GrHDP (one per farm, trial 2)", "LQR (oracle)")


def records(seed: int = 0) -> dict[str, dict]:
    """One episode per controller (GrHDP: two trials, the second recorded)."""
    from agents import LQR, POD, POWER_SYSTEM, GrHDP, InfoFeed, PIBaseline
    from agents.independent import IndependentADP

    out = {}
    env = gym.make(ENV_ID)
    out["PI only"] = run_episode(env, PIBaseline(env), {"seed": seed})
    out["POD (3 channels)"] = run_episode(env, POD(env), {"seed": seed})
    learner = IndependentADP(env, GrHDP, seed=seed, **POWER_SYSTEM)
    run_episode(env, learner, {"seed": seed})  # trial 1, from random weights
    out["GrHDP (one per farm, trial 2)"] = run_episode(env, learner, {"seed": seed})
    fenv = InfoFeed(gym.make(ENV_ID, oracle_state=True))
    out["LQR (oracle)"] = run_episode(fenv, LQR(fenv), {"seed": seed})
    return out


def summary(recs: dict[str, dict]) -> list[dict]:
    rows = []
    for name, rec in recs.items():
        m = post_fault_metrics("ieee39_wind", rec)
        rows.append({"controller": name, "cost": m["cost"], "p_tie_peak_dev_pu": m["p_tie_peak_dev_pu"],
                     "p_g10_peak_dev_pu": m["p_g10_peak_dev_pu"], "p_g10_mode_damping": m["p_g10_mode_damping"],
                     "delta_max_swing_rad": m["delta_max_swing_rad"], "v_farm_min_fault_pu": m["v_farm_min_fault_pu"],
                     "stable": m["stable"]})  # fmt: skip
    return rows


def figure(recs: dict[str, dict], path: Path) -> None:
    from benchmarks.figures import line_panels, save_png

    panels = [("p_tie_mw", "P tie area 1 -> 2 (MW)"), ("p_g10_mw", "G10 export (MW)"),
              ("delta_5_10_rad", "G5 - G10 angle (rad)"), ("v_w1_pu", "farm 1 voltage (pu)"),
              ("q_w2_mvar", "farm 2 Q (Mvar)"), ("dq_ref_w2_pu", "farm 2 Delta Q_ref (pu)")]  # fmt: skip
    curves = {name: {"t": rec["t"], **rec["signals"]} for name, rec in recs.items()}
    save_png(line_panels(curves, panels, "IEEE 39-bus with three DFIG farms: three-phase fault at bus 16, 1.0-1.1 s"),
             path)  # fmt: skip


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("docs/figures"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    recs = records(args.seed)
    rows = summary(recs)
    args.out.mkdir(parents=True, exist_ok=True)
    figure(recs, args.out / "ieee39_response.png")
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    write_atomic(args.out / "ieee39_response.csv", buf.getvalue().encode())
    print("| controller | post-fault cost | P tie peak dev (pu) | G10 export mode damping | G5-G10 swing (rad) |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['controller']} | {r['cost']:.4g} | {r['p_tie_peak_dev_pu']:.4g} | {r['p_g10_mode_damping']:.3f} | "
              f"{r['delta_max_swing_rad']:.4f} |")  # fmt: skip
    print(f"wrote {args.out / 'ieee39_response.png'} and .csv")
    return rows


if __name__ == "__main__":
    main()
