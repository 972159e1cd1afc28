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


def fault_bus(case) -> int:
    """The bus of the largest load (|P|)."""
    ld = case["load"]
    return int(ld["bus"][int(np.argmax(np.abs(ld["p_pu"])))])


def ours(spec: dict, repeat: int) -> dict:
    t0 = time.perf_counter()
    imp = _import(spec)
    case = imp.case()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        system = build_system(case)
    t1 = time.perf_counter()
    bus = fault_bus(case)
    events = [BusFault(bus, 1.0, 1.1, r=0.0, x=1e-4)]
    t2 = time.perf_counter()
    system.topology_matrices(events)  # the part a topology change costs: one factorisation per topology
    topo = time.perf_counter() - t2
    Simulation(system, events=events, h=H).advance(0.02)  # compile (numba's cache) outside the timing
    best, traj = math.inf, None
    for _ in range(repeat):
        sim = Simulation(system, events=events, h=H)
        t = time.perf_counter()
        traj = sim.run(TF, t_eval=T_EVAL).columns()
        best = min(best, time.perf_counter() - t)
        if not sim.stable[0]:
            print(f"  {spec['name']}: {sim.status_text()}")
    k0 = 0
    sample_bus = system.bus_ids[int(system.machine_bus[k0])]
    return {
        "buses": len(system.bus_ids),
        "machines": len(system.machine_ids),
        "states": int(system.n_states),
        "active_buses": len(system.active_bus),
        "import_build_s": t1 - t0,
        "topology_s": topo,
        "run_s": best,
        "ms_per_sim_s": best / TF * 1e3,
        "fault_bus": bus,
        "sample_bus": sample_bus,
        "omega": traj[f"omega_G{system.machine_ids[k0]}"].tolist(),
        "gencls": _gencls_job(case) if spec["dyr"] is None else [],
        "skipped": len(imp.report.skipped),
    }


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
    for spec in systems(args.matpower_dir, adir):
        print(f"{spec['name']}: ...", flush=True)
        mine = ours(spec, args.repeat)
        row = {"name": spec["name"], "ours": mine}
        if args.andes_python:
            row["andes_h"] = run_andes(args.andes_python, spec, mine, H, args.repeat)
            row["andes_default"] = run_andes(args.andes_python, spec, mine, None, args.repeat)
        rows.append(row)
        _print_row(row)
    _print_summary(rows)
    if args.out:
        slim = [{**r, "ours": {k: v for k, v in r["ours"].items() if k not in ("omega", "gencls")}} for r in rows]
        for r in slim:
            for key in ("andes_h", "andes_default"):
                if r.get(key):
                    r[key] = {k: v for k, v in r[key].items() if k != "omega"}
        write_atomic(args.out, json.dumps(slim, indent=1).encode())
    return 0


def _print_row(r: dict) -> None:
    o = r["ours"]
    line = (f"  {r['name']}: {o['buses']} buses, {o['machines']} machines, {o['states']} states, "
            f"{o['active_buses']} active buses; fault at bus {o['fault_bus']}\n"
            f"    this project: import + build {o['import_build_s']:.2f} s, topology factorisation "
            f"{o['topology_s'] * 1e3:.1f} ms, {o['ms_per_sim_s']:.1f} ms per simulated s "
            f"(h = {H * 1e3:g} ms)")  # fmt: skip
    for key, label in (("andes_h", f"h = {H * 1e3:g} ms fixed"), ("andes_default", "its default step")):
        a = r.get(key)
        if a:
            line += (f"\n    ANDES 2.0 ({label}, {a['steps']} points): load + power flow {a['load_pflow_s']:.2f} s, "
                     f"init {a['tds_init_s']:.2f} s, {a['ms_per_sim_s']:.1f} ms per simulated s: "
                     f"{a['ms_per_sim_s'] / o['ms_per_sim_s']:.1f}x")  # fmt: skip
            if key == "andes_h" and "omega" in a:
                dw = np.max(np.abs(np.asarray(a["omega"]) - np.asarray(o["omega"])))
                line += f"; speed of the machine on bus {o['sample_bus']}: max |d omega| {dw:.2e} pu"
    print(line, flush=True)


def _print_summary(rows: list[dict]) -> None:
    if len(rows) < 2:
        return
    n = [r["ours"]["buses"] for r in rows]
    print("\ncost per simulated second against the bus count (least-squares slope of the logs):")
    print(f"  this project: exponent {growth_exponent(n, [r['ours']['ms_per_sim_s'] for r in rows]):.2f}")
    for key, label in (("andes_h", f"ANDES h = {H * 1e3:g} ms"), ("andes_default", "ANDES default step")):
        have = [r for r in rows if r.get(key)]
        if len(have) >= 2:
            e = growth_exponent([r["ours"]["buses"] for r in have], [r[key]["ms_per_sim_s"] for r in have])
            ratios = [r[key]["ms_per_sim_s"] / r["ours"]["ms_per_sim_s"] for r in have]
            print(f"  {label}: exponent {e:.2f}; this project is {min(ratios):.1f}x to {max(ratios):.1f}x faster")


if __name__ == "__main__":
    sys.exit(main())
