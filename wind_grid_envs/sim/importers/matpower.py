"""MATPOWER case files (``.m``, case format version 2) -> a case mapping for
:func:`~wind_grid_envs.sim.case.parse_case`.

Format: MATPOWER User's Manual, Appendix B "Data File Format" (caseformat, version 2): ``mpc.baseMVA``, and the
matrices ``mpc.bus`` (BUS_I, BUS_TYPE, PD, QD, GS, BS, BUS_AREA, VM, VA, BASE_KV, ZONE, VMAX, VMIN), ``mpc.gen``
(GEN_BUS, PG, QG, QMAX, QMIN, VG, MBASE, GEN_STATUS, PMAX, PMIN, ...) and ``mpc.branch`` (F_BUS, T_BUS, BR_R,
BR_X, BR_B, RATE_A, RATE_B, RATE_C, TAP, SHIFT, BR_STATUS, ...); powers in MW/MVAr, impedances in pu on
baseMVA, angles in degrees. An optional ``mpc.bus_name`` cell array names the buses. Other fields (``gencost``,
``areas``, user fields) are read and reported as not used.

Reading (each stated in the import report and the case notes):

* bus types 1 PQ, 2 PV, 3 reference (exactly one), 4 isolated (skipped, with everything attached to it);
* PD, QD -> a load, constant power in the power flow and constant impedance in the dynamics (p_z = q_z = 1);
  GS, BS (MW/MVAr at 1 pu) -> a shunt g = GS/baseMVA, b = BS/baseMVA;
* branches: TAP 0 means 1; the ratio TAP e^{j SHIFT} sits on the from side (MATPOWER's model, the engine's);
  branch k of the file is ``Line_k``; BR_STATUS 0 -> out of service (kept, so it can be reclosed);
* generators: GEN_STATUS 0 skipped; each is a generator with its own machine, several on one bus sharing its
  reactive power in proportion to QMAX - QMIN (the first on the reference bus balances it);
  a generator on a PQ bus is a fixed P, Q injection; a PV bus without a generator in service becomes PQ;
  Q limits are not enforced (the engine's power flow has none);
* dynamics: none in the format, so every generator gets a default machine (:mod:`.defaults`) on the base
  Sn = max(MBASE, 1.2 |PG + j QG|): MATPOWER's own machine base, raised where the operating point would load
  the machine above 1/1.2 of it (PMAX is an OPF limit, often a 9999 placeholder, and is not used);
* the system frequency is not in the format: 60 Hz unless given.

The file is tokenised, not executed: ``%`` and ``%{ ... %}`` block comments, ``;`` and ``,`` separators and
``...`` continuations are understood; any other MATLAB statement is reported as not interpreted. A malformed
row (a non-number, a wrong column count) is a :class:`~wind_grid_envs.sim.case.CaseError` naming the file and the
line.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from .common import Imported, ImportReport, TableBuilder, assemble, file_error, listed
from .defaults import DYNAMICS, GENCLS_TEXT, GENROU_TEXT, add_default_machine, machine_tables

MIN_COLUMNS = {"bus": 13, "gen": 10, "branch": 11}
_INT_COLS = {"bus": (0, 1, 6), "gen": (0, 7), "branch": (0, 1, 10)}
_NUM = re.compile(r"^[+-]?(\d+\.?\d*([eE][+-]?\d+)?|\.\d+([eE][+-]?\d+)?|Inf|inf|NaN|nan)$")
_ASSIGN = re.compile(r"^mpc\.(\w+)\s*=\s*(.*)$", re.S)


def _strip_comment(line: str) -> tuple[str, bool]:
    """The line without its ``%`` comment, and whether it ends in a ``...`` continuation."""
    out, quote, prev = [], None, ""
    for i, ch in enumerate(line):
        if quote:
            out.append(ch)
            if ch == quote:
                quote = None
            continue
        if ch == "%":
            break
        if line.startswith("...", i):
            return "".join(out), True
        if ch in "'\"" and not (ch == "'" and (prev.isalnum() or prev in ")]}'._")):
            quote = ch
        out.append(ch)
        if not ch.isspace():
            prev = ch
    return "".join(out), False


def _number(path, line: int, tok: str) -> float:
    if not _NUM.match(tok):
        raise file_error(path, line, f"expected a number, got {tok!r}")
    return float(tok)


class _Reader:
    """Statements and matrices of a MATPOWER file, with line numbers."""

    def __init__(self, path: Path, text: str):
        self.path = path
        self.scalars: dict[str, tuple[str, int]] = {}
        self.matrices: dict[str, list[tuple[int, list[float]]]] = {}
        self.cells: dict[str, list[str]] = {}
        self.field_line: dict[str, int] = {}
        self.function_name: str | None = None
        self._title_next = False  # the line after the function line may hold the title
        self.title: str | None = None
        self.ignored: list[tuple[int, str]] = []
        self._mode: str | None = None  # None, "matrix" or "cell"
        self._name = ""
        self._row: list[float] = []
        self._row_line = 0
        self._parse(text.splitlines())

    def _matrix_text(self, text: str, n: int, cont: bool) -> None:
        """Matrix content of line ``n``: rows end at ``;``, at the line end (unless continued) and at ``]``."""
        body, closed, rest = text.partition("]")
        segs = body.split(";")
        for k, seg in enumerate(segs):
            toks = [t for t in re.split(r"[\s,]+", seg) if t]
            if toks and not self._row:
                self._row_line = n
            self._row += [_number(self.path, n, t) for t in toks]
            if k < len(segs) - 1 or not cont or closed:
                if self._row:
                    self.matrices[self._name].append((self._row_line, self._row))
                self._row = []
        if closed:
            self._mode = None
            if rest.strip().strip(";").strip():
                raise file_error(self.path, n, f"unexpected {rest.strip()!r} after the mpc.{self._name} matrix")

    def _cell_text(self, text: str) -> None:
        body, closed, _ = text.partition("}")
        self.cells[self._name] += [a or b for a, b in re.findall(r"'([^']*)'|\"([^\"]*)\"", body)]
        if closed:
            self._mode = None

    def _parse(self, lines: list[str]) -> None:
        pending, pending_line = "", 0  # a statement continued over lines
        block = 0  # the line of an open MATLAB block comment (%{ ... %}, each alone on its line), 0 outside one
        for n, full in enumerate(lines, start=1):
            if full.strip() == "%{" and not block:
                block = n
                continue
            if block:
                if full.strip() == "%}":
                    block = 0
                continue
            if self._title_next and full.strip():
                # MATPOWER's H1 line: the comment right after the function line (pglib-opf files have none; a
                # later section comment such as "%% bus data" is not a title)
                self._title_next = False
                if full.lstrip().startswith("%"):
                    self.title = full.lstrip().lstrip("%").strip() or None
            text, cont = _strip_comment(full)
            if self._mode == "matrix":
                self._matrix_text(text, n, cont)
                continue
            if self._mode == "cell":
                self._cell_text(text)
                continue
            stmt = f"{pending} {text}" if pending else text
            if cont:
                pending, pending_line = stmt, pending_line or n
                continue
            first = pending_line or n
            pending, pending_line = "", 0
            while stmt.strip():
                part, _, stmt = stmt.partition(";")
                part = part.strip()
                if not part:
                    continue
                m = re.match(r"^function\s+(?:\w+\s*=\s*)?(\w+)", part)
                if m:
                    self.function_name = m.group(1)
                    self._title_next = True
                    continue
                m = _ASSIGN.match(part)
                if not m:
                    self.ignored.append((first, part))
                    continue
                fld, val = m.group(1), m.group(2).strip()
                self.field_line[fld] = first
                if val.startswith("[") or val.startswith("{"):
                    # the rest of the line (after '[' or '{', ';' included) is the matrix's or cell's content
                    rest = val[1:] + (";" + stmt if stmt else "")
                    self._name, self._row = fld, []
                    if val[0] == "[":
                        self.matrices[fld], self._mode = [], "matrix"
                        self._matrix_text(rest, n, cont)
                    else:
                        self.cells[fld], self._mode = [], "cell"
                        self._cell_text(rest)
                    break
                self.scalars[fld] = (val, first)
        if block:
            raise file_error(self.path, block, "the block comment %{ is not closed by a %} line")
        if self._mode == "matrix":
            raise file_error(self.path, self.field_line[self._name], f"the mpc.{self._name} matrix is not closed")


def _matrix(rd: _Reader, path, name: str) -> list[tuple[int, list[float]]]:
    if name not in rd.matrices:
        raise file_error(path, None, f"no mpc.{name} matrix (MATPOWER case format version 2)")
    rows = rd.matrices[name]
    if not rows:
        return rows
    n0 = len(rows[0][1])
    for line, r in rows:
        if len(r) != n0:
            raise file_error(
                path, line, f"mpc.{name} row has {len(r)} columns, the first row (line {rows[0][0]}) has {n0}"
            )
        if len(r) < MIN_COLUMNS[name]:
            raise file_error(
                path, line, f"mpc.{name} row has {len(r)} columns; case format 2 needs at least {MIN_COLUMNS[name]}"
            )
        for c in _INT_COLS[name]:
            if not (math.isfinite(r[c]) and float(r[c]).is_integer()):
                raise file_error(path, line, f"mpc.{name} column {c + 1} must be an integer, got {r[c]!r}")
        for c in range(MIN_COLUMNS[name]):
            if math.isnan(r[c]):
                raise file_error(path, line, f"mpc.{name} column {c + 1} is NaN")
    return rows


def read_matpower(path: str | Path, dynamics: str = "gencls", freq_hz: float = 60.0) -> Imported:
    """Import a MATPOWER version-2 case file (module docstring)."""
    path = Path(path)
    if dynamics not in DYNAMICS:
        raise file_error(path, None, f"unknown default dynamics {dynamics!r}; choose from {DYNAMICS}")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise file_error(path, None, f"cannot be read: {exc}") from exc
    fname = path.name
    rd = _Reader(path, text)
    rep = ImportReport()
    ver = rd.scalars.get("version")
    if ver is None:
        raise file_error(path, None, "no mpc.version: only MATPOWER case format version 2 is read")
    if ver[0].strip("'\" ") != "2":
        raise file_error(path, ver[1], f"mpc.version is {ver[0]}: only MATPOWER case format version 2 is read")
    if "baseMVA" not in rd.scalars:
        raise file_error(path, None, "no mpc.baseMVA")
    bval, bline = rd.scalars["baseMVA"]
    base = _number(path, bline, bval)
    if not (math.isfinite(base) and base > 0):
        raise file_error(path, bline, f"mpc.baseMVA must be positive, got {bval}")
    buses, gens, branches = _matrix(rd, path, "bus"), _matrix(rd, path, "gen"), _matrix(rd, path, "branch")
    names = rd.cells.get("bus_name")
    if names is not None and len(names) != len(buses):
        raise file_error(path, rd.field_line["bus_name"], f"mpc.bus_name has {len(names)} names for {len(buses)} buses")
    for fld in sorted(set(rd.matrices) - {"bus", "gen", "branch"}) + sorted(set(rd.cells) - {"bus_name"}):
        rep.skip(fname, rd.field_line.get(fld), f"mpc.{fld}", "not used (power flow and dynamics only)")
    for line, stmt in rd.ignored:
        rep.skip(fname, line, f"statement {stmt[:40]!r}", "MATLAB code is not executed")
    for fld, (_, line) in rd.scalars.items():
        if fld not in ("version", "baseMVA"):
            rep.skip(fname, line, f"mpc.{fld}", "not used")

    src = f"imported from {fname}"
    bus_t = TableBuilder(
        "bus",
        ["id", "name", "vn_kv", "area", "v0_pu", "a0_rad"],
        {"vn_kv": "kV", "v0_pu": "pu", "a0_rad": "rad"},
        f"{src} mpc.bus (BASE_KV, VM, VA)",
    )
    load_t = TableBuilder(
        "load",
        ["id", "bus", "p_pu", "q_pu", "p_z", "q_z"],
        {"p_pu": f"pu ({base:g} MVA)", "q_pu": f"pu ({base:g} MVA)", "p_z": "fraction", "q_z": "fraction"},
        f"{src} mpc.bus PD, QD / baseMVA",
        {"p_z": "assumed: constant impedance in the dynamics (p_z = q_z = 1)"},
    )
    shunt_t = TableBuilder(
        "shunt",
        ["id", "bus", "g_pu", "b_pu"],
        {"g_pu": f"pu ({base:g} MVA)", "b_pu": f"pu ({base:g} MVA), capacitive positive"},
        f"{src} mpc.bus GS, BS / baseMVA",
    )
    line_t = TableBuilder(
        "line",
        ["id", "from_bus", "to_bus", "r_pu", "x_pu", "b_pu", "tap", "phase_deg", "in_service"],
        {
            "r_pu": f"pu ({base:g} MVA)",
            "x_pu": f"pu ({base:g} MVA)",
            "b_pu": f"pu ({base:g} MVA), total charging",
            "tap": "pu, on the from side",
            "phase_deg": "deg",
        },
        f"{src} mpc.branch (TAP 0 read as 1)",
    )
    gen_t = TableBuilder(
        "generator",
        ["id", "bus", "kind", "p_pu", "v_pu", "angle_rad", "q_pu", "q_share"],
        {
            "p_pu": f"pu ({base:g} MVA)",
            "v_pu": "pu",
            "angle_rad": "rad",
            "q_pu": f"pu ({base:g} MVA)",
            "q_share": "MVAr (QMAX - QMIN; the machine base Sn if not > 0)",
        },
        f"{src} mpc.gen (PG, VG, QG for a PQ-bus generator; the slack angle from its bus VA; QMAX - QMIN)",
    )
    dtext = GENCLS_TEXT if dynamics == "gencls" else GENROU_TEXT
    msrc = f"default dynamics (not in MATPOWER data): {dtext}; Sn = max(MBASE, 1.2 |PG + j QG|)"
    genrou_t, gencls_t = machine_tables(msrc)

    btype, bus_line, bus_vn, bus_va = {}, {}, {}, {}
    kv0, vm0 = [], []  # buses with BASE_KV 0, VM 0: one report line each
    for k, (line, r) in enumerate(buses):
        b, ty = int(r[0]), int(r[1])
        if b in btype:
            raise file_error(path, line, f"bus {b} appears twice (first at line {bus_line[b]})")
        if ty not in (1, 2, 3, 4):
            raise file_error(path, line, f"bus {b}: BUS_TYPE must be 1, 2, 3 or 4, got {ty}")
        btype[b], bus_line[b] = ty, line
        if ty == 4:
            rep.skip(fname, line, f"bus {b}", "isolated (BUS_TYPE 4), with its loads, shunts, generators, branches")
            continue
        vn = r[9]
        if not vn > 0:
            kv0.append(b)
            vn = 1.0
        if r[7] < 0:
            raise file_error(path, line, f"bus {b}: VM must be > 0, got {r[7]:g}")
        if r[7] == 0:
            vm0.append(b)
        vm = r[7] if r[7] > 0 else 1.0
        bus_vn[b], bus_va[b] = vn, math.radians(r[8])
        bus_t.add(
            f"{fname} line {line}",
            id=b,
            name=names[k] if names else f"BUS{b}",
            vn_kv=vn,
            area=int(r[6]),
            v0_pu=vm,
            a0_rad=math.radians(r[8]),
        )
        if r[2] != 0 or r[3] != 0:
            load_t.add(
                f"{fname} line {line}", id=f"PQ_{b}", bus=b, p_pu=r[2] / base, q_pu=r[3] / base, p_z=1.0, q_z=1.0
            )
        if r[4] != 0 or r[5] != 0:
            shunt_t.add(f"{fname} line {line}", id=f"Shunt_{b}", bus=b, g_pu=r[4] / base, b_pu=r[5] / base)
    if kv0:
        rep.assume(f"buses with BASE_KV 0 are given 1 kV (only per-unit data are used): bus {listed(kv0)}")
    if vm0:
        rep.assume(f"buses with VM 0 start the power flow at 1 pu: bus {listed(vm0)}")
    refs = [b for b, t in btype.items() if t == 3]
    if len(refs) != 1:
        raise file_error(
            path,
            bus_line[refs[1]] if refs else None,
            f"{len(refs)} reference buses (BUS_TYPE 3) {refs}: the engine needs exactly one",
        )

    for k, (line, r) in enumerate(branches, start=1):
        f, t = int(r[0]), int(r[1])
        for b in (f, t):
            if b not in btype:
                raise file_error(path, line, f"branch {f}-{t}: bus {b} is not in mpc.bus")
        if btype[f] == 4 or btype[t] == 4:
            rep.skip(fname, line, f"branch Line_{k} ({f}-{t})", "connects an isolated bus")
            continue
        tap = r[8] if r[8] != 0 else 1.0
        line_t.add(
            f"{fname} line {line}",
            id=f"Line_{k}",
            from_bus=f,
            to_bus=t,
            r_pu=r[2],
            x_pu=r[3],
            b_pu=r[4],
            tap=tap,
            phase_deg=r[9],
            in_service=1 if r[10] > 0 else 0,
        )
        if r[10] <= 0:
            rep.assume(f"out-of-service branches (BR_STATUS 0) are kept out of service: Line_{k} ({f}-{t})")

    neg_x = [f"Line_{k}" for k, (_, r) in enumerate(branches, start=1) if r[3] < 0]
    neg_b = [f"Line_{k}" for k, (_, r) in enumerate(branches, start=1) if r[4] < 0]
    if neg_x:
        rep.assume(f"branches with a negative series reactance (series capacitors) are kept: {listed(neg_x)}")
    if neg_b:
        rep.assume(f"branches with a negative charging susceptance (network equivalents) are kept: {listed(neg_b)}")
    groups: dict[int, list[tuple[int, list[float]]]] = {}
    for line, r in gens:
        b = int(r[0])
        if b not in btype:
            raise file_error(path, line, f"generator: bus {b} is not in mpc.bus")
        if r[7] <= 0:
            rep.skip(fname, line, f"generator at bus {b}", "out of service (GEN_STATUS 0)")
            continue
        if btype[b] == 4:
            rep.skip(fname, line, f"generator at bus {b}", "on an isolated bus")
            continue
        groups.setdefault(b, []).append((line, r))
    for b, ty in btype.items():
        if ty == 2 and b not in groups:
            rep.assume(f"a PV bus without a generator in service is a PQ bus: bus {b} (line {bus_line[b]})")
    if refs[0] not in groups:
        raise file_error(path, bus_line[refs[0]], f"the reference bus {refs[0]} has no generator in service")
    gid = 0
    for b, rows in groups.items():
        lines = [ln for ln, _ in rows]
        vg = rows[0][1][5]
        if vg < 0:
            raise file_error(path, lines[0], f"generator at bus {b}: VG must be > 0, got {vg:g}")
        if vg == 0:
            rep.assume(f"generators with VG 0 hold 1 pu: bus {b}")
        if len(rows) > 1:
            rep.assume(
                f"several generators on one bus are each a generator with its own machine, sharing the bus's "
                f"reactive power in proportion to their Q range QMAX - QMIN: bus {b} (lines "
                f"{', '.join(map(str, lines))})"
            )
            if any(r[5] != vg for _, r in rows):
                rep.assume(f"bus {b}: the generators' VG differ; the first one's ({vg}) is held")
        kind = {3: "slack", 2: "pv", 1: "pq"}[btype[b]]
        for j, (line, r) in enumerate(rows):
            gid += 1
            origin = f"{fname} line {line}"
            gkind = "pv" if kind == "slack" and j > 0 else kind  # the first on the reference bus balances it
            if kind == "pq":
                rep.assume(f"a generator on a PQ bus is a fixed P, Q injection: bus {b} ({origin})")
            pg, qg = r[1], r[2]
            sn = max(r[6], 1.2 * abs(complex(pg, qg)))
            if not sn > 0:
                sn = base
            q_range = r[3] - r[4]
            gen_t.add(
                origin,
                id=gid,
                bus=b,
                kind=gkind,
                p_pu=pg / base,
                v_pu=vg if vg > 0 else 1.0,
                angle_rad=bus_va[b] if gkind == "slack" else 0.0,
                q_pu=qg / base if kind == "pq" else 0.0,
                q_share=q_range if math.isfinite(q_range) and q_range > 0 else sn,
            )
            add_default_machine(
                dynamics, genrou_t, gencls_t, f"default dynamics for generator {gid} ({origin})", gid, gid, sn,
                bus_vn[b]
            )  # fmt: skip
            rep.id_maps.append(f"generator/machine {gid}: bus {b}, mpc.gen at {origin}")
    rep.read = [
        f"{fname}: MATPOWER case format 2, baseMVA {base:g}",
        f"{len(bus_t)} buses, {len(line_t)} branches, {len(load_t)} loads, {len(shunt_t)} shunts, "
        f"{len(gen_t)} generators ({sum(len(v) for v in groups.values())} mpc.gen rows in service)",
    ]
    rep.assume("loads are constant power in the power flow and constant impedance in the dynamics (p_z = q_z = 1)")
    rep.assume(
        f"default dynamics for every generator (MATPOWER has no dynamic data): {dtext}, on the machine "
        "base Sn = max(MBASE, 1.2 |PG + j QG|) MVA and the bus base kV"
    )
    rep.assume("generator Q limits (QMAX, QMIN) are not enforced; PMAX, PMIN, ratings and costs are not used")
    rep.assume(f"system frequency {freq_hz:g} Hz (not in the MATPOWER format)")
    name = re.sub(r"\W", "_", rd.function_name or path.stem)
    title = rd.title
    if title and title.split()[0].lower() == name.lower():  # "%CASE9    Power flow data for ..."
        title = f"{name}: {title[len(title.split()[0]) :].strip()}"
    header = {
        "name": name,
        "title": title or f"{name} (MATPOWER)",
        "base_mva": base,
        "freq_hz": float(freq_hz),
        "source": f"imported from the MATPOWER case {fname} by wind_grid_envs.sim.importers.matpower",
        "notes": "Imported from MATPOWER. Assumptions:\n" + "\n".join(f"- {a}" for a in rep.assumptions),
    }
    tables = [bus_t, line_t, shunt_t, load_t, gen_t, genrou_t, gencls_t]
    _size_machines_to_the_power_flow(assemble(header, tables, rep, path), genrou_t, gencls_t, base, rep)
    return assemble(header, tables, rep, path)


def _size_machines_to_the_power_flow(imp: Imported, genrou_t, gencls_t, base: float, rep: ImportReport) -> None:
    """Raise a default machine's base to 1.2 times its generator's output in the solved power flow where that is
    above it: the file's QG need not be the power flow's Q (Q limits are not enforced, so a PV generator holds
    its VG with whatever Q it takes), and a machine far above its rating starts at a rotor angle near 180 deg
    (case2383wp: 34.5 MVAr on a 1.2 MVA machine). A case whose power flow fails is left as it is (its build
    reports the failure)."""
    from ..case import CaseError
    from ..network.powerflow import PowerFlowError, solve_power_flow

    try:
        pf = solve_power_flow(imp.case())
    except (CaseError, PowerFlowError):
        return
    raised = []
    for tb in (genrou_t, gencls_t):
        c_gen, c_sn = tb.columns.index("gen"), tb.columns.index("sn_mva")
        for row in tb.rows:
            need = 1.2 * abs(pf.s_unit[int(row[c_gen])]) * base
            if need > row[c_sn]:
                row[c_sn] = need
                raised.append(int(row[c_gen]))
    if raised:
        rep.assume(
            "default machines whose power-flow output loads them above 1/1.2 of that base get Sn = 1.2 |S| of the "
            f"solved power flow: generator {listed(raised)}"
        )
