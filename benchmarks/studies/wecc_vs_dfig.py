"""Scenario I's fault (three-phase at B9, 5.0-5.1 s, PI loops only) with the detailed DFIG farm
(``two_area_wind_s1``) and with the WECC generic type-3 plant at the same operating point (``two_area_wecc``),
side by side: the farm's P, Q and terminal voltage, its generator speed, the tie power and the G1-G3
angle. Writes the figure and a CSV of the peaks the docs quote (docs/wecc_vs_dfig.md).

Usage: ``python benchmarks/studies/wecc_vs_dfig.py [--out docs/figures] [--tf 15]``
"""

from __future__ import annotations

import argparse
import csv
import os
from pathlib import Path

import numpy as np

from wind_grid_envs.sim import Simulation, build_system

CASES = {"DFIG farm (two_area_wind_s1)": "two_area_wind_s1", "WECC type-3 plant (two_area_wecc)": "two_area_wecc"}
FARM_MVA = 10.0  # both farms' rating


def traces(case: str, tf: float, dt: float = 0.005) -> dict[str, np.ndarray]:
    """The farm's and the tie's signals of ``case`` through its own scenario fault: P, Q in MW/Mvar, terminal
    voltage and generator speed in pu, P12 in MW (pu on the 1 MVA base), the G1-G3 angle in rad."""
    system = build_system(case)
    sim = Simulation(system, events=system.scenario_events)
    cols = sim.run(tf=tf, t_eval=np.arange(0.0, tf + 1e-9, dt)).columns()
    base = system.case.base_mva
    if system.dfig_ids:
        p, q, v, w = cols["P_W1"], cols["Q_W1"], cols["V_W1"], cols["wr_W1"]
    else:
        p, q, v, w = cols["Pe_REGCA1_1"], cols["Qe_REGCA1_1"], cols["V_REGCA1_1"], cols["wg_WTDTA1_1"]
    return {"t": cols["t"], "p_mw": p * base, "q_mvar": q * base, "v_pu": v, "w_pu": w,
            "p12_mw": cols["P_tie_area1to2_total"] * base, "delta13_rad": cols["delta_G1_G3_rad"]}  # fmt: skip


def peaks(tr: dict[str, np.ndarray], t_fault: float = 5.0) -> dict[str, float]:
    post = tr["t"] >= t_fault
    return {
        "p_pre_mw": float(tr["p_mw"][~post][-1]),
        "p_min_mw": float(tr["p_mw"][post].min()),
        "p_max_mw": float(tr["p_mw"][post].max()),
        "q_max_mvar": float(tr["q_mvar"][post].max()),
        "v_min_pu": float(tr["v_pu"][post].min()),
        "w_max_pu": float(tr["w_pu"][post].max()),
        "w_min_pu": float(tr["w_pu"][post].min()),
        "p12_range_mw": float(np.ptp(tr["p12_mw"][post])),
        "delta13_max_rad": float(tr["delta13_rad"][post].max()),
    }


def figure(all_tr: dict[str, dict], path: Path) -> None:
    from benchmarks.figures import line_panels, save_png

    panels = [("p_mw", "farm P (MW)"), ("q_mvar", "farm Q (Mvar)"), ("v_pu", "farm terminal V (pu)"),
              ("w_pu", "generator speed (pu)"), ("p12_mw", "P12 tie (MW)"),
              ("delta13_rad", "G1-G3 angle (rad)")]  # fmt: skip
    title = "Scenario I, three-phase fault at B9 5.0-5.1 s, PI loops only: DFIG farm vs WECC type-3 plant"
    save_png(line_panels(all_tr, panels, title, lw=1.1), path)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("docs/figures"), help="output folder (default docs/figures)")
    ap.add_argument("--tf", type=float, default=15.0, help="end time, s (default 15)")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    all_tr = {name: traces(case, args.tf) for name, case in CASES.items()}
    figure(all_tr, args.out / "wecc_vs_dfig.png")
    rows = {name: peaks(tr) for name, tr in all_tr.items()}
    keys = list(next(iter(rows.values())))
    tmp = args.out / "wecc_vs_dfig.csv.tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["model", *keys])
        for name, r in rows.items():
            w.writerow([name, *(f"{r[k]:.4g}" for k in keys)])
    os.replace(tmp, args.out / "wecc_vs_dfig.csv")
    for name, r in rows.items():
        print(name + ": " + ", ".join(f"{k} {v:.4g}" for k, v in r.items()))
    print(f"wrote {args.out / 'wecc_vs_dfig.png'} and {args.out / 'wecc_vs_dfig.csv'}")
    return rows


if __name__ == "__main__":
    main()
