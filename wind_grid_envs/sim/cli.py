"""``wind-grid-sim``: run, linearise and list the cases from the command line (like ``andes run``).

Examples::

    wind-grid-sim cases
    wind-grid-sim pflow kundur_book
    wind-grid-sim run kundur_andes --tf 20 --step 0.002 --fault 8:1.0:1.1:0:1e-4 --out traj.csv
    wind-grid-sim eig kundur_book --variant manual_excitation --out modes.csv
    wind-grid-sim warmup
    wind-grid-sim import tests/data/ieee39.raw --dyr tests/data/ieee39.dyr --out ieee39_psse.toml
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from .case import CaseError, available_cases, load_case
from .engine.simulation import DEFAULT_STEP_S, Simulation, SimulationError
from .network.events import EventError, event_start, parse_fault_spec, parse_gen_trip_spec, parse_trip_spec
from .network.powerflow import PowerFlowError
from .studies.modal import modal_analysis
from .system import InitError, build_system, power_flow


def _cmd_cases(args) -> int:
    import tomllib

    for name in available_cases():
        case = load_case(name)
        raw = tomllib.loads(case.path.read_text())
        variants = ", ".join(sorted(raw.get("variants", {}))) or "-"
        print(f"{name:16s} {case.title}\n{'':16s} variants: {variants}")
    return 0


def _cmd_pflow(args) -> int:
    case = load_case(args.case, variant=args.variant)
    pf = power_flow(case)  # no dynamic model is initialised: a control's limit cannot stop the power flow
    print(f"{case.title}: converged in {pf.iterations} iterations, mismatch {pf.mismatch:.2e} pu")
    print(f"{'bus':>5} {'V (pu)':>10} {'angle (deg)':>12} {'Pg (MW)':>10} {'Qg (MVAr)':>10}")
    base = case.base_mva
    for i, b in enumerate(int(x) for x in case["bus"]["id"]):
        sg = pf.s_gen[i] * base
        print(f"{b:>5} {abs(pf.v[i]):10.5f} {np.degrees(np.angle(pf.v[i])):12.4f} {sg.real:10.2f} {sg.imag:10.2f}")
    return 0


def parse_input_spec(name: str, spec: str | None) -> list[tuple[float, dict]]:
    """``VALUE`` (constant from t = 0) or ``VALUE@T[,VALUE@T...]`` (steps at the given times, s)."""
    if spec is None:
        return []
    out = []
    for part in spec.split(","):
        value, _, at = part.partition("@")
        try:
            v = float(value)
            t = float(at) if at else 0.0
        except ValueError:
            raise SimulationError(
                f"--{name.replace('_', '-')} {spec!r}: expected VALUE or VALUE@T[,VALUE@T...]"
            ) from None
        out.append((t, {name: v}))
    return out


def _positive(name: str, value: float | None) -> None:
    if value is not None and not (math.isfinite(value) and value > 0):
        raise SimulationError(f"--{name} must be a positive number of seconds, got {value}")


def _cmd_run(args) -> int:
    _positive("tf", args.tf)
    _positive("step", args.step)
    _positive("record-dt", args.record_dt)
    events = [parse_fault_spec(f) for f in args.fault]
    events += [parse_trip_spec(t) for t in args.trip]
    events += [parse_trip_spec(t, close=True) for t in args.reclose]
    events += [parse_gen_trip_spec(g) for g in args.trip_gen]
    for ev in events:  # an event the run would never reach is a mistake in the command, not a quiet run
        if event_start(ev) >= args.tf:
            raise SimulationError(f"event {ev} starts at {event_start(ev):g} s, at or after --tf {args.tf:g} s")
    system = build_system(args.case, variant=args.variant)
    if args.scenario:
        events = system.scenario_events + events
    inputs = parse_input_spec("dq_ref", args.dq_ref) + parse_input_spec("dv_ref", args.dv_ref)
    sim = Simulation(system, events=events, h=args.step)
    t0 = time.perf_counter()
    traj = sim.run(args.tf, record_dt=args.record_dt, inputs=inputs, event_samples=True)
    wall = time.perf_counter() - t0
    out = Path(args.out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        traj.to_csv(out)
    except OSError as exc:
        raise SimulationError(f"--out {out}: cannot write it ({exc.strerror or exc})") from None
    cols = traj.columns()
    n = len(cols["t"])
    dw = max(float(np.max(np.abs(cols[f"omega_G{m}"] - 1.0))) for m in system.machine_ids)
    print(
        f"{system.case.name}: {args.tf} s at h = {sim.h} s in {wall:.3f} s wall "
        f"({wall / args.tf * 1e3:.2f} ms per simulated s, compile included)"
    )
    print(f"status: {sim.status_text()}; max |omega - 1| = {dw:.5f} pu; wrote {out} ({n} rows)")
    return 0 if sim.stable[0] else 3


def scenario_columns(system, tf: float | None = None, h: float | None = None) -> tuple[dict, Simulation]:
    """The PI-only run of a case's own scenario as ``wind-grid-sim plot`` draws it: from 1 s before the first
    event to ``tf`` (default: 10 s after it), every integration step and both sides of every event instant
    (the samples the envs see, so peaks agree with the env ``info`` and the benchmark metrics)."""
    events = system.scenario_events
    t_ev = min((event_start(e) for e in events), default=0.0)
    t_start = max(0.0, t_ev - 1.0)
    tf = tf if tf is not None else t_ev + 10.0
    sim = Simulation(system, events=events, h=h)
    sim.reset(t_start)
    return sim.run(tf, event_samples=True).columns(), sim


def _cmd_plot(args) -> int:
    from .studies.plots import plot_scenario

    _positive("tf", args.tf)
    _positive("step", args.step)
    system = build_system(args.case, variant=args.variant)
    cols, sim = scenario_columns(system, args.tf, args.step)
    out = Path(args.out or f"out/plots/{system.case.name}_pi.png")
    plot_scenario(cols, system, out, title=f"{system.case.title}: PI-only response")
    print(f"{system.case.name}: {sim.status_text()}; wrote {out}")
    return 0 if sim.stable[0] else 3


def _cmd_warmup(args) -> int:
    from .engine.warmup import warmup

    t0 = time.perf_counter()
    warmup(report=lambda name, s: print(f"{name}: {s:.1f} s", flush=True))
    print(f"every engine kernel compiled and cached in {time.perf_counter() - t0:.1f} s")
    return 0


def _cmd_import(args) -> int:
    from .importers import import_case, write_toml

    imp = import_case(args.file, dyr=args.dyr, dynamics=args.dynamics)
    case = imp.case()  # validated before anything is written
    out = Path(args.out or f"{Path(args.file).stem}.toml")
    if out.suffix != ".toml":
        raise CaseError(f"--out {out}: a case file ends in .toml")
    if args.dyr and out.resolve() == Path(args.dyr).resolve():  # the other inputs end in .m, .raw or .dyr
        raise CaseError(f"--out {out} is the --dyr input")
    try:
        write_toml(imp, out)  # atomically, and read back before it replaces anything
    except OSError as exc:
        raise CaseError(f"--out {out}: cannot write it ({exc.strerror or exc})") from None
    print(f"{case.title}: {case.source}")
    print(imp.report.format())
    print(f"wrote {out}")
    return 0


def _cmd_eig(args) -> int:
    system = build_system(args.case, variant=args.variant)
    modes = modal_analysis(system)
    if args.out:
        modes.to_csv(args.out)
    print(f"{system.case.title}: {len(modes.eigenvalues)} states")
    print(f"{'eigenvalue':>24} {'f (Hz)':>8} {'zeta (%)':>9}  dominant states")
    for i in modes.oscillatory(0.1):
        lam = modes.eigenvalues[i]
        tops = ", ".join(f"{n} {p:.2f}" for n, p in modes.top_participants(i))
        print(
            f"{lam.real:10.4f} {lam.imag:+10.4f}j {modes.freq_hz[i]:8.4f} {modes.damping_ratio[i] * 100:9.3f}  {tops}"
        )
    if args.out:
        print(f"wrote {args.out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="wind-grid-sim", description="Phasor-domain transient-stability engine")
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("cases", help="list the shipped cases").set_defaults(func=_cmd_cases)

    def case_args(sp):
        sp.add_argument("case", help="case name (see 'cases') or path to a .toml, MATPOWER .m or PSS/E .raw file")
        sp.add_argument("--variant", default=None, help="case variant, e.g. manual_excitation")

    sp = sub.add_parser("pflow", help="solve and print the power flow")
    case_args(sp)
    sp.set_defaults(func=_cmd_pflow)
    sp = sub.add_parser("run", help="time-domain simulation to a CSV trajectory")
    case_args(sp)
    sp.add_argument("--tf", type=float, default=20.0, help="end time, s (default 20)")
    sp.add_argument(
        "--step", type=float, default=None, help=f"integration step, s (default: the case's, else {DEFAULT_STEP_S})"
    )
    sp.add_argument(
        "--record-dt",
        type=float,
        default=None,
        help="sampling interval of the output, s (default: the step); every event instant is written twice, "
        "before and after the event",
    )
    sp.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="BUS:T_ON:T_OFF[:R:X[:UNIT[:KIND]]]",
        help="bus fault from T_ON to T_OFF (s) through R + jX (default 0 + j1e-4), UNIT 'pu' (system base, the "
        "default) or 'ohm', KIND '3ph' (default) or '1phg' (single phase to ground), e.g. 8:1.0:1.1 or "
        "13:30:30.15:0.01:0:ohm:1phg; repeatable",
    )
    sp.add_argument("--trip", action="append", default=[], metavar="LINE:T", help="open a branch; repeatable")
    sp.add_argument("--reclose", action="append", default=[], metavar="LINE:T", help="close a branch; repeatable")
    sp.add_argument(
        "--trip-gen",
        action="append",
        default=[],
        metavar="MACHINE:T",
        help="disconnect a synchronous machine (its id or GENROU_<id>, e.g. GENROU_3:1.0); repeatable",
    )
    sp.add_argument("--scenario", action="store_true", help="apply the case file's own disturbance ([event] table)")
    sp.add_argument("--dq-ref", default=None, metavar="VALUE[@T,...]", help="wind-farm Delta Q_ref, pu of its rating")
    sp.add_argument("--dv-ref", default=None, metavar="VALUE[@T,...]", help="STATCOM Delta V_ref, pu")
    sp.add_argument("--out", default="traj.csv", help="output CSV path (default traj.csv)")
    sp.set_defaults(func=_cmd_run)
    sp = sub.add_parser("plot", help="PI-only response of a case's scenario, as the paper's figures (PNG)")
    case_args(sp)
    sp.add_argument("--tf", type=float, default=None, help="end time, s (default: 10 s after the disturbance)")
    sp.add_argument(
        "--step", type=float, default=None, help=f"integration step, s (default: the case's, else {DEFAULT_STEP_S})"
    )
    sp.add_argument("--out", default=None, help="PNG path (default: out/plots/CASE_pi.png)")
    sp.set_defaults(func=_cmd_plot)
    sp = sub.add_parser("eig", help="linearise at the operating point and list the modes")
    case_args(sp)
    sp.add_argument("--out", default=None, help="write every mode to this CSV")
    sp.set_defaults(func=_cmd_eig)
    sp = sub.add_parser(
        "import",
        help="import a MATPOWER .m or PSS/E .raw (+ .dyr) case, write it as a TOML case file and print the report",
    )
    sp.add_argument("file", help="MATPOWER case (.m, format version 2) or PSS/E RAW file (.raw, revision 33 or 34)")
    sp.add_argument(
        "--dyr", default=None, help="PSS/E DYR dynamics file (default: the .dyr of the same stem next to the RAW)"
    )
    sp.add_argument(
        "--dynamics",
        choices=("gencls", "genrou"),
        default="gencls",
        help="default machine model for generators without dynamic data (default gencls: H 5 s, x'd 0.3 pu)",
    )
    sp.add_argument("--out", default=None, help="TOML case file to write (default: FILE's stem + .toml, here)")
    sp.set_defaults(func=_cmd_import)
    sp = sub.add_parser(
        "warmup", help="compile every engine kernel once (about 2 min from a cold cache; cached on disk)"
    )
    sp.set_defaults(func=_cmd_warmup)
    return p


def plain_warnings(prog: str) -> None:
    """Show a warning on the command line as ``prog: warning: message``: a data notice (such as a published
    GENROU with xl above xd2) is for the user, without Python's source line under it."""

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"{prog}: warning: {message}", file=sys.stderr if file is None else file)

    warnings.showwarning = show


def main(argv: list[str] | None = None) -> int:
    plain_warnings("wind-grid-sim")
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (CaseError, EventError, PowerFlowError, InitError, SimulationError) as exc:
        print(f"wind-grid-sim: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the output piped into a reader that stopped (| head): not an error
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
