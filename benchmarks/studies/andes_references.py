"""ANDES 2.0 reference trajectories of ``kundur_full`` for disturbances across the network (faults at several
buses, line trips, a fault cleared by tripping its line), written to ``tests/data`` for
tests/test_andes_disturbances.py (the engine's ANDES agreement, uniform and with the step schedule, for faults
and trips anywhere, not only at bus 8).

ANDES is GPL: it is only ever run here, as an external program, in the ``validation`` extra; none of its code is
copied. Each run: ANDES's fixed-step implicit trapezoid at h = 2 ms (its default integrator), PQ loads as
constant impedance (its TDS default), the shipped Toggler (Line_8 at 2 s) disabled unless a disturbance asks
for it, 0-8 s, every 5th step saved (10 ms). Columns: the four machine speeds (pu), the tie power from area 1
to area 2 (sum over Line_4, Line_5, Line_6 at their bus-7 ends, system pu, computed from the saved bus voltages
with each line's r, x, b and its status). ANDES adds steps at switching instants, so after the first event the
saved times are off the 10 ms grid; they are exact times, and the tests evaluate the engine at them.

The extraction is checked against the shipped bus-8 reference (``tests/data/traj_kundur_full_fault8_h0.002.csv``,
made independently): the same disturbance run here must agree with it (printed).

Usage (in a venv with ``pip install -e .[validation]``):
``python benchmarks/studies/andes_references.py [--out tests/data]``
"""

from __future__ import annotations

import argparse
import csv
import math
import os
from pathlib import Path

import numpy as np

#: name -> (faults [(bus, t_on, t_off, rf, xf)], line trips [(line, t)])
DISTURBANCES = {
    "fault5": ([(5, 1.0, 1.08, 0.0, 1e-4)], []),
    "fault7": ([(7, 1.0, 1.1, 0.0, 1e-4)], []),
    "fault9": ([(9, 1.0, 1.1, 0.0, 1e-4)], []),
    "fault10": ([(10, 1.0, 1.08, 0.0, 1e-4)], []),
    "trip_line4": ([], [("Line_4", 1.0)]),
    "trip_line9": ([], [("Line_9", 1.0)]),
    "trip_line8_at2": ([], [("Line_8", 2.0)]),
    "fault6_trip_line2": ([(6, 1.0, 1.1, 0.0, 1e-4)], [("Line_2", 1.1)]),
    "fault8_check": ([(8, 1.0, 1.1, 0.0, 1e-4)], []),
}
TIE = ("Line_4", "Line_5", "Line_6")
TF = 8.0
H = 0.002
SAVE_EVERY = 5


def run(faults, trips):
    import andes

    ss = andes.load(andes.get_case("kundur/kundur_full.xlsx"), setup=False, no_output=True, default_config=True)
    for bus, t_on, t_off, rf, xf in faults:
        ss.add("Fault", {"bus": bus, "tf": t_on, "tc": t_off, "rf": rf, "xf": xf})
    for line, t in trips:
        if (line, t) != ("Line_8", 2.0):
            ss.add("Toggler", {"model": "Line", "dev": line, "t": t})
    ss.setup()
    if ("Line_8", 2.0) not in trips:
        ss.Toggler.u.v[0] = 0  # the shipped Line_8 trip at 2 s
    ss.PFlow.run()
    ss.TDS.config.tstep = H
    ss.TDS.config.tf = TF
    ss.TDS.config.no_tqdm = 1
    ss.TDS.run()
    ts = ss.dae.ts
    t = np.asarray(ts.t)
    x, y = np.asarray(ts.x), np.asarray(ts.y)
    omega = x[:, ss.GENROU.omega.a]
    vm = y[:, ss.Bus.v.a]
    va = y[:, ss.Bus.a.a]
    bus_idx = {int(b): i for i, b in enumerate(ss.Bus.idx.v)}
    v = vm * np.exp(1j * va)
    tie = np.zeros(len(t))
    names = list(ss.Line.idx.v)
    for name in TIE:
        k = names.index(name)
        i, j = bus_idx[int(ss.Line.bus1.v[k])], bus_idx[int(ss.Line.bus2.v[k])]
        ys = 1.0 / complex(ss.Line.r.v[k], ss.Line.x.v[k])
        vi, vj = v[:, i], v[:, j]
        p = np.real(vi * np.conj((vi - vj) * ys + 0.5j * ss.Line.b.v[k] * vi))
        on = np.ones(len(t))
        for line, tt in trips:
            if line == name:
                on[t >= tt - 1e-9] = 0.0  # the saved sample at the trip time is after it (ANDES)
        tie += p * on
    keep = np.arange(0, len(t), SAVE_EVERY)
    cols = {"t": t[keep]}
    for g in range(omega.shape[1]):
        cols[f"omega_G{g + 1}"] = omega[keep, g]
    cols["P_tie_area1to2_total"] = tie[keep]
    return cols


def write(path: Path, cols: dict) -> None:
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(list(cols))
        for row in zip(*cols.values(), strict=True):
            w.writerow([f"{v:.10g}" for v in row])
    os.replace(tmp, path)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="tests/data")
    args = ap.parse_args(argv)
    import andes

    andes.config_logger(stream_level=40)
    out = Path(args.out)
    for name, (faults, trips) in DISTURBANCES.items():
        cols = run(faults, trips)
        if name == "fault8_check":
            ref = np.genfromtxt(out / "traj_kundur_full_fault8_h0.002.csv", delimiter=",", names=True)
            common = np.isin(np.round(ref["t"], 6), np.round(cols["t"], 6))
            sel = np.isin(np.round(cols["t"], 6), np.round(ref["t"][common], 6))
            d_w = max(np.max(np.abs(cols[f"omega_G{g}"][sel] - ref[f"omega_G{g}"][common])) for g in range(1, 5))
            d_p = np.max(np.abs(cols["P_tie_area1to2_total"][sel] - ref["P_tie_area1to2_total"][common]))
            print(f"extraction check vs the shipped bus-8 reference: {common.sum()} samples, "
                  f"max |d omega| {d_w:.2e} pu, max |d P_tie| {d_p:.2e} pu")  # fmt: skip
            continue
        path = out / f"andes_kundur_full_{name}.csv"
        write(path, cols)
        print(f"{path}: {len(cols['t'])} samples, {math.floor(cols['t'][-1])} s")


if __name__ == "__main__":
    main()
