"""Scale: a 10 s bus-fault simulation of standard public systems of 118 to 2,383 buses, in this project and in
ANDES 2.0 on the same files, side by side in one run; the cost per simulated second, the ratio, and the growth
exponent with the bus count.

Systems (the files are not shipped with the project):
* MATPOWER ``case118.m``, ``case300.m`` (ANDES ships both in ``andes/cases/matpower``) and ``case2383wp.m``
  (MATPOWER's ``data/`` folder, https://github.com/MATPOWER/matpower): imported with the default dynamics
  (GENCLS, H = 5 s, x'd = 0.3 pu on the machine base); ANDES gets the same GENCLS data for each generator;
* the NPCC 140-bus (``npcc/npcc.raw`` + ``npcc_full.dyr``: GENROU, IEEEX1, TGOV1) and WECC 179-bus
  (``wecc/wecc.raw`` + ``wecc_gencls.dyr``) PSS/E files that ANDES ships: both read their RAW and DYR files.

The event: a three-phase fault (r = 0, x = 1e-4 pu) at the bus of the largest load, 1.0-1.1 s, 10 s in all.
This project runs at its default step (5 ms, RK4; its topology factorised once per topology, sparse from 100
buses); ANDES at the same fixed step (``fixt``, implicit trapezoid) and at its own default (1/30 s,
step-size control). Each tool's first run of the session compiles (numba here, ANDES's generated code there)
and is not timed: every figure is the best of ``--repeat`` runs. The speed of the first machine on one bus is
compared at 5 ms as a check that both simulate the same thing.

Usage::

    python benchmarks/studies/perf_scale.py --matpower-dir DIR [--andes-python PYTHON] [--repeat 3] [--out F]
    python benchmarks/studies/perf_scale.py --cases tests/data/case9.m --repeat 1     # a smoke run

``DIR`` holds case2383wp.m (and case118.m, case300.m if ANDES's are not to be used). ANDES runs in
``PYTHON`` (an environment with ``pip install -e ".[validation]"``, or any with andes==2.0.0); without it, only
this project's side is measured and the ratios are not printed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from agents.atomic_write import write_atomic
from wind_grid_envs.sim import BusFault, Simulation, build_system
from wind_grid_envs.sim.importers import import_case
from wind_grid_envs.sim.importers.psse import read_raw

TF = 10.0
H = 0.005
T_EVAL = np.round(np.arange(0.0, TF + 1e-9, 0.05), 10)
RUNNER = Path(__file__).with_name("andes_scale_run.py")


def andes_cases_dir(python: str | None) -> Path | None:
    if python is None:
        return None
    code = "import andes, os; print(os.path.join(os.path.dirname(andes.__file__), 'cases'))"
    out = subprocess.run([python, "-c", code], capture_output=True, text=True, check=False)
    return Path(out.stdout.strip()) if out.returncode == 0 else None


def systems(matpower_dir: Path | None, andes_dir: Path | None) -> list[dict]:
    """The benchmark's systems that are on this machine: name, file, DYR file (or None)."""
    out = []
    for name in ("case118", "case300", "case2383wp"):
        for d in (matpower_dir, andes_dir / "matpower" if andes_dir else None):
            if d is not None and (d / f"{name}.m").exists():
                out.append({"name": name, "file": d / f"{name}.m", "dyr": None})
                break
        else:
            print(f"{name}.m: not found (give --matpower-dir; MATPOWER's data/ folder has it); skipped")
    if andes_dir is not None:
        out.append(
            {"name": "npcc140", "file": andes_dir / "npcc" / "npcc.raw", "dyr": andes_dir / "npcc" / "npcc_full.dyr"}
        )
        out.append(
            {"name": "wecc179", "file": andes_dir / "wecc" / "wecc.raw", "dyr": andes_dir / "wecc" / "wecc_gencls.dyr"}
        )
    return out


def _import(spec: dict):
    if spec["dyr"] is not None:
        return read_raw(spec["file"], spec["dyr"])
    return import_case(spec["file"])


def fault_buses(case, n: int = 3) -> list[int]:
    """The buses of the ``n`` largest loads (|P|), largest first."""
    ld = case["load"]
    order = np.argsort(-np.abs(ld["p_pu"]), kind="stable")
    return list(dict.fromkeys(int(ld["bus"][i]) for i in order))[:n]


def ours(spec: dict, repeat: int, bus: int | None = None, h: float = H) -> dict:
    t0 = time.perf_counter()
    imp = _import(spec)
    case = imp.case()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        system = build_system(case)
    t1 = time.perf_counter()
    bus = fault_buses(case)[0] if bus is None else bus
    events = [BusFault(bus, 1.0, 1.1, r=0.0, x=1e-4)]
    t2 = time.perf_counter()
    system.topology_matrices(events)  # the part a topology change costs: one factorisation per topology
    topo = time.perf_counter() - t2
    Simulation(system, events=events, h=h).advance(0.02)  # compile (numba's cache) outside the timing
    best, traj, stable = math.inf, None, True
    for _ in range(repeat):
        sim = Simulation(system, events=events, h=h)
        t = time.perf_counter()
        traj = sim.run(TF, t_eval=T_EVAL).columns()
        best = min(best, time.perf_counter() - t)
        stable = bool(sim.stable[0])
    k0 = 0
    sample_bus = system.bus_ids[int(system.machine_bus[k0])]
    return {
        "network_ms_per_sim_s": network_solve_ms_per_sim_s(system, h, repeat),
        "buses": len(system.bus_ids),
        "machines": len(system.machine_ids),
        "states": int(system.n_states),
        "active_buses": len(system.active_bus),
        "import_build_s": t1 - t0,
        "topology_s": topo,
        "run_s": best,
        "ms_per_sim_s": best / TF * 1e3,
        "fault_bus": bus,
        "fault_buses": fault_buses(case),
        "stable": stable,
        "h": h,
        "sample_bus": sample_bus,
        "omega": traj[f"omega_G{system.machine_ids[k0]}"].tolist(),
        "gencls": _gencls_job(case) if spec["dyr"] is None else [],
        "skipped": len(imp.report.skipped),
    }


def network_solve_ms_per_sim_s(system, h: float, repeat: int) -> float:
    """The part of the cost that is the reduced network's solution alone: the complex product Zaa I over the
    active buses (the engine's solve_network loop, no loads to iterate), four times per RK4 step, in ms per
    simulated second; the rest is the machines' and controls' equations and the step's bookkeeping."""
    from numba import njit

    @njit(cache=False)
    def products(z, i, v, n):
        na = z.shape[0]
        for _ in range(n):
            for a in range(na):
                acc = 0j
                for b in range(na):
                    acc += z[a, b] * i[b]
                v[a] = acc
        return v

    z = np.ascontiguousarray(system._zaa0)
    i = np.ones(z.shape[0], complex)
    v = np.zeros_like(i)
    n = int(round(4 / h))  # stages per simulated second
    products(z, i, v, 1)
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        products(z, i, v, n)
        best = min(best, time.perf_counter() - t)
    return best * 1e3


def _gencls_job(case) -> list[dict]:
    """The default GENCLS machines of an imported MATPOWER case, for ANDES: bus, the generator's position among
    the bus's generators in file order, and the machine data on its own base."""
    gen = case["generator"]
    nth, seen = {}, {}
    for i in range(len(gen)):
        b = int(gen["bus"][i])
        nth[int(gen["id"][i])] = seen.get(b, 0)
        seen[b] = seen.get(b, 0) + 1
    gc = case["gencls"]
    bus_of = {int(g): int(b) for g, b in zip(gen["id"], gen["bus"], strict=True)}
    return [
        {"id": int(gc["id"][i]), "bus": bus_of[int(gc["gen"][i])], "nth": nth[int(gc["gen"][i])],
         "Sn": float(gc["sn_mva"][i]), "Vn": float(gc["vn_kv"][i]), "M": float(gc["M"][i]), "D": float(gc["D"][i]),
         "ra": float(gc["ra"][i]), "xd1": float(gc["xd1"][i])}
        for i in range(len(gc))
    ]  # fmt: skip


def run_andes(python: str, spec: dict, mine: dict, h: float | None, repeat: int) -> dict | None:
    job = {"file": str(spec["file"]), "dyr": str(spec["dyr"]) if spec["dyr"] else None, "gencls": mine["gencls"],
           "bus": mine["fault_bus"], "tf": TF, "h": h, "sample_bus": mine["sample_bus"],
           "t_eval": T_EVAL.tolist()}  # fmt: skip
    best = None
    for _ in range(repeat + 1):  # the first: ANDES generates and compiles its code
        env = dict(os.environ, OMP_NUM_THREADS="1")
        out = subprocess.run([python, str(RUNNER), json.dumps(job)], capture_output=True, text=True, env=env)
        if out.returncode != 0:
            print(f"  ANDES failed on {spec['name']}: {out.stderr.strip().splitlines()[-1:]}")
            return None
        res = json.loads(out.stdout.strip().splitlines()[-1])
        if best is None or res["tds_run_s"] < best["tds_run_s"]:
            best = res
    best["ms_per_sim_s"] = best["tds_run_s"] / TF * 1e3
    return best


def growth_exponent(buses, cost) -> float:
    """The least-squares slope of log(cost) against log(buses)."""
    return float(np.polyfit(np.log(buses), np.log(cost), 1)[0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--matpower-dir", type=Path, default=None)
    ap.add_argument("--andes-python", default=None, help="a Python with andes==2.0.0 (the validation extra)")
    ap.add_argument("--cases", nargs="+", type=Path, default=None, metavar="FILE",
                    help="these .m / .raw files instead (a .raw with the .dyr of its stem, if any)")  # fmt: skip
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None, help="write the results as JSON")
    args = ap.parse_args(argv)
    if args.andes_python is None:
        try:
            import andes  # noqa: F401  (optional, GPL: run as a subprocess only)

            args.andes_python = sys.executable
        except ImportError:
            pass
    adir = andes_cases_dir(args.andes_python)
    rows = []
    if args.cases:
        specs = [{"name": p.stem, "file": p, "dyr": p.with_suffix(".dyr") if p.with_suffix(".dyr").exists() and
                  p.suffix == ".raw" else None} for p in args.cases]  # fmt: skip
    else:
        specs = systems(args.matpower_dir, adir)
    for spec in specs:
        print(f"{spec['name']}: ...", flush=True)
        mine = ours(spec, args.repeat)
        row = {"name": spec["name"], "ours": mine}
        if args.andes_python:
            # the largest load's bus; if ANDES cannot run past the fault there (WECC 179 at bus 118: "time step
            # reduced to zero" at the clearing), the next largest, so that both tools simulate the same event
            for k, bus in enumerate(mine["fault_buses"]):
                if k:
                    mine = row["ours"] = ours(spec, args.repeat, bus)
                row["andes_h"] = run_andes(args.andes_python, spec, mine, H, args.repeat)
                if row["andes_h"] and row["andes_h"]["t_end"] >= TF - 1e-6:
                    break
                row.setdefault("andes_stopped", []).append((bus, row["andes_h"]["t_end"] if row["andes_h"] else None))
            row["andes_default"] = run_andes(args.andes_python, spec, mine, None, args.repeat)
            coarse = row["andes_default"]["h"] if row["andes_default"] else 1 / 30
            row["ours_coarse"] = ours(spec, args.repeat, mine["fault_bus"], h=coarse)
        rows.append(row)
        _print_row(row)
    _print_summary(rows)
    if args.out:
        slim = [dict(r) for r in rows]
        for r in slim:
            for key in ("ours", "ours_coarse"):
                if r.get(key):
                    r[key] = {k: v for k, v in r[key].items() if k not in ("omega", "gencls")}
            for key in ("andes_h", "andes_default"):
                if r.get(key):
                    r[key] = {k: v for k, v in r[key].items() if k != "omega"}
        write_atomic(args.out, json.dumps(slim, indent=1).encode())
    return 0


def _done(a: dict | None) -> bool:
    return bool(a) and a["t_end"] >= TF - 1e-6


def _dw(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


def _print_row(r: dict) -> None:
    o, c = r["ours"], r.get("ours_coarse")
    line = (f"  {r['name']}: {o['buses']} buses, {o['machines']} machines, {o['states']} states, "
            f"{o['active_buses']} active buses; fault at bus {o['fault_bus']}\n"
            f"    this project: import + build {o['import_build_s']:.2f} s, topology factorisation "
            f"{o['topology_s'] * 1e3:.1f} ms; h = {H * 1e3:g} ms: {o['ms_per_sim_s']:.1f} ms per simulated s"
            f"{'' if o['stable'] else ' (lost synchronism)'}, of which the reduced network's solution (Zaa I, "
            f"{o['active_buses']} x {o['active_buses']}) about {o['network_ms_per_sim_s']:.1f} ms")  # fmt: skip
    if c:
        line += (f"; h = {c['h'] * 1e3:.3g} ms: {c['ms_per_sim_s']:.1f} ms per simulated s, max |d omega| "
                 f"{_dw(c['omega'], o['omega']):.1e} pu from h = {H * 1e3:g} ms")  # fmt: skip
    for bus, t_end in r.get("andes_stopped", []):
        line += f"\n    ANDES 2.0 stopped at t = {t_end} s with the fault at bus {bus} (its step size went to zero)"
    for key, label in (("andes_h", f"h = {H * 1e3:g} ms fixed"), ("andes_default", "its default step control")):
        a = r.get(key)
        if not a:
            continue
        if not _done(a):
            line += f"\n    ANDES 2.0 ({label}): stopped at t = {a['t_end']:.4g} s"
            continue
        mine = o if key == "andes_h" else c
        line += (f"\n    ANDES 2.0 ({label}, {a['steps']} points): load + power flow {a['load_pflow_s']:.2f} s, "
                 f"init {a['tds_init_s']:.2f} s, {a['ms_per_sim_s']:.1f} ms per simulated s: "
                 f"{a['ms_per_sim_s'] / mine['ms_per_sim_s']:.1f}x this project's at h = "
                 f"{mine['h'] * 1e3:.3g} ms")  # fmt: skip
        if key == "andes_h":
            line += f"; machine on bus {o['sample_bus']}: max |d omega| {_dw(a['omega'], o['omega']):.1e} pu"
        elif _done(r.get("andes_h")):
            line += f"; max |d omega| {_dw(a['omega'], r['andes_h']['omega']):.1e} pu from its h = {H * 1e3:g} ms"
    print(line, flush=True)


def _print_summary(rows: list[dict]) -> None:
    if len(rows) < 2:
        return
    n = [r["ours"]["buses"] for r in rows]
    print("\ncost per simulated second against the bus count (least-squares slope of the logs):")
    print(f"  this project, h = {H * 1e3:g} ms: exponent "
          f"{growth_exponent(n, [r['ours']['ms_per_sim_s'] for r in rows]):.2f}")  # fmt: skip
    pairs = ((f"ANDES at h = {H * 1e3:g} ms fixed, against this project at that step", "andes_h", "ours"),
             ("ANDES at its default step control, against this project at that step", "andes_default",
              "ours_coarse"))  # fmt: skip
    for label, key, mine in pairs:
        have = [r for r in rows if _done(r.get(key)) and r.get(mine)]
        if len(have) >= 2:
            e = growth_exponent([r["ours"]["buses"] for r in have], [r[key]["ms_per_sim_s"] for r in have])
            ratios = [r[key]["ms_per_sim_s"] / r[mine]["ms_per_sim_s"] for r in have]
            print(f"  {label}: ANDES's exponent {e:.2f}; this project {min(ratios):.1f}x to {max(ratios):.1f}x "
                  "faster")  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
