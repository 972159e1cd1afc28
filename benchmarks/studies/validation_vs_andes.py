"""The simulator against ANDES 2.0, measured: power flow, a three-phase fault and the electromechanical modes of
every validation case with an ANDES reference in ``tests/data`` (ANDES 2.0.0 runs of the same data: its numbers
only). Writes ``docs/results/validation.json``, from which the documentation's Validation page builds its table;
the test suite asserts the same comparisons against their tolerances (tests/test_andes_validation.py,
tests/test_andes_families.py, tests/test_ieee39.py) and that this file is current (tests/test_docs.py)::

    python benchmarks/studies/validation_vs_andes.py                  # every case, writes the JSON
    python benchmarks/studies/validation_vs_andes.py --cases kundur_andes --out /tmp/validation.json

Each comparison:

* power flow: the largest difference of bus voltage magnitude (pu) and angle (rad) against ANDES's ``pflow``;
* the fault (1.0-1.1 s, x = 1e-4 pu, 10 s at h = 2 ms, ANDES's step): the largest rotor-speed difference (pu),
  bus-voltage difference (pu) and, on Kundur's system, tie-power difference (% of its range) at every sample of
  the reference; for the references sampled every 10 ms, whose samples ANDES inserts at the event times, the
  samples within 11 ms of the fault and its clearing are left out;
* Kundur's system also through eight more disturbances and at three integration settings (:func:`disturbances`);
* modes: the oscillatory eigenvalues between 0.2 and 3 Hz of the linearisation and of ANDES's state matrix,
  paired in frequency order: the largest relative frequency difference and damping-ratio difference
  (percentage points), and the state counts.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
OUT = ROOT / "docs" / "results" / "validation.json"
#: case -> (ANDES case, fault bus, ANDES's trajectory of that fault, leave out its event samples); ANDES's power flow
#: and eigenvalues of the case are ``<ANDES case>_pflow_bus.csv`` and ``<ANDES case>_eigenvalues.csv``
FAMILIES = ("kundur_sexs", "kundur_exst1", "kundur_esdc2a", "kundur_esst3a", "kundur_ieeeg1")
CASES = {
    "kundur_andes": ("kundur_full", 8, "traj_kundur_full_fault8_h0.002.csv", False),
    **{case: (case, 8, f"traj_{case}_fault8_10ms.csv", True) for case in FAMILIES},
    "ieee14": ("ieee14_full", 4, "traj_ieee14_full_fault4_10ms.csv", True),
    "ieee39": ("ieee39_full", 16, "traj_ieee39_fault16_10ms.csv", False),
}
#: the test suite's tolerances for these comparisons
TOLERANCES = {"power_flow_pu": 1e-6, "speed_pu": 2e-4, "voltage_pu": 0.02, "tie_pct_of_range": 2.0,
              "mode_freq_rel": 0.02, "mode_damping_pp": 0.5}  # fmt: skip
#: the modes compared, Hz
MODE_BAND_HZ = (0.2, 3.0)


def _csv(name: str) -> np.ndarray:
    return np.genfromtxt(DATA / name, delimiter=",", names=True, dtype=None, encoding="utf-8")


def _modes(lam: np.ndarray) -> list[tuple[float, float]]:
    f = np.abs(lam.imag) / (2 * np.pi)
    keep = (lam.imag > 0) & (f > MODE_BAND_HZ[0]) & (f < MODE_BAND_HZ[1])
    return sorted(zip(f[keep].tolist(), (-lam.real[keep] / np.abs(lam[keep])).tolist(), strict=True))


def measure(case: str) -> dict:
    """Every comparison of ``case`` against its ANDES reference (module docstring)."""
    from wind_grid_envs.sim import BusFault, Simulation, build_system
    from wind_grid_envs.sim.studies.modal import modal_analysis

    andes, bus, traj, skip_events = CASES[case]
    system = build_system(case)
    pf = _csv(f"{andes}_pflow_bus.csv")
    names = pf.dtype.names  # the bus id first; |V| and the angle by their names in ANDES's exports
    vm_col = next(c for c in ("v_pu", "v") if c in names)
    va_col = next(c for c in ("a_rad", "theta_rad", "a") if c in names)
    v = np.array([system.pf.v[system.bus_pos[int(b)]] for b in pf[names[0]]])
    ref = _csv(traj)
    sim = Simulation(system, events=[BusFault(bus, 1.0, 1.1, r=0.0, x=1e-4)], h=0.002)
    cols = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"]).columns()
    if not sim.stable[0]:
        raise RuntimeError(f"{case}: the bus-{bus} fault lost stability here: {sim.status_text()}")
    keep = np.ones(len(ref), bool)
    if skip_events:
        keep = (np.abs(ref["t"] - 1.0) > 0.011) & (np.abs(ref["t"] - 1.1) > 0.011)
    speeds = [k for k in ref.dtype.names if k.startswith("omega_")]
    volts = [k for k in ref.dtype.names if k.startswith("V_B")]
    out = {
        "andes_case": andes,
        "buses": len(system.bus_ids),
        "power_flow_v_pu": float(np.max(np.abs(np.abs(v) - pf[vm_col]))),
        "power_flow_angle_rad": float(np.max(np.abs(np.angle(v) - pf[va_col]))),
        "fault": f"three-phase at bus {bus}, 1.0-1.1 s, h = 2 ms",
        "speed_pu": max(float(np.max(np.abs(cols[k] - ref[k])[keep])) for k in speeds),
        "voltage_pu": max(float(np.max(np.abs(cols[k] - ref[k])[keep])) for k in volts),
    }
    if "P_tie_area1to2_total" in ref.dtype.names:
        tie = ref["P_tie_area1to2_total"]
        out["tie_pct_of_range"] = float(100 * np.max(np.abs(cols["P_tie_area1to2_total"] - tie)[keep]) / np.ptp(tie))
    e = _csv(f"{andes}_eigenvalues.csv")  # the real and imaginary parts by their names in ANDES's exports
    re_col, im_col = (next(c for c in names if c in e.dtype.names) for names in (("re", "real"), ("im", "imag")))
    lam_ref = e[re_col] + 1j * e[im_col]
    ours = modal_analysis(system)
    mine, theirs = _modes(ours.eigenvalues), _modes(lam_ref)
    if len(mine) != len(theirs):
        raise RuntimeError(f"{case}: {len(mine)} modes in {MODE_BAND_HZ} Hz here, {len(theirs)} in ANDES")
    out["states"], out["states_andes"] = int(len(ours.eigenvalues)), int(len(lam_ref))
    out["modes"] = [[f, z, fr, zr] for (f, z), (fr, zr) in zip(mine, theirs, strict=True)]
    out["mode_freq_rel"] = max(abs(f - fr) / fr for f, _, fr, _ in out["modes"])
    out["mode_damping_pp"] = max(100 * abs(z - zr) for _, z, _, zr in out["modes"])
    return out


#: the integration settings the disturbances of Kundur's system are compared at: label -> (h, coarse multiple)
SETTINGS = {"h = 2 ms": (0.002, 1), "h = 5 ms": (0.005, 1), "2 ms, 5 x 2 ms outside 0.1 s": (0.002, 5)}


def _describe(faults, trips) -> str:
    parts = [f"three-phase fault at bus {b}, {t_on:g}-{t_off:g} s" for b, t_on, t_off, _, _ in faults]
    return "; ".join(parts + [f"{line} opened at {t:g} s" for line, t in trips])


def disturbance_errors(system, faults, trips, ref: np.ndarray, h: float, coarse: int) -> tuple[float, float]:
    """One disturbance of Kundur's system (``faults`` as (bus, t_on, t_off, r, x), ``trips`` as (line, t), the
    form of ``andes_references.DISTURBANCES``) against ANDES's trajectory ``ref``, at step ``h`` and ``coarse`` x
    ``h`` outside 0.1 s after each event: the largest rotor-speed difference (pu) and tie-power difference (a
    fraction of its range) at every reference sample but the switching instants (ANDES saves the sample there
    after the switching, this engine before it). A run that loses stability raises ``RuntimeError``."""
    from wind_grid_envs.sim import BusFault, LineTrip, Simulation

    events = [BusFault(b, t_on, t_off, r=rf, x=xf) for b, t_on, t_off, rf, xf in faults]
    events += [LineTrip(line, t) for line, t in trips]
    sim = Simulation(system, events=events, h=h, coarse_step_multiple=coarse, event_window_s=0.1)
    cols = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"]).columns()
    if not sim.stable[0]:
        raise RuntimeError(f"{_describe(faults, trips)} at h = {h} s x{coarse}: lost stability: {sim.status_text()}")
    switching = np.array([e for f in faults for e in f[1:3]] + [t for _, t in trips])
    keep = np.min(np.abs(ref["t"][:, None] - switching[None, :]), axis=1) > 1e-6
    speed = max(float(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])[keep])) for i in range(1, 5))
    tie = ref["P_tie_area1to2_total"]
    return speed, float(np.max(np.abs(cols["P_tie_area1to2_total"] - tie)[keep]) / np.ptp(tie))


def disturbances() -> dict:
    """``kundur_andes`` against ANDES for the bus-8 fault and the eight disturbances across the network of
    ``benchmarks/studies/andes_references.py`` (faults at buses 5, 7, 9, 10, three line trips, a fault cleared by
    a trip), at each of :data:`SETTINGS` (:func:`disturbance_errors`; the tie power in % of its range)."""
    from benchmarks.studies.andes_references import DISTURBANCES
    from wind_grid_envs.sim import build_system

    system = build_system("kundur_andes")
    items = {"fault8": (DISTURBANCES["fault8_check"], "traj_kundur_full_fault8_h0.002.csv")}
    items.update({n: (d, f"andes_kundur_full_{n}.csv") for n, d in DISTURBANCES.items() if n != "fault8_check"})
    out = {}
    for name, ((faults, trips), file) in items.items():
        ref = _csv(file)
        row = {"disturbance": _describe(faults, trips)}
        for label, (h, coarse) in SETTINGS.items():
            speed, tie = disturbance_errors(system, faults, trips, ref, h, coarse)
            row[label] = {"speed_pu": speed, "tie_pct_of_range": 100 * tie}
        out[name] = row
    return out


def within_tolerances(row: dict) -> list[str]:
    """The comparisons of one case's row that exceed the test suite's tolerances (empty: all within)."""
    t = TOLERANCES
    checks = [("power_flow_v_pu", t["power_flow_pu"]), ("power_flow_angle_rad", t["power_flow_pu"]),
              ("speed_pu", t["speed_pu"]), ("voltage_pu", t["voltage_pu"]), ("tie_pct_of_range", t["tie_pct_of_range"]),
              ("mode_freq_rel", t["mode_freq_rel"]), ("mode_damping_pp", t["mode_damping_pp"])]  # fmt: skip
    return [k for k, tol in checks if k in row and not row[k] < tol]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--out", default=str(OUT), help=f"the JSON written (default {OUT.relative_to(ROOT)})")
    args = ap.parse_args(argv)
    from agents.atomic_write import write_atomic

    rows, t0 = {}, time.perf_counter()
    print(f"{'case':14s} {'pf |dV|':>8s} {'speed':>8s} {'V':>8s} {'tie %':>6s} {'df/f':>8s} {'dzeta pp':>8s}")
    for case in args.cases:
        r = rows[case] = measure(case)
        print(f"{case:14s} {r['power_flow_v_pu']:8.1e} {r['speed_pu']:8.1e} {r['voltage_pu']:8.1e} "
              f"{r.get('tie_pct_of_range', float('nan')):6.2f} {r['mode_freq_rel']:8.1e} {r['mode_damping_pp']:8.2f}",
              flush=True)  # fmt: skip
    dist = disturbances()
    for name, row in dist.items():
        print(f"kundur_andes {name:18s} " + "  ".join(f"{label}: {r['speed_pu']:.1e} pu, {r['tie_pct_of_range']:.2f} %"
                                                  for label, r in row.items() if label != "disturbance"))  # fmt: skip
    bad = {c: within_tolerances(r) for c, r in rows.items() if within_tolerances(r)}
    bad.update({f"kundur_andes {n} {label}": within_tolerances(r) for n, row in dist.items()
                for label, r in row.items() if label != "disturbance" and within_tolerances(r)})  # fmt: skip
    blob = {"command": "python benchmarks/studies/validation_vs_andes.py " + " ".join(argv or sys.argv[1:]),
            "reference": "ANDES 2.0.0 runs of the same data (tests/data)", "tolerances": TOLERANCES,
            "cases": rows, "kundur_disturbances": dist, "wall_s": time.perf_counter() - t0}  # fmt: skip
    write_atomic(args.out, (json.dumps(blob, indent=1) + "\n").encode())
    print(f"wrote {args.out} ({blob['wall_s']:.0f} s)" + (f"; OUTSIDE the tolerances: {bad}" if bad else ""))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
