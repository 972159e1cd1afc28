"""Case files: loading and validation of the TOML data files in ``wind_grid_envs/cases``.

A case file is a set of tables. Each table declares its ``columns``, its ``rows``, a ``source`` (where the numbers
come from) and ``units`` for every numeric column, so every value in the file carries a unit and a source. Per-column
sources may be given in ``sources``. Parameters of machines and controls are on the machine's own base (as in
PSS/E and ANDES input data); :mod:`wind_grid_envs.sim.system` converts them to the system base.

Every problem is reported as :class:`CaseError` naming the case, table, row and column.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .models.family import REF_BRANCH, REF_BUS, REF_GENERATOR, REF_MACHINE
from .models.registry import DEVICE_TABLES, FAMILIES, ONE_PER_MACHINE
from .models.registry import PARAM_SETS as _FAMILY_PARAM_SETS
from .models.schema import FLOAT, INT, REQUIRED, STR, CaseError

CASES_DIR = Path(__file__).resolve().parent.parent / "cases"


# column spec: (type, default or REQUIRED, check) (models/schema.py); a device family declares its own tables

SCHEMA: dict[str, dict[str, tuple]] = {
    "bus": {
        "id": (INT, REQUIRED, "any"),
        "name": (STR, REQUIRED, "any"),
        "vn_kv": (FLOAT, REQUIRED, "pos"),
        "area": (INT, 1, "any"),
        "v0_pu": (FLOAT, 1.0, "pos"),
        "a0_rad": (FLOAT, 0.0, "any"),
    },
    "line": {
        "id": (STR, REQUIRED, "any"),
        "from_bus": (INT, REQUIRED, "any"),
        "to_bus": (INT, REQUIRED, "any"),
        # series compensation (a capacitor: x < 0) and network equivalents (r < 0, b < 0) are real data;
        # only a zero impedance is refused (_check_refs)
        "r_pu": (FLOAT, REQUIRED, "any"),
        "x_pu": (FLOAT, REQUIRED, "any"),
        "b_pu": (FLOAT, 0.0, "any"),
        "tap": (FLOAT, 1.0, "pos"),
        "phase_deg": (FLOAT, 0.0, "any"),
        "in_service": (INT, 1, "bool"),
    },
    "transformer": {
        "id": (STR, REQUIRED, "any"),
        "from_bus": (INT, REQUIRED, "any"),
        "to_bus": (INT, REQUIRED, "any"),
        "r_pu": (FLOAT, REQUIRED, "any"),  # a three-winding star's winding may be negative
        "x_pu": (FLOAT, REQUIRED, "any"),
        "tap": (FLOAT, 1.0, "pos"),
        "phase_deg": (FLOAT, 0.0, "any"),
        "in_service": (INT, 1, "bool"),
    },
    "shunt": {
        "id": (STR, REQUIRED, "any"),
        "bus": (INT, REQUIRED, "any"),
        "g_pu": (FLOAT, 0.0, "any"),
        "b_pu": (FLOAT, 0.0, "any"),
    },
    "load": {
        "id": (STR, REQUIRED, "any"),
        "bus": (INT, REQUIRED, "any"),
        "p_pu": (FLOAT, REQUIRED, "any"),
        "q_pu": (FLOAT, REQUIRED, "any"),
        "p_z": (FLOAT, 1.0, "frac"),
        "p_i": (FLOAT, 0.0, "frac"),
        "p_p": (FLOAT, 0.0, "frac"),
        "q_z": (FLOAT, 1.0, "frac"),
        "q_i": (FLOAT, 0.0, "frac"),
        "q_p": (FLOAT, 0.0, "frac"),
    },
    "generator": {
        "id": (INT, REQUIRED, "any"),
        "bus": (INT, REQUIRED, "any"),
        "kind": (STR, REQUIRED, "any"),
        "p_pu": (FLOAT, REQUIRED, "any"),
        "v_pu": (FLOAT, REQUIRED, "pos"),
        "angle_rad": (FLOAT, 0.0, "any"),
        "q_pu": (FLOAT, 0.0, "any"),  # kind "pq" only: its reactive injection
        # several voltage-controlling generators on one bus share its reactive power in proportion to q_share
        "q_share": (FLOAT, 1.0, "pos"),
    },
}
# every device family's tables (models/registry.py): machines, their controls, converters, PODs, WECC plants, ...
SCHEMA |= {name: dict(spec.schema) for name, (_fam, spec) in DEVICE_TABLES.items()}

SCHEMA["event"] = {
    "id": (STR, REQUIRED, "any"),
    "kind": (STR, REQUIRED, "any"),
    "bus": (INT, 0, "any"),
    "line": (STR, "", "any"),
    "t_s": (FLOAT, REQUIRED, "nonneg"),
    "t_off_s": (FLOAT, math.inf, "inf_ok"),
    "r": (FLOAT, 0.0, "nonneg"),
    "x": (FLOAT, 0.0, "nonneg"),
    "unit": (STR, "pu", "any"),
}

# named parameter sets: [dfig_types.NAME] / [statcom_types.NAME] with ``values``, ``units`` and ``source``
PARAM_SETS: dict[str, dict[str, str]] = dict(_FAMILY_PARAM_SETS)


@dataclass
class ParamSet:
    """A named parameter set: ``values`` (float), each with a unit and a source."""

    name: str
    values: dict[str, float]
    units: dict[str, str]
    source: str
    sources: dict[str, str] = field(default_factory=dict)

    def __getitem__(self, key: str) -> float:
        return self.values[key]


def _parse_param_set(case: str, kind: str, name: str, raw) -> ParamSet:
    where = f"[{kind}.{name}]"
    if not isinstance(raw, dict):
        raise _err(case, f"{where} is not a table")
    for key in ("values", "units", "source"):
        if key not in raw:
            raise _err(case, f"{where} lacks {key!r}")
    spec = PARAM_SETS[kind]
    vals = raw["values"]
    unknown = sorted(set(vals) - set(spec))
    if unknown:
        raise _err(case, f"{where}: unknown parameter(s) {unknown}")
    missing = sorted(set(spec) - set(vals))
    if missing:
        raise _err(case, f"{where}: missing parameter(s) {missing}")
    out = {}
    for key, check in spec.items():
        v = vals[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise _err(case, f"{where} parameter {key!r}: expected a finite number, got {v!r}")
        if check == "pos" and not v > 0:
            raise _err(case, f"{where} parameter {key!r}: must be > 0, got {v!r}")
        if check == "nonneg" and v < 0:
            raise _err(case, f"{where} parameter {key!r}: must be >= 0, got {v!r}")
        if key not in raw["units"]:
            raise _err(case, f"{where} parameter {key!r} has no unit in 'units'")
        out[key] = float(v)
    return ParamSet(name, out, dict(raw["units"]), str(raw["source"]), dict(raw.get("sources", {})))


#: Tables every case needs.
MANDATORY_TABLES = ("bus", "generator")


@dataclass
class Table:
    """One validated table: columns as numpy arrays (float64, int64 or object for strings)."""

    name: str
    columns: dict[str, np.ndarray]
    units: dict[str, str]
    source: str
    sources: dict[str, str] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.columns["id"])

    def __getitem__(self, col: str) -> np.ndarray:
        return self.columns[col]

    def row(self, i: int) -> dict:
        return {k: v[i] for k, v in self.columns.items()}

    def index_of(self, ident) -> int:
        hits = np.nonzero(self.columns["id"] == ident)[0]
        if len(hits) == 0:
            raise KeyError(ident)
        return int(hits[0])


@dataclass
class Case:
    """A validated case: its header and tables. ``tables`` holds only the tables present in the file."""

    name: str
    title: str
    base_mva: float
    freq_hz: float
    source: str
    notes: str
    tables: dict[str, Table]
    variant: str | None = None
    path: Path | None = None
    header: dict = field(default_factory=dict)
    param_sets: dict = field(default_factory=dict)  # kind -> name -> ParamSet

    def has(self, table: str) -> bool:
        return table in self.tables and len(self.tables[table]) > 0

    def __getitem__(self, table: str) -> Table:
        return self.tables[table]


def available_cases() -> list[str]:
    """Names of the case files shipped with the package."""
    return sorted(p.stem for p in CASES_DIR.glob("*.toml") if not p.name.startswith("_"))


def _err(case: str, msg: str) -> CaseError:
    return CaseError(f"case {case!r}: {msg}")


def _coerce(case: str, table: str, col: str, typ: str, check: str, value, row: int):
    where = f"table [{table}] row {row} column {col!r}"
    if typ == STR:
        if not isinstance(value, str):
            raise _err(case, f"{where}: expected a string, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _err(case, f"{where}: expected a number, got {value!r}")
    if typ == INT:
        if isinstance(value, float) and not value.is_integer():
            raise _err(case, f"{where}: expected an integer, got {value!r}")
        value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value) and not (check == "inf_ok" and value == math.inf):
            raise _err(case, f"{where}: value {value!r} is not finite")
    if check == "pos" and not value > 0:
        raise _err(case, f"{where}: must be > 0, got {value!r}")
    if check == "nonneg" and value < 0:
        raise _err(case, f"{where}: must be >= 0, got {value!r}")
    if check == "frac" and not 0.0 <= value <= 1.0:
        raise _err(case, f"{where}: must be a fraction in [0, 1], got {value!r}")
    if check == "bool" and value not in (0, 1):
        raise _err(case, f"{where}: must be 0 or 1, got {value!r}")
    return value


def _repeated(ids) -> list:
    """The ids that occur more than once, sorted (as text)."""
    ids = list(ids)
    return sorted({x for x in ids if ids.count(x) > 1}, key=str)


def _parse_table(case: str, name: str, raw: dict) -> Table:
    if name not in SCHEMA:
        raise _err(case, f"unknown table [{name}]; known tables: {', '.join(sorted(SCHEMA))}")
    spec = SCHEMA[name]
    for key in ("columns", "rows", "source", "units"):
        if key not in raw:
            raise _err(case, f"table [{name}] lacks {key!r}")
    cols = raw["columns"]
    if not isinstance(cols, list) or not all(isinstance(c, str) for c in cols):
        raise _err(case, f"table [{name}]: 'columns' must be a list of names")
    unknown = [c for c in cols if c not in spec]
    if unknown:
        raise _err(case, f"table [{name}]: unknown column(s) {unknown}; allowed: {list(spec)}")
    if len(set(cols)) != len(cols):
        raise _err(case, f"table [{name}]: duplicate column names")
    missing = [c for c, (_, d, _) in spec.items() if d is REQUIRED and c not in cols]
    if missing:
        raise _err(case, f"table [{name}]: missing required column(s) {missing}")
    units = raw["units"]
    if not isinstance(units, dict):
        raise _err(case, f"table [{name}]: 'units' must be a table")
    for c in cols:
        if spec[c][0] == FLOAT and c not in units:
            raise _err(case, f"table [{name}]: column {c!r} has no unit in 'units'")
    if not isinstance(raw["source"], str) or not raw["source"].strip():
        raise _err(case, f"table [{name}]: 'source' must be a non-empty string")
    rows = raw["rows"]
    if not isinstance(rows, list):
        raise _err(case, f"table [{name}]: 'rows' must be a list")
    data: dict[str, list] = {c: [] for c in spec}
    for i, r in enumerate(rows):
        if not isinstance(r, list) or len(r) != len(cols):
            raise _err(case, f"table [{name}] row {i}: expected {len(cols)} values {cols}, got {r!r}")
        given = dict(zip(cols, r, strict=True))
        for c, (typ, default, check) in spec.items():
            v = given.get(c, default)
            data[c].append(_coerce(case, name, c, typ, check, v, i))
    arrays = {}
    for c, (typ, _, _) in spec.items():
        dtype = {FLOAT: np.float64, INT: np.int64, STR: object}[typ]
        arrays[c] = np.array(data[c], dtype=dtype)
    dup = _repeated(arrays["id"])
    if dup:
        raise _err(case, f"table [{name}]: duplicate id(s) {dup}")
    return Table(name, arrays, dict(units), raw["source"], dict(raw.get("sources", {})))


#: what each kind of reference names, for the messages
_REF_WORDS = {REF_BUS: "a bus", REF_GENERATOR: "a generator id", REF_MACHINE: "a genrou/gencls id",
              REF_BRANCH: "a [line]/[transformer] id"}  # fmt: skip


def _check_refs(case: Case) -> None:
    """The network's own checks, then every device table's references (its declared ``refs``), the "one device
    per machine" rules and each family's own checks (models/registry.py)."""
    n = case.name
    bus_ids = set(case["bus"]["id"].tolist())

    def need_bus(table, col):
        if case.has(table):
            for i, b in enumerate(case[table][col]):
                if int(b) not in bus_ids:
                    raise _err(n, f"table [{table}] row {i} ({case[table]['id'][i]}): {col} {b} is not a bus")

    for t in ("line", "transformer"):
        need_bus(t, "from_bus")
        need_bus(t, "to_bus")
        if case.has(t):
            tb = case[t]
            for i in range(len(tb)):
                if tb["from_bus"][i] == tb["to_bus"][i]:
                    raise _err(n, f"table [{t}] row {i} ({tb['id'][i]}): from_bus equals to_bus")
                if tb["r_pu"][i] == 0.0 and tb["x_pu"][i] == 0.0:
                    raise _err(n, f"table [{t}] row {i} ({tb['id'][i]}): zero impedance (r_pu = x_pu = 0), a "
                                  "jumper: merge its two buses, or give it its small reactance")  # fmt: skip
    for t in ("shunt", "load", "generator"):
        need_bus(t, "bus")
    gen = case["generator"]
    for i, k in enumerate(gen["kind"]):
        if k not in ("slack", "pv", "pq"):
            raise _err(n, f"table [generator] row {i}: kind must be 'slack', 'pv' or 'pq', got {k!r}")
    if list(gen["kind"]).count("slack") != 1:
        raise _err(n, "table [generator]: exactly one generator must have kind 'slack'")
    _check_shared_buses(n, gen)
    if case.has("load"):
        ld = case["load"]
        for i in range(len(ld)):
            for part in ("p", "q"):
                s = ld[f"{part}_z"][i] + ld[f"{part}_i"][i] + ld[f"{part}_p"][i]
                if abs(s - 1.0) > 1e-9:
                    raise _err(n, f"table [load] row {i} ({ld['id'][i]}): {part}_z+{part}_i+{part}_p = {s}, not 1")
    ids = {REF_BUS: bus_ids, REF_GENERATOR: set(gen["id"].tolist()), REF_MACHINE: set(), REF_BRANCH: set()}
    for t in ("genrou", "gencls"):
        if case.has(t):
            ids[REF_MACHINE] |= set(case[t]["id"].tolist())
    for t in ("line", "transformer"):
        if case.has(t):
            ids[REF_BRANCH] |= {str(x) for x in case[t]["id"]}
    for t, (_fam, spec) in DEVICE_TABLES.items():
        if not case.has(t):
            continue
        for col, kind in spec.refs.items():
            optional = kind.endswith("?")
            kind = kind.rstrip("?")
            for i, v in enumerate(case[t][col]):
                if optional and v == 0:
                    continue
                if kind in ids:
                    key = str(v) if kind == REF_BRANCH else int(v)
                    if key not in ids[kind]:
                        shown = repr(key) if kind == REF_BRANCH else key
                        raise _err(n, f"table [{t}] row {i} ({case[t]['id'][i]}): {col} {shown} is not "
                                      f"{_REF_WORDS[kind]}")  # fmt: skip
                elif v not in case.param_sets.get(kind, {}):
                    raise _err(n, f"table [{t}] row {i}: {col} {v!r} is not defined in [{kind}]")
    for group, tables in ONE_PER_MACHINE.items():
        seen: dict[int, str] = {}
        for t in tables:
            if case.has(t):
                for m in case[t]["machine"].tolist():
                    if int(m) in seen:
                        where = f"table [{t}]" if seen[int(m)] == t else f"tables [{seen[int(m)]}] and [{t}]"
                        raise _err(n, f"{where}: machine {m} has more than one {group}")
                    seen[int(m)] = t
    for fam in FAMILIES:
        if fam.check is not None:
            fam.check(case)
    _check_connected(case)


def _check_shared_buses(n: str, gen: Table) -> None:
    """Several generators may share a bus (each with its own machine): the voltage-controlling ones (slack, pv) of
    one bus must hold the same set-point v_pu."""
    first: dict[int, int] = {}
    for i in range(len(gen)):
        if gen["kind"][i] == "pq":
            continue
        b = int(gen["bus"][i])
        if b not in first:
            first[b] = i
        elif gen["v_pu"][i] != gen["v_pu"][first[b]]:
            j = first[b]
            raise _err(n, f"table [generator] rows {j} and {i} (generators {gen['id'][j]} and {gen['id'][i]}): "
                          f"both control bus {b}'s voltage, to different set-points v_pu {gen['v_pu'][j]} and "
                          f"{gen['v_pu'][i]}")  # fmt: skip


def _check_connected(case: Case) -> None:
    ids = case["bus"]["id"].tolist()
    pos = {b: i for i, b in enumerate(ids)}
    parent = list(range(len(ids)))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for t in ("line", "transformer"):
        if case.has(t):
            tb = case[t]
            for i in range(len(tb)):
                if tb["in_service"][i]:
                    parent[find(pos[int(tb["from_bus"][i])])] = find(pos[int(tb["to_bus"][i])])
    slack_bus = int(case["generator"]["bus"][list(case["generator"]["kind"]).index("slack")])
    root = find(pos[slack_bus])
    island = [ids[i] for i in range(len(ids)) if find(i) != root]
    if island:
        raise _err(case.name, f"bus(es) {island} are not connected to the slack bus {slack_bus}")


def load_case(name_or_path: str | Path, variant: str | None = None) -> Case:
    """Load and validate a case by name (a file in ``wind_grid_envs/cases``) or by path.

    :param name_or_path: case name such as ``"kundur_andes"``, or a path to a ``.toml`` file, a MATPOWER ``.m``
        case or a PSS/E ``.raw`` file (with the ``.dyr`` file of the same stem next to it, if there is one),
        imported by :mod:`wind_grid_envs.sim.importers` with its default dynamics for machines without data.
    :param variant: optional variant declared in the file's ``[variants]`` table (e.g. ``"manual_excitation"``):
        ``extends`` names a variant applied first, ``remove`` lists tables to drop, ``add`` holds tables to add
        (each in the form of a top-level table, e.g. ``[variants.pod.add.pod_leadlag]``), ``append`` rows to add to
        an existing table (with its columns), ``set`` items ``[table, id, column, value]`` change single values;
        applied in that order. Any other key is refused.
    :raises CaseError: on any malformed, missing or inconsistent item, naming it (an imported file: its line).
    """
    p = Path(name_or_path)
    if p.suffix.lower() in (".m", ".raw"):
        from .importers import import_case

        if variant is not None:
            raise CaseError(f"case file {p}: variants are a TOML case feature; an imported case has none")
        return import_case(p).case()
    if p.suffix != ".toml":
        p = CASES_DIR / f"{name_or_path}.toml"
        if not p.exists():
            raise CaseError(f"unknown case {str(name_or_path)!r}; available: {', '.join(available_cases())}")
    raw = _read_toml(p)
    for inc in raw.get("case", {}).get("include", []):
        part = _read_toml(p.parent / inc)
        for key, val in part.items():
            if key not in PARAM_SETS:
                raise CaseError(f"case file {p}: include {inc!r} may only hold parameter sets, not [{key}]")
            raw.setdefault(key, {}).update(val)
    return parse_case(raw, variant=variant, path=p)


def _read_toml(p: Path) -> dict:
    try:
        return tomllib.loads(p.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise CaseError(f"case file {p}: cannot be read as TOML: {exc}") from exc


def parse_case(raw: dict, variant: str | None = None, path: Path | None = None) -> Case:
    """Validate an already-parsed case mapping (see :func:`load_case`)."""
    head = raw.get("case")
    if not isinstance(head, dict):
        raise CaseError("case file lacks its [case] header table")
    name = head.get("name")
    if not isinstance(name, str):
        raise CaseError("[case] lacks a string 'name'")
    for key in ("base_mva", "freq_hz"):
        v = head.get(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 or not math.isfinite(v):
            raise _err(name, f"[case] {key} must be a positive number, got {v!r}")
    if not isinstance(head.get("source"), str):
        raise _err(name, "[case] lacks a string 'source'")
    tables = {}
    param_sets: dict[str, dict[str, ParamSet]] = {}
    for key, val in raw.items():
        if key in ("case", "variants"):
            continue
        if key in PARAM_SETS:
            if not isinstance(val, dict):
                raise _err(name, f"[{key}] must hold named parameter sets")
            param_sets[key] = {n: _parse_param_set(name, key, n, v) for n, v in val.items()}
            continue
        if not isinstance(val, dict):
            raise _err(name, f"top-level item {key!r} is not a table")
        tables[key] = _parse_table(name, key, val)
    for t in MANDATORY_TABLES:
        if t not in tables or len(tables[t]) == 0:
            raise _err(name, f"the case has no [{t}] rows")
    if variant is not None:
        _apply_variant(raw, name, tables, variant, (), {})
    case = Case(
        name=name,
        title=str(head.get("title", name)),
        base_mva=float(head["base_mva"]),
        freq_hz=float(head["freq_hz"]),
        source=head["source"],
        notes=str(head.get("notes", "")),
        tables=tables,
        variant=variant,
        path=path,
        header=dict(head),
        param_sets=param_sets,
    )
    _check_refs(case)
    return case


#: the keys a variant may have (README "Bringing your own system")
VARIANT_KEYS = frozenset({"description", "extends", "remove", "add", "append", "set"})


def _apply_variant(raw: dict, name: str, tables: dict, variant: str, chain: tuple, raw_now: dict) -> None:
    """Apply variant ``variant`` of case ``name`` to its parsed ``tables`` in place: first the variant it
    ``extends`` (if any, recursively), then its ``remove``, ``add``, ``append`` and ``set`` items. ``raw_now``:
    the raw form of the tables the variants applied so far have added (rows appended to one must have its
    columns)."""
    variants = raw.get("variants", {})
    if variant not in variants:
        raise _err(name, f"unknown variant {variant!r}; available: {sorted(variants)}")
    if variant in chain:
        raise _err(name, f"variant {variant!r} extends itself (through {' -> '.join(chain)})")
    if not isinstance(variants[variant], dict):
        raise _err(name, f"variant {variant!r} is not a table")
    unknown = sorted(set(variants[variant]) - VARIANT_KEYS)
    if unknown:
        raise _err(name, f"variant {variant!r}: unknown key(s) {unknown}; allowed: {sorted(VARIANT_KEYS)}")
    removed = variants[variant].get("remove", [])
    if not (isinstance(removed, list) and all(isinstance(t, str) for t in removed)):
        raise _err(name, f"variant {variant!r}: 'remove' must be a list of table names, got {removed!r}")
    parent = variants[variant].get("extends")
    if parent is not None:
        if not isinstance(parent, str):
            raise _err(name, f"variant {variant!r}: 'extends' must name a variant, got {parent!r}")
        _apply_variant(raw, name, tables, parent, (*chain, variant), raw_now)
    for t in removed:
        tables.pop(t, None)
        raw_now.pop(t, None)
    added = variants[variant].get("add", {})
    if not isinstance(added, dict):
        raise _err(name, f"variant {variant!r}: 'add' must hold tables, got {added!r}")
    for t, val in added.items():
        if t in tables:
            raise _err(name, f"variant {variant!r}: adds table [{t}], which the case already has")
        if not isinstance(val, dict):
            raise _err(name, f"variant {variant!r}: added item {t!r} is not a table")
        tables[t] = _parse_table(name, t, val)
        raw_now[t] = val
    appended = variants[variant].get("append", {})
    if not isinstance(appended, dict):
        raise _err(name, f"variant {variant!r}: 'append' must hold tables, got {appended!r}")
    for t, val in appended.items():
        if t not in tables:
            raise _err(name, f"variant {variant!r}: appends rows to table [{t}], which the case does not have")
        base = raw_now.get(t, raw.get(t, {}))
        if not isinstance(val, dict) or val.get("columns", base.get("columns")) != base.get("columns"):
            raise _err(name, f"variant {variant!r}: rows appended to [{t}] must have its columns "
                             f"{base.get('columns')}")  # fmt: skip
        # the appended rows are parsed on their own and joined to the table as it stands, so the values an
        # extended variant has set in it stay
        now = tables[t]
        extra = _parse_table(name, t, {**base, "rows": list(val.get("rows", [])), "sources": {}})
        dup = _repeated(np.concatenate([now.columns["id"], extra.columns["id"]]))
        if dup:
            raise _err(name, f"variant {variant!r}: rows appended to [{t}] repeat id(s) {dup}")
        source = now.source + (f"; appended rows: {val['source']}" if "source" in val else "")
        tables[t] = Table(t, {c: np.concatenate([now.columns[c], extra.columns[c]]) for c in now.columns},
                          now.units, source, now.sources | dict(val.get("sources", {})))  # fmt: skip
    for item in variants[variant].get("set", []):
        if not (isinstance(item, list) and len(item) == 4):
            raise _err(name, f"variant {variant!r}: 'set' items are [table, id, column, value], got {item!r}")
        t, ident, col, value = item
        if t not in tables or col not in tables[t].columns:
            raise _err(name, f"variant {variant!r}: no column {col!r} in table [{t}]")
        try:
            i = tables[t].index_of(ident)
        except KeyError:
            raise _err(name, f"variant {variant!r}: no row {ident!r} in table [{t}]") from None
        typ, _, check = SCHEMA[t][col]
        tables[t].columns[col][i] = _coerce(name, t, col, typ, check, value, i)
