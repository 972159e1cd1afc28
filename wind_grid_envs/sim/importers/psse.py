"""PSS/E RAW power-flow files (``.raw``, revisions 32 to 35) -> a case mapping for
:func:`~wind_grid_envs.sim.case.parse_case`; with a DYR file (:mod:`.dyr`) for the dynamics.

Format: PSS/E 32 to 35 Program Operation Manuals, chapter "Power Flow Raw Data File Contents". The version is
the REV field of the case identification record (``IC, SBASE, REV, XFRRAT, NXFRAT, BASFRQ``, then two title
lines). v32 has no induction machine section and shorter bus, load and transformer records (the fields read
here are where v33 has them); v34 adds a system-wide data section (skipped) and a system switching device
section, and changes the generator (NREG), branch and winding (NAME, RATE1..RATE12) and switched-shunt records;
v35 keeps v34's layout for the fields read (it adds BASLOD after PB, NODE1 after CONT1, load DGEN fields, a
switched-shunt ID). Sections end with ``0 / END OF ...
DATA``; ``Q`` ends the file. Fields are comma or blank separated, strings quoted, ``/`` starts a comment.

Records read (powers in MW/MVAr, impedances in pu on SBASE unless stated, angles in degrees):

* bus ``I, 'NAME', BASKV, IDE, AREA, ZONE, OWNER, VM, VA``: IDE 3 slack, 2 PV, 1 PQ, 4 isolated (skipped,
  with everything attached); BASKV -> vn_kv; VM, VA -> the power-flow starting point (and the slack angle);
* load ``I, ID, STATUS, AREA, ZONE, PL, QL, IP, IQ, YP, YQ``: status 0 skipped; YP, YQ (MW/MVAr at 1 pu) ->
  a shunt g = YP/SBASE, b = YQ/SBASE (PSS/E: YQ is negative for an inductive load, capacitive positive as the
  fixed shunt's BL; constant admittance in the power flow too, as PSS/E); PL + IP*VM (the
  constant-current part at the file's VM) -> the load's power-flow value, with the fractions p_i = IP*VM/P and
  p_z (or p_p) = PL/P in the dynamics: PL becomes constant impedance in the dynamics by default (as PSS/E CONL
  with 100 % admittance, and ANDES), constant power with ``constant_power_load="p"``;
* fixed shunt ``I, ID, STATUS, GL, BL`` -> shunt GL/SBASE, BL/SBASE (capacitive positive);
* generator ``I, ID, PG, QG, QT, QB, VS, IREG, [NREG,] MBASE, ZR, ZX, RT, XT, GTAP, STAT``: STAT 0 skipped;
  VS at its own bus (remote regulation is reported and not modelled); each is a generator with its own machine,
  several on one bus sharing its reactive power in proportion to QT - QB (the first on the swing bus balances it);
  Q limits are not enforced; (bus, machine id) -> the integer generator and machine ids;
* non-transformer branch ``I, J, CKT, R, X, B, ...`` (v33 RATEA..C; v34 NAME, RATE1..12), then ``GI, BI, GJ,
  BJ, ST``: ST 0 kept out of service; line shunts become bus shunts (reported);
* v34 system switching device ``I, J, CKT, X, ..., STAT``: a branch of reactance X;
* two-winding transformer (4 lines): ``I, J, K=0, CKT, CW, CZ, CM, MAG1, MAG2, NMETR, 'NAME', STAT``;
  ``R1-2, X1-2, SBASE1-2``; ``WINDV1, NOMV1, ANG1, ...``; ``WINDV2, NOMV2``. Winding ratios t1, t2 in pu of
  the bus base kV (CW 1: as given; CW 2: kV / BASKV; CW 3: pu of NOMV, NOMV 0 = BASKV); impedance z on SBASE
  (CZ 1; CZ 2: pu on SBASE1-2 and NOMV1; CZ 3: load loss in W and |Z| in pu on SBASE1-2). With z between the
  two ideal ratios, the branch is t = t1/t2 on the from side with the series impedance z t2^2, phase ANG1;
  the magnetising admittance (CM 1: pu on SBASE; CM 2: no-load loss W and exciting current pu on SBASE1-2)
  is a shunt at bus I. Tap and phase control is not modelled (the ratio stays at WINDV1/WINDV2);
* three-winding transformer (5 lines): ``I, J, K, CKT, CW, CZ, CM, MAG1, MAG2, NMETR, 'NAME', STAT``;
  ``R1-2, X1-2, SBASE1-2, R2-3, X2-3, SBASE2-3, R3-1, X3-1, SBASE3-1, VMSTAR, ANSTAR``; one winding line each
  (``WINDVk, NOMVk, ANGk, ...``): its star (T) equivalent, a star point bus (numbered above the file's buses,
  starting at VMSTAR, ANSTAR) and one transformer branch per winding from its bus to the star point, of ratio
  t_k (CW as above) and phase ANGk, with Z1 = (Z12 + Z31 - Z23)/2, Z2 = (Z12 + Z23 - Z31)/2,
  Z3 = (Z23 + Z31 - Z12)/2 (negative parts kept); CZ 2/3 from the winding MVA bases; the magnetising admittance
  at the star point; STAT 0 all out, 2/3/4 winding 2/3/1 out;
* switched shunt: held at BINIT (MVAr at 1 pu), a fixed shunt; no switching.

Area, zone, owner, inter-area, DC lines, FACTS, impedance correction, GNE,
multi-section line, induction machine and substation data are skipped and listed in the report, with their
line numbers. Branches are named ``Line_k``, k counting branch, switching-device and transformer records in
file order. A malformed record (a non-number, a missing field) is a CaseError naming the file and line.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from .common import Imported, ImportReport, TableBuilder, assemble, deg_to_rad, file_error, listed
from .defaults import DYNAMICS, GENCLS_TEXT, GENROU_TEXT, add_default_machine, machine_tables

REQUIRED = object()


class Tok(str):
    """A field of a record; ``quoted`` if it was a quoted string."""

    quoted = False


def split_fields(text: str, path, line: int) -> tuple[list[Tok | None], bool]:
    """The fields of one line (``None`` for an empty field between commas) and whether a ``/`` (outside
    quotes) ended it."""
    toks: list[Tok | None] = []
    i, n, need = 0, len(text), False
    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
            continue
        if c == ",":
            if need or not toks:
                toks.append(None)
            need = True
            i += 1
            continue
        if c == "/":
            if need:
                toks.append(None)
            return toks, True
        if c in "'\"":
            j = text.find(c, i + 1)
            if j < 0:
                raise file_error(path, line, f"unterminated string {text[i:]!r}")
            t = Tok(text[i + 1 : j])
            t.quoted = True
            toks.append(t)
            i = j + 1
        else:
            j = i
            while j < n and not text[j].isspace() and text[j] not in ",/'\"":
                j += 1
            toks.append(Tok(text[i:j]))
            i = j
        need = False
    if need:
        toks.append(None)
    return toks, False


@dataclass
class Record:
    """One record (one or more lines) of a section: its fields per line and its first line number."""

    line: int
    fields: list[list[Tok | None]]
    path: object
    kind: str

    def get(self, k: int, name: str, default=REQUIRED, typ=float, part: int = 0):
        f = self.fields[part]
        v = f[k] if k < len(f) else None
        ln = self.line + part
        if v is None or (v == "" and not v.quoted):
            if default is REQUIRED:
                raise file_error(self.path, ln, f"{self.kind} record: field {k + 1} ({name}) is missing")
            return default
        if typ is str:
            return str(v).strip()
        if typ == "deg":  # degrees -> radians, correctly rounded from the text
            x = self.get(k, name, default, float, part)
            return deg_to_rad(str(v)) if math.isfinite(x) else x
        if v.quoted:
            raise file_error(self.path, ln, f"{self.kind} record: field {k + 1} ({name}) must be a number, got '{v}'")
        try:
            if "_" in str(v):  # Python's float() reads 4_50.0 as 450.0; PSS/E does not
                raise ValueError
            x = float(v)
        except ValueError:
            raise file_error(
                self.path, ln, f"{self.kind} record: field {k + 1} ({name}) must be a number, got {str(v)!r}"
            ) from None
        if not math.isfinite(x):
            raise file_error(self.path, ln, f"{self.kind} record: field {k + 1} ({name}) = {x!r} is not finite")
        if typ is int:
            if not x.is_integer():
                raise file_error(
                    self.path, ln, f"{self.kind} record: field {k + 1} ({name}) must be an integer, got {str(v)!r}"
                )
            return int(x)
        return x


# section names in each revision's order; the "BEGIN ... DATA" text of a terminator is matched to them
_V33 = [
    "bus",
    "load",
    "fixed shunt",
    "generator",
    "branch",
    "transformer",
    "area",
    "two-terminal dc",
    "vsc dc",
    "impedance correction",
    "multi-terminal dc",
    "multi-section line",
    "zone",
    "inter-area transfer",
    "owner",
    "facts",
    "switched shunt",
    "gne",
    "induction machine",
]
#: v32 has no induction machine section (v33 adds it at the end); v34 adds the system switching devices after the
#: branches and the substations at the end; v35 keeps v34's sections
_V34 = [*_V33[:5], "system switching device", *_V33[5:], "substation"]
ORDER = {32: _V33[:-1], 33: _V33, 34: _V34, 35: _V34}
#: the revisions whose records follow v34's layout (NREG, NAME and RATE1..RATE12, the system-wide data section)
V34_LAYOUT = (34, 35)
_MATCH = [
    ("substation", "substation"),
    ("switching device", "system switching device"),
    ("impedance correction", "impedance correction"),
    ("two-terminal", "two-terminal dc"),
    ("multi-terminal", "multi-terminal dc"),
    ("multi-section", "multi-section line"),
    ("voltage source converter", "vsc dc"),
    ("vsc", "vsc dc"),
    ("inter-area", "inter-area transfer"),
    ("fixed shunt", "fixed shunt"),
    ("switched shunt", "switched shunt"),
    ("induction", "induction machine"),
    ("non-transformer branch", "branch"),  # (written by some tools) before "transformer"
    ("transformer", "transformer"),
    ("branch", "branch"),
    ("generator", "generator"),
    ("load", "load"),
    ("facts", "facts"),
    ("gne", "gne"),
    ("area", "area"),
    ("zone", "zone"),
    ("owner", "owner"),
    ("bus", "bus"),
]
SUPPORTED = {
    "bus",
    "load",
    "fixed shunt",
    "generator",
    "branch",
    "system switching device",
    "transformer",
    "switched shunt",
}


def _section_named(comment: str) -> str | None:
    m = re.search(r"begin\s+(.*?)\s+data", comment, re.I)
    if not m:
        return None
    name = m.group(1).lower()
    return next((key for sub, key in _MATCH if sub in name), None)


def _is_terminator(toks) -> bool:
    return bool(toks) and toks[0] is not None and not toks[0].quoted and toks[0].strip() in ("0", "Q", "q")


def read_sections(path: Path, lines: list[str], rev: int, start: int, report: ImportReport) -> dict:
    """The records of each section (a list of ``(line number, fields)``) from line index ``start`` on."""
    order = ORDER[rev]
    out: dict[str, list[tuple[int, list]]] = {k: [] for k in order}
    k, i, n = 0, start, len(lines)
    while i < n and k < len(order):
        text = lines[i]
        toks, _ = split_fields(text, path, i + 1)
        if not toks:
            i += 1
            continue
        if _is_terminator(toks):
            if toks[0].strip() in ("Q", "q"):
                break
            named = _section_named(text[text.find("/") + 1 :] if "/" in text else "")
            nxt = k + 1
            if named in order and order.index(named) > k:
                nxt = order.index(named)
            elif named == order[k] and not out[order[k]]:
                # "END OF SYSTEM-WIDE DATA, BEGIN BUS DATA" in a file whose REV has no such section (ANDES's
                # wscc9_3wxfr.raw says 33): it ends the section before this one, which is still to come
                nxt = k
                report.assume(f"line {i + 1} ends a section revision {rev} does not have; read as its "
                              f"beginning of {order[k]} data")  # fmt: skip
            k = nxt
            i += 1
            continue
        nl = 1
        if order[k] == "transformer":  # 4 lines (two-winding, K = 0) or 5; line 2 may start with R1-2 = 0
            kf = toks[2] if len(toks) > 2 else None
            nl = 4 if kf is None or kf.strip() in ("0", "") else 5
            if i + nl > n:
                raise file_error(path, i + 1, f"transformer record: expected {nl} lines, the file ends")
        for p in range(nl):
            out[order[k]].append((i + p + 1, toks if p == 0 else split_fields(lines[i + p], path, i + p + 1)[0]))
        i += nl
    fname = path.name
    for sec in order:
        recs = out[sec]
        if recs and sec not in SUPPORTED:
            why = (
                "not used (no network data)"
                if sec in ("area", "zone", "owner", "inter-area transfer")
                else "not supported by the engine (not read)"
            )
            report.skip(fname, recs[0][0], f"{sec} data ({len(recs)} line(s), lines {recs[0][0]}-{recs[-1][0]})", why)
    return out


def read_raw(
    path: str | Path, dyr: str | Path | None = None, dynamics: str = "gencls", constant_power_load: str = "z"
) -> Imported:
    """Import a PSS/E RAW file (module docstring) and, if given, its DYR dynamics file (:mod:`.dyr`)."""
    from . import dyr as dyr_mod

    path = Path(path)
    if dynamics not in DYNAMICS:
        raise file_error(path, None, f"unknown default dynamics {dynamics!r}; choose from {DYNAMICS}")
    if constant_power_load not in ("z", "p"):
        raise file_error(path, None, f"constant_power_load must be 'z' or 'p', got {constant_power_load!r}")
    try:
        lines = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise file_error(path, None, f"cannot be read: {exc}") from exc
    fname = path.name
    rep = ImportReport()
    if not lines:
        raise file_error(path, 1, "empty file")
    head = Record(1, [split_fields(lines[0], path, 1)[0]], path, "case identification")
    sbase = head.get(1, "SBASE", 100.0)
    rev = head.get(2, "REV", None, int)
    if rev is None:
        raise file_error(path, 1, "no REV field in the case identification record: RAW revisions 32 to 35 are read")
    if rev not in ORDER:
        raise file_error(path, 1, f"RAW revision {rev} is not supported (32 to 35 are read)")
    if not sbase > 0:
        raise file_error(path, 1, f"SBASE must be positive, got {sbase}")
    freq = head.get(5, "BASFRQ", 0.0)
    if not freq > 0:
        rep.assume("BASFRQ is not given: 60 Hz")
        freq = 60.0
    if head.get(0, "IC", 0, int) != 0:
        rep.assume("IC = 1 (add to the working case) is read as a complete case")
    title = lines[1].strip() if len(lines) > 1 else ""
    title2 = lines[2].strip() if len(lines) > 2 else ""
    start = 3
    if rev in V34_LAYOUT:  # system-wide data: up to its "0 /" terminator
        j = start
        while j < len(lines) and not _is_terminator(split_fields(lines[j], path, j + 1)[0]):
            j += 1
        if j > start:
            rep.skip(fname, start + 1, f"system-wide data (lines {start + 1}-{j})", "not used")
        start = j + 1
    sec = read_sections(path, lines, rev, start, rep)
    b = _Builder(path, rev, sbase, rep, constant_power_load)
    b.buses(sec["bus"])
    b.loads(sec["load"])
    b.fixed_shunts(sec["fixed shunt"])
    b.generators(sec["generator"])
    b.branches(sec["branch"])
    if rev in V34_LAYOUT:
        b.switching_devices(sec["system switching device"])
    b.transformers(sec["transformer"])
    b.switched_shunts(sec["switched shunt"])
    b.finish_generators()

    genrou_t, gencls_t = machine_tables(f"imported from {Path(dyr).name if dyr else fname}")
    ctrl: list[TableBuilder] = []
    if dyr is not None:
        ctrl = dyr_mod.read_dyr(Path(dyr), b.machines, genrou_t, gencls_t, rep, sbase)
        src_dyn = f" and the PSS/E DYR file {Path(dyr).name}"
    else:
        src_dyn = ""
        rep.assume("no DYR file: every machine gets the default dynamics")
    dtext = GENCLS_TEXT if dynamics == "gencls" else GENROU_TEXT
    have = {int(r[0]) for r in genrou_t.rows} | {int(r[0]) for r in gencls_t.rows}
    machines = list(b.machines.values())
    n_from_dyr = len(have)
    for m in machines:
        if m.mid in have:
            continue
        have.add(m.mid)
        zx = m.zx if dynamics == "gencls" and m.zx > 0 else None
        ra = m.zr if dynamics == "gencls" and zx is not None else None
        add_default_machine(
            dynamics,
            genrou_t,
            gencls_t,
            f"default dynamics for {m.label} (no DYR machine model)",
            m.mid,
            m.gen,
            m.mbase,
            m.vn,
            xd1=zx,
            ra=ra,
        )
        if dyr is not None:
            rep.skip(Path(dyr).name, None, f"machine {m.label}", f"no DYR machine model: default {dtext} given")
    if n_from_dyr < len(machines):
        extra = "; x'd = ZX and ra = ZR of the RAW generator (ZSORCE) where ZX > 0" if dynamics == "gencls" else ""
        rep.assume(f"machines without a DYR machine model get the default dynamics: {dtext}{extra}, on MBASE")
    rep.read = [f"{fname}: PSS/E RAW revision {rev}, SBASE {sbase:g} MVA, {freq:g} Hz"] + b.counts()
    if dyr is not None:
        controls = ", ".join(f"{len(t)} {t.name.upper()}" for t in ctrl if len(t)) or "no machine controls"
        n_default = len(machines) - n_from_dyr
        rep.read.append(f"{Path(dyr).name}: {controls}; machines: {n_from_dyr} from the DYR file, {n_default} default")
    load_dyn = "constant impedance" if constant_power_load == "z" else "constant power"
    rep.assume(f"constant-power load parts (PL, QL) are {load_dyn} in the dynamics (constant power in the power flow)")
    rep.assume("generator Q limits (QT, QB) are not enforced; ratings, owners and RT/XT/GTAP are not used")
    for x in b.machine_map():
        rep.id_maps.append(x)
    name = re.sub(r"\W", "_", path.stem)
    header = {
        "name": name,
        "title": title or f"{name} (PSS/E RAW)",
        "base_mva": sbase,
        "freq_hz": freq,
        "source": f"imported from the PSS/E RAW file {fname}{src_dyn} by wind_grid_envs.sim.importers",
        "notes": (f"{title2}\n" if title2 else "")
        + "Imported from PSS/E. Assumptions:\n"
        + "\n".join(f"- {a}" for a in rep.assumptions),
    }
    tables = b.tables() + [genrou_t, gencls_t] + ctrl
    return assemble(header, tables, rep, path)


@dataclass
class Machine:
    """A RAW generator in service, with its own machine, as the DYR records see it."""

    bus: int
    mach_id: str
    mid: int
    gen: int
    mbase: float
    zr: float
    zx: float
    vn: float
    line: int

    @property
    def label(self) -> str:
        return f"{self.mid} (bus {self.bus}, id '{self.mach_id}')"


class _Builder:
    """The case tables from the RAW sections."""

    def __init__(self, path: Path, rev: int, sbase: float, rep: ImportReport, pl_model: str):
        self.path, self.rev, self.sbase, self.rep, self.pl_model = path, rev, sbase, rep, pl_model
        self.fname = path.name
        pu = f"pu ({sbase:g} MVA)"
        src = f"imported from {self.fname}"
        self.bus_t = TableBuilder(
            "bus",
            ["id", "name", "vn_kv", "area", "v0_pu", "a0_rad"],
            {"vn_kv": "kV", "v0_pu": "pu", "a0_rad": "rad"},
            f"{src} bus data (BASKV, AREA, VM, VA)",
        )
        self.load_t = TableBuilder(
            "load",
            ["id", "bus", "p_pu", "q_pu", "p_z", "p_i", "p_p", "q_z", "q_i", "q_p"],
            {"p_pu": pu, "q_pu": pu, **{c: "fraction" for c in ("p_z", "p_i", "p_p", "q_z", "q_i", "q_p")}},
            f"{src} load data: (PL + IP*VM)/SBASE, (QL + IQ*VM)/SBASE",
            {
                "p_z": f"PL as constant {'impedance' if pl_model == 'z' else 'power'} in the "
                "dynamics, IP as constant current"
            },
        )
        self.shunt_t = TableBuilder(
            "shunt",
            ["id", "bus", "g_pu", "b_pu"],
            {"g_pu": pu, "b_pu": f"{pu}, capacitive positive"},
            f"{src} fixed shunts (GL, BL), load admittances (YP, -YQ), line shunts, "
            "transformer magnetising admittances, switched shunts at BINIT, / SBASE",
        )
        self.line_t = TableBuilder(
            "line",
            ["id", "from_bus", "to_bus", "r_pu", "x_pu", "b_pu", "in_service"],
            {"r_pu": pu, "x_pu": pu, "b_pu": f"{pu}, total charging"},
            f"{src} non-transformer branch data",
        )
        self.xf_t = TableBuilder(
            "transformer",
            ["id", "from_bus", "to_bus", "r_pu", "x_pu", "tap", "phase_deg", "in_service"],
            {
                "r_pu": f"{pu}, z t2^2",
                "x_pu": f"{pu}, z t2^2",
                "tap": "pu, t1/t2 on the from side",
                "phase_deg": "deg (ANG1)",
            },
            f"{src} two-winding transformer data",
        )
        self.gen_t = TableBuilder(
            "generator",
            ["id", "bus", "kind", "p_pu", "v_pu", "angle_rad", "q_pu", "q_share"],
            {"p_pu": pu, "v_pu": "pu", "angle_rad": "rad", "q_pu": pu, "q_share": "MVAr (QT - QB; MBASE if not > 0)"},
            f"{src} generator data (PG, VS; QG for a PQ-bus generator; the slack angle from its bus VA; QT - QB)",
        )
        self.btype: dict[int, int] = {}
        self.bline: dict[int, int] = {}
        self.vn: dict[int, float] = {}
        self.vm: dict[int, float] = {}
        self.va: dict[int, float] = {}
        self.area: dict[int, int] = {}
        self.gen_groups: dict[int, list[tuple[Record, dict]]] = {}
        self.machines: dict[tuple[int, str], Machine] = {}
        self.n_branch = 0
        self.star_ids: list[int] = []
        self.n_three_winding = 0
        self.n_star_branches = 0
        self.cod: list[str] = []
        self.n_sw = 0

    def tables(self) -> list[TableBuilder]:
        return [self.bus_t, self.line_t, self.xf_t, self.shunt_t, self.load_t, self.gen_t]

    def counts(self) -> list[str]:
        return [
            f"{len(self.bus_t)} buses ({len(self.star_ids)} star points), {len(self.line_t)} branches, "
            f"{len(self.xf_t) - self.n_star_branches} two-winding and {self.n_three_winding} three-winding "
            "transformers, "
            f"{len(self.load_t)} loads, {len(self.shunt_t)} shunts, {len(self.gen_t)} generators"
        ]

    def rec(self, line, toks, kind: str) -> Record:
        return Record(line, [toks], self.path, kind)

    def _bus(self, r: Record, k: int, name: str, part: int = 0) -> int | None:
        """A bus reference: None if the bus is isolated (the record is then skipped by the caller)."""
        bus = abs(r.get(k, name, REQUIRED, int, part))
        if bus not in self.btype:
            raise file_error(self.path, r.line + part, f"{r.kind} record: bus {bus} is not in the bus data")
        return None if self.btype[bus] == 4 else bus

    def buses(self, recs) -> None:
        kv0, vm0 = [], []  # buses with BASKV 0, VM 0: one report line each
        for line, toks in recs:
            r = self.rec(line, toks, "bus")
            i = r.get(0, "I", REQUIRED, int)
            if i in self.btype:
                raise file_error(self.path, line, f"bus {i} appears twice (first at line {self.bline[i]})")
            name = r.get(1, "NAME", "", str) or f"BUS{i}"
            baskv = r.get(2, "BASKV", 0.0)
            ide = r.get(3, "IDE", 1, int)
            if ide not in (1, 2, 3, 4):
                raise file_error(self.path, line, f"bus {i}: IDE must be 1, 2, 3 or 4, got {ide}")
            area = r.get(4, "AREA", 1, int)
            vm, va = r.get(7, "VM", 1.0), r.get(8, "VA", 0.0, "deg")
            self.btype[i], self.bline[i] = ide, line
            if ide == 4:
                self.rep.skip(self.fname, line, f"bus {i}", "isolated (IDE 4), with everything attached to it")
                continue
            if not baskv > 0:
                kv0.append(i)
                baskv = 1.0
            if vm < 0:
                raise file_error(self.path, line, f"bus {i}: VM must be > 0, got {vm:g}")
            if vm == 0:
                vm0.append(i)
            self.vn[i], self.vm[i], self.va[i], self.area[i] = baskv, vm if vm > 0 else 1.0, va, area
            self.bus_t.add(
                f"{self.fname} line {line}",
                id=i,
                name=name,
                vn_kv=baskv,
                area=area,
                v0_pu=self.vm[i],
                a0_rad=self.va[i],
            )
        if kv0:
            self.rep.assume(f"buses with BASKV 0 are given 1 kV (only per-unit data are used): bus {listed(kv0)}")
        if vm0:
            self.rep.assume(f"buses with VM 0 start the power flow at 1 pu: bus {listed(vm0)}")
        if sum(1 for t in self.btype.values() if t == 3) != 1:
            slack = [b for b, t in self.btype.items() if t == 3]
            raise file_error(
                self.path,
                self.bline[slack[1]] if len(slack) > 1 else None,
                f"{len(slack)} swing buses (IDE 3) {slack}: the engine needs exactly one",
            )

    def _shunt(self, origin: str, sid: str, bus: int, g: float, b: float) -> None:
        self.shunt_t.add(origin, id=sid, bus=bus, g_pu=g, b_pu=b)

    def loads(self, recs) -> None:
        for line, toks in recs:
            r = self.rec(line, toks, "load")
            bus = self._bus(r, 0, "I")
            lid = r.get(1, "ID", "1", str)
            what = f"load '{lid}' at bus {abs(r.get(0, 'I', REQUIRED, int))}"
            st = r.get(2, "STATUS", 1, int)
            pl, ql, ip, iq, yp, yq = (
                r.get(k, n, 0.0) for k, n in zip(range(5, 11), ("PL", "QL", "IP", "IQ", "YP", "YQ"), strict=True)
            )
            if bus is None:
                self.rep.skip(self.fname, line, what, "on an isolated bus")
                continue
            if st == 0:
                self.rep.skip(self.fname, line, what, "out of service (STATUS 0)")
                continue
            origin = f"{self.fname} line {line}"
            if yp or yq:
                self._shunt(origin, f"Y_{bus}_{lid}", bus, yp / self.sbase, yq / self.sbase)
            if not (pl or ql or ip or iq):
                continue
            vm = self.vm[bus]
            if ip or iq:
                self.rep.assume(
                    "constant-current load parts (IP, IQ) enter the power flow at the RAW bus voltage "
                    "VM (P = IP*VM; the engine's power flow has constant-power loads only)"
                )
            fr = {}
            for part, const, cur in (("p", pl, ip * vm), ("q", ql, iq * vm)):
                tot = const + cur
                main = "z" if self.pl_model == "z" else "p"
                f = {"z": 0.0, "i": 0.0, "p": 0.0}
                if tot == 0 or cur == 0:
                    f[main] = 1.0
                elif const == 0:
                    f["i"] = 1.0
                else:
                    fi = cur / tot
                    if not 0.0 <= fi <= 1.0:
                        self.rep.assume(
                            f"{what} (line {line}): {part.upper()}L and I{part.upper()} have opposite "
                            f"signs; all of it is constant {'impedance' if main == 'z' else 'power'}"
                        )
                        f[main] = 1.0
                    else:
                        f["i"], f[main] = fi, 1.0 - fi
                fr |= {f"{part}_{k}": v for k, v in f.items()}
            self.load_t.add(
                origin,
                id=f"PQ_{bus}_{lid}",
                bus=bus,
                p_pu=(pl + ip * vm) / self.sbase,
                q_pu=(ql + iq * vm) / self.sbase,
                **fr,
            )

    def fixed_shunts(self, recs) -> None:
        for line, toks in recs:
            r = self.rec(line, toks, "fixed shunt")
            bus = self._bus(r, 0, "I")
            sid = r.get(1, "ID", "1", str)
            st = r.get(2, "STATUS", 1, int)
            gl, bl = r.get(3, "GL", 0.0), r.get(4, "BL", 0.0)
            if bus is None or st == 0:
                self.rep.skip(
                    self.fname,
                    line,
                    f"fixed shunt '{sid}'",
                    "on an isolated bus" if bus is None else "out of service (STATUS 0)",
                )
                continue
            self._shunt(f"{self.fname} line {line}", f"Shunt_{bus}_{sid}", bus, gl / self.sbase, bl / self.sbase)

    def generators(self, recs) -> None:
        o = 1 if self.rev in V34_LAYOUT else 0  # v34, v35: NREG after IREG
        for line, toks in recs:
            r = self.rec(line, toks, "generator")
            ibus = abs(r.get(0, "I", REQUIRED, int))
            bus = self._bus(r, 0, "I")
            gid = r.get(1, "ID", "1", str)
            v = {
                "PG": r.get(2, "PG", 0.0),
                "QG": r.get(3, "QG", 0.0),
                "QT": r.get(4, "QT", 9999.0),
                "QB": r.get(5, "QB", -9999.0),
                "VS": r.get(6, "VS", 1.0),
                "IREG": r.get(7, "IREG", 0, int),
                "MBASE": r.get(8 + o, "MBASE", self.sbase),
                "ZR": r.get(9 + o, "ZR", 0.0),
                "ZX": r.get(10 + o, "ZX", 1.0),
                "STAT": r.get(14 + o, "STAT", 1, int),
                "id": gid,
            }
            what = f"generator '{gid}' at bus {ibus}"
            if bus is None:
                self.rep.skip(self.fname, line, what, "on an isolated bus")
                continue
            if v["STAT"] == 0:
                self.rep.skip(self.fname, line, what, "out of service (STAT 0)")
                continue
            if not v["MBASE"] > 0:
                raise file_error(self.path, line, f"{what}: MBASE must be positive, got {v['MBASE']}")
            if v["IREG"] not in (0, bus):
                self.rep.assume(
                    f"remote voltage regulation is not modelled: {what} holds VS at its own bus "
                    f"(IREG {v['IREG']}, line {line})"
                )
            dup = next((q.line for q, w in self.gen_groups.get(bus, []) if w["id"] == gid), None)
            if dup is not None:
                raise file_error(self.path, line, f"{what} appears twice (first at line {dup})")
            self.gen_groups.setdefault(bus, []).append((r, v))

    def finish_generators(self) -> None:
        for bus, ty in self.btype.items():
            if ty == 2 and bus not in self.gen_groups:
                self.rep.assume(
                    f"a PV bus without a generator in service is a PQ bus: bus {bus} (line {self.bline[bus]})"
                )
        slack = next(b for b, t in self.btype.items() if t == 3)
        if slack not in self.gen_groups:
            raise file_error(self.path, self.bline[slack], f"the swing bus {slack} has no generator in service")
        k = 0
        for bus, group in self.gen_groups.items():
            kind = {3: "slack", 2: "pv", 1: "pq"}[self.btype[bus]]
            vs = group[0][1]["VS"]
            if vs < 0:
                raise file_error(self.path, group[0][0].line, f"generator at bus {bus}: VS must be > 0, got {vs:g}")
            if vs == 0:
                self.rep.assume(f"generators with VS 0 hold 1 pu: bus {bus} (line {group[0][0].line})")
            if len(group) > 1:
                self.rep.assume(
                    f"several generators on one bus are each a generator with its own machine, sharing the bus's "
                    f"reactive power in proportion to their Q range QT - QB: bus {bus} (ids "
                    f"{', '.join(repr(v['id']) for _, v in group)})"
                )
                if any(v["VS"] != vs for _, v in group):
                    self.rep.assume(f"bus {bus}: its generators' VS differ; the first one's ({vs:g}) is held")
            for j, (r, v) in enumerate(group):
                k += 1
                origin = f"{self.fname} line {r.line}"
                gkind = "pv" if kind == "slack" and j > 0 else kind  # the first on the swing bus balances it
                if kind == "pq":
                    self.rep.assume(f"a generator on a PQ bus (IDE 1) is a fixed P, Q injection: bus {bus} ({origin})")
                q_range = v["QT"] - v["QB"]
                self.gen_t.add(
                    origin,
                    id=k,
                    bus=bus,
                    kind=gkind,
                    p_pu=v["PG"] / self.sbase,
                    v_pu=vs if vs > 0 else 1.0,
                    angle_rad=self.va[bus] if gkind == "slack" else 0.0,
                    q_pu=v["QG"] / self.sbase if kind == "pq" else 0.0,
                    q_share=q_range if math.isfinite(q_range) and q_range > 0 else v["MBASE"],
                )
                self.machines[(bus, v["id"])] = Machine(
                    bus, v["id"], k, k, v["MBASE"], v["ZR"], v["ZX"], self.vn[bus], r.line
                )

    def machine_map(self) -> list[str]:
        out = []
        for (bus, mid), m in self.machines.items():
            out.append(
                f"generator/machine {m.mid}: bus {bus}, machine id '{mid}' (line "
                f"{next(r.line for r, v in self.gen_groups[bus] if v['id'] == mid)})"
            )
        return out

    def _ends(self, r: Record, what: str, kj: int = 1):
        f, t = self._bus(r, 0, "I"), self._bus(r, kj, "J")
        if f is None or t is None:
            self.rep.skip(self.fname, r.line, what, "connects an isolated bus")
            return None
        if f == t:
            raise file_error(self.path, r.line, f"{what}: both ends are bus {f}")
        return f, t

    def branches(self, recs) -> None:
        o = 10 if self.rev in V34_LAYOUT else 0  # v34, v35: NAME and RATE1..RATE12 in place of RATEA..RATEC
        for line, toks in recs:
            self.n_branch += 1
            r = self.rec(line, toks, "branch")
            ckt = r.get(2, "CKT", "1", str)
            what = f"branch Line_{self.n_branch} ({abs(r.get(0, 'I', REQUIRED, int))}-"
            what += f"{abs(r.get(1, 'J', REQUIRED, int))} ckt '{ckt}')"
            rr, x, bb = r.get(3, "R", 0.0), r.get(4, "X"), r.get(5, "B", 0.0)
            gi, bi, gj, bj = (r.get(k + o, n, 0.0) for k, n in zip(range(9, 13), ("GI", "BI", "GJ", "BJ"), strict=True))
            st = r.get(13 + o, "ST", 1, int)
            ends = self._ends(r, what)
            if ends is None:
                continue
            f, t = ends
            origin = f"{self.fname} line {line} ({f}-{t} ckt '{ckt}')"
            self.line_t.add(
                origin,
                id=f"Line_{self.n_branch}",
                from_bus=f,
                to_bus=t,
                r_pu=rr,
                x_pu=x,
                b_pu=bb,
                in_service=1 if st > 0 else 0,
            )
            if st > 0:
                for bus, g, b, end in ((f, gi, bi, "i"), (t, gj, bj, "j")):
                    if g or b:
                        self.rep.assume(
                            "line shunts (GI, BI, GJ, BJ) are bus shunts (they stay when the line "
                            f"opens): Line_{self.n_branch} (line {line})"
                        )
                        self._shunt(origin, f"Line_{self.n_branch}_{end}", bus, g, b)
            else:
                self.rep.assume(f"out-of-service branches (ST 0) are kept out of service: Line_{self.n_branch}")

    def switching_devices(self, recs) -> None:
        for line, toks in recs:
            self.n_branch += 1
            r = self.rec(line, toks, "system switching device")
            ckt = r.get(2, "CKT", "1", str)
            what = f"switching device Line_{self.n_branch} (ckt '{ckt}')"
            x = r.get(3, "X", 0.0001)
            st = r.get(16, "STAT", 1, int)
            ends = self._ends(r, what)
            if ends is None:
                continue
            f, t = ends
            self.rep.assume("system switching devices are branches of their reactance X (default 0.0001 pu)")
            self.line_t.add(
                f"{self.fname} line {line} ({f}-{t} ckt '{ckt}')",
                id=f"Line_{self.n_branch}",
                from_bus=f,
                to_bus=t,
                r_pu=0.0,
                x_pu=x if x > 0 else 0.0001,
                b_pu=0.0,
                in_service=1 if st > 0 else 0,
            )

    def transformers(self, recs) -> None:
        i = 0
        while i < len(recs):
            line, toks = recs[i]
            first = self.rec(line, toks, "transformer")
            k = first.get(2, "K", 0, int)
            nl = 4 if k == 0 else 5
            if i + nl > len(recs) or any(recs[i + p][0] != line + p for p in range(nl)):
                raise file_error(self.path, line, f"transformer record: expected {nl} lines")
            self.n_branch += 1
            parts = [recs[i + p][1] for p in range(nl)]
            i += nl
            r = Record(line, parts, self.path, "transformer")
            ibus, jbus = abs(r.get(0, "I", REQUIRED, int)), abs(r.get(1, "J", REQUIRED, int))
            ckt = r.get(3, "CKT", "1", str)
            if k != 0:
                self._three_winding(r, ibus, jbus, abs(k), ckt)
                continue
            what = f"transformer Line_{self.n_branch} ({ibus}-{jbus} ckt '{ckt}')"
            cw, cz, cm = r.get(4, "CW", 1, int), r.get(5, "CZ", 1, int), r.get(6, "CM", 1, int)
            mag1, mag2 = r.get(7, "MAG1", 0.0), r.get(8, "MAG2", 0.0)
            st = r.get(11, "STAT", 1, int)
            r12, x12 = r.get(0, "R1-2", 0.0, part=1), r.get(1, "X1-2", part=1)
            sb12 = r.get(2, "SBASE1-2", self.sbase, part=1)
            ends = self._ends(r, what)
            if ends is None:
                continue
            f, t = ends
            bi, bj = self.vn[f], self.vn[t]
            nomv1 = r.get(1, "NOMV1", 0.0, part=2) or bi
            nomv2 = r.get(1, "NOMV2", 0.0, part=3) or bj
            w1 = r.get(0, "WINDV1", 1.0 if cw != 2 else bi, part=2)
            ang = r.get(2, "ANG1", 0.0, part=2)
            cod = r.get(15 if self.rev in V34_LAYOUT else 6, "COD1", 0, int, part=2)  # after RATA1-C1 (v34: 12)
            w2 = r.get(0, "WINDV2", 1.0 if cw != 2 else bj, part=3)
            if cw not in (1, 2, 3) or cz not in (1, 2, 3) or cm not in (1, 2):
                self.rep.skip(self.fname, line, what, f"CW {cw}, CZ {cz}, CM {cm}: unknown codes")
                continue
            if not sb12 > 0 and (cz != 1 or cm != 1):
                raise file_error(self.path, line + 1, f"{what}: SBASE1-2 must be positive, got {sb12}")
            t1 = self._winding_ratio(cw, w1, nomv1, bi)
            t2 = self._winding_ratio(cw, w2, nomv2, bj)
            if not (t1 > 0 and t2 > 0):
                raise file_error(self.path, line + 2, f"{what}: winding ratios must be positive, got {t1}, {t2}")
            rz, xz = self._impedance(cz, r12, x12, sb12, (nomv1 / bi) ** 2, line, what, "X1-2")
            if cz != 1:
                self.rep.assume(
                    "CZ 2/3 transformer impedances are converted from SBASE1-2 and NOMV1 to SBASE and the bus base kV"
                )
            if cod != 0:
                self.cod.append(f"Line_{self.n_branch}")
            origin = f"{self.fname} lines {line}-{line + 3} ({f}-{t} ckt '{ckt}')"
            self.xf_t.add(
                origin,
                id=f"Line_{self.n_branch}",
                from_bus=f,
                to_bus=t,
                r_pu=rz * t2 * t2,
                x_pu=xz * t2 * t2,
                tap=t1 / t2,
                phase_deg=ang,
                in_service=1 if st > 0 else 0,
            )
            if st == 0:
                self.rep.assume(f"out-of-service transformers (STAT 0) are kept out of service: Line_{self.n_branch}")
            if (mag1 or mag2) and st > 0:
                self.rep.assume("transformer magnetising admittances (MAG1, MAG2) are shunts at the winding-1 bus")
                self._shunt(origin, f"Line_{self.n_branch}_mag", f, *self._magnetising(cm, mag1, mag2, sb12))
        if self.cod:
            self.rep.assume(
                "transformer tap and phase control (COD1 != 0) is not modelled; the ratio stays at "
                f"WINDV1/WINDV2: {', '.join(self.cod[:10])}{' ...' if len(self.cod) > 10 else ''}"
            )

    def _winding_ratio(self, cw: int, windv: float, nomv: float, baskv: float) -> float:
        """A winding's ratio in pu of its bus base kV: CW 1 as given, CW 2 kV / BASKV, CW 3 pu of NOMV."""
        return {1: windv, 2: windv / baskv, 3: windv * nomv / baskv}[cw]

    def _impedance(self, cz: int, r: float, x: float, sbij: float, v_factor: float, line: int, what: str,
                   name: str) -> tuple[float, float]:  # fmt: skip
        """A winding pair's impedance (r, x) on SBASE: CZ 1 as given; CZ 2 pu on its winding MVA base ``sbij``;
        CZ 3 load loss in W and |Z| in pu on ``sbij``; ``v_factor``: (NOMV / BASKV)^2 of the winding it is
        referred to (1 where the winding base is the bus base)."""
        if cz == 1:
            return r, x
        if cz == 3:
            rw = r / (1e6 * sbij)
            if x < rw:
                raise file_error(self.path, line + 1, f"{what}: |Z| of {name} {x} pu is below its R {rw} pu")
            r, x = rw, math.sqrt(x * x - rw * rw)
        scale = (self.sbase / sbij) * v_factor
        return r * scale, x * scale

    def _magnetising(self, cm: int, mag1: float, mag2: float, sb12: float) -> tuple[float, float]:
        """The magnetising admittance (g, b) on SBASE: CM 1 as given; CM 2 no-load loss MAG1 in W and exciting
        current MAG2 in pu on SBASE1-2."""
        if cm == 1:
            return mag1, mag2
        g = mag1 / (1e6 * self.sbase)
        y = mag2 * sb12 / self.sbase
        return g, -math.sqrt(max(y * y - g * g, 0.0))

    def _three_winding(self, r: Record, ibus: int, jbus: int, kbus: int, ckt: str) -> None:
        """A three-winding transformer as its star (T) equivalent: a star point bus and, from each winding's bus
        to it, a transformer branch of the winding's ratio (and ANG) with its share of the impedances,
        Z1 = (Z12 + Z31 - Z23)/2 and its rotations (which may be negative); the magnetising admittance at the
        star point. STAT 2, 3, 4: winding 2, 3, 1 out of service."""
        line = r.line
        what = f"three-winding transformer {ibus}-{jbus}-{kbus} ckt '{ckt}' (lines {line}-{line + 4})"
        cw, cz, cm = r.get(4, "CW", 1, int), r.get(5, "CZ", 1, int), r.get(6, "CM", 1, int)
        mag1, mag2 = r.get(7, "MAG1", 0.0), r.get(8, "MAG2", 0.0)
        st = r.get(11, "STAT", 1, int)
        buses = [self._bus(r, 0, "I"), self._bus(r, 1, "J"), self._bus(r, 2, "K")]
        if any(b is None for b in buses):
            self.rep.skip(self.fname, line, what, "connects an isolated bus")
            return
        if len(set(buses)) < 3:
            raise file_error(self.path, line, f"{what}: two of its windings are on one bus")
        if cw not in (1, 2, 3) or cz not in (1, 2, 3) or cm not in (1, 2):
            self.rep.skip(self.fname, line, what, f"CW {cw}, CZ {cz}, CM {cm}: unknown codes")
            return
        names = (("R1-2", "X1-2", "SBASE1-2"), ("R2-3", "X2-3", "SBASE2-3"), ("R3-1", "X3-1", "SBASE3-1"))
        z, sb = [], []
        for p, (rn, xn, sn) in enumerate(names):
            rr, xx, sbij = (
                r.get(3 * p, rn, 0.0, part=1),
                r.get(3 * p + 1, xn, part=1),
                r.get(3 * p + 2, sn, self.sbase, part=1),
            )
            if not sbij > 0 and (cz != 1 or (cm != 1 and p == 0)):  # (CM 2 reads SBASE1-2, as a two-winding's)
                raise file_error(self.path, line + 1, f"{what}: {sn} must be positive, got {sbij}")
            z.append(complex(*self._impedance(cz, rr, xx, sbij, 1.0, line, what, xn)))
            sb.append(sbij)
        if cz != 1:
            self.rep.assume(
                "CZ 2/3 three-winding impedances are converted from their winding MVA bases to SBASE (the winding "
                "base voltage taken as the bus base kV)"
            )
        z12, z23, z31 = z
        zw = [(z12 + z31 - z23) / 2, (z12 + z23 - z31) / 2, (z23 + z31 - z12) / 2]
        vmstar = r.get(9, "VMSTAR", 1.0, part=1)
        anstar = r.get(10, "ANSTAR", 0.0, "deg", part=1)
        cod_k = 15 if self.rev in V34_LAYOUT else 6
        windings = []  # (bus, ratio, phase, star impedance)
        for w, (bus, zk) in enumerate(zip(buses, zw, strict=True), start=1):
            windv = r.get(0, f"WINDV{w}", 1.0 if cw != 2 else self.vn[bus], part=1 + w)
            nomv = r.get(1, f"NOMV{w}", 0.0, part=1 + w) or self.vn[bus]
            ang = r.get(2, f"ANG{w}", 0.0, part=1 + w)
            if r.get(cod_k, f"COD{w}", 0, int, part=1 + w) != 0:
                self.cod.append(f"Line_{self.n_branch}_{w}")
            t = self._winding_ratio(cw, windv, nomv, self.vn[bus])
            if not t > 0:
                raise file_error(self.path, line + 1 + w, f"{what}: winding {w} ratio must be positive, got {t}")
            windings.append((bus, t, ang, zk))
        # a winding whose star impedance is zero (to rounding of the T transform: Z12 + Z23 = Z31, as in ANDES's
        # wscc9_3wxfr.raw) puts the star point on its bus, if its ratio is 1 and its phase 0
        scale = max(abs(x) for x in z)
        zero = [w for w, (_, _, _, zk) in enumerate(windings) if abs(zk) <= 1e-12 * scale]
        out_winding = {2: 2, 3: 3, 4: 1}.get(st)
        origin = f"{self.fname} lines {line}-{line + 4} ({ibus}-{jbus}-{kbus} ckt '{ckt}')"
        if zero:
            w0 = zero[0]
            if len(zero) > 1 or windings[w0][1] != 1.0 or windings[w0][2] != 0.0 or out_winding == w0 + 1:
                why = "with a ratio, a phase, a second zero winding or out of service: it cannot be merged"
                raise file_error(self.path, line + 1, f"{what}: winding {w0 + 1}'s star impedance is zero, {why}")
            star = windings[w0][0]
            self.rep.assume(f"a three-winding transformer winding of zero star impedance puts the star point on its "
                            f"bus: {what}, winding {w0 + 1} (bus {star})")  # fmt: skip
        else:
            star = max(max(self.btype), max(self.star_ids, default=0)) + 1
            self.star_ids.append(star)
            vn = self.vn[buses[0]]
            self.bus_t.add(origin, id=star, name=f"STAR_{ibus}_{jbus}_{kbus}_{ckt}", vn_kv=vn,
                           area=self.area[buses[0]], v0_pu=vmstar if vmstar > 0 else 1.0, a0_rad=anstar)  # fmt: skip
            self.vn[star] = vn
        for w, (bus, t, ang, zk) in enumerate(windings, start=1):
            if w - 1 in zero:
                continue
            on = st != 0 and w != out_winding
            self.xf_t.add(origin, id=f"Line_{self.n_branch}_{w}", from_bus=bus, to_bus=star, r_pu=zk.real,
                          x_pu=zk.imag, tap=t, phase_deg=ang, in_service=1 if on else 0)  # fmt: skip
        self.n_three_winding += 1
        self.n_star_branches += 3 - len(zero)
        self.rep.assume(
            "three-winding transformers are their star equivalent: a star point bus (id above the file's buses) "
            "and one transformer branch Line_k_1..3 per winding, the magnetising admittance at the star point"
        )
        if (mag1 or mag2) and st != 0:
            self._shunt(origin, f"Line_{self.n_branch}_mag", star, *self._magnetising(cm, mag1, mag2, sb[0]))

    def switched_shunts(self, recs) -> None:
        for line, toks in recs:
            r = self.rec(line, toks, "switched shunt")
            has_id = len(toks) > 1 and toks[1] is not None and toks[1].quoted  # v34 (as v35) records carry an ID
            bus = self._bus(r, 0, "I")
            st = r.get(4 if has_id else 3, "STAT", 1, int)
            binit = r.get(11 if has_id else 9, "BINIT", 0.0)
            if bus is None or st == 0:
                self.rep.skip(
                    self.fname, line, "switched shunt", "on an isolated bus" if bus is None else "out of service"
                )
                continue
            self.n_sw += 1
            self.rep.assume("switched shunts are fixed at their initial susceptance BINIT (no switching)")
            self._shunt(f"{self.fname} line {line}", f"SwShunt_{bus}_{self.n_sw}", bus, 0.0, binit / self.sbase)
