"""Shared pieces of the case importers: the import report, table builders that remember where each row came
from, and the error for a malformed input file (a :class:`~wind_grid_envs.sim.case.CaseError` naming the file
and the line)."""

from __future__ import annotations

import decimal
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..case import SCHEMA, CaseError, parse_case


def file_error(path: Path | str, line: int | None, msg: str) -> CaseError:
    """A malformed-input error: ``FILE line N: msg``."""
    where = f"{path} line {line}" if line is not None else str(path)
    return CaseError(f"{where}: {msg}")


@dataclass
class ImportReport:
    """What an import read, skipped and assumed. ``skipped`` items are ``(file, line, what, reason)``."""

    read: list[str] = field(default_factory=list)
    skipped: list[tuple[str, int | None, str, str]] = field(default_factory=list)
    assumptions: list[str] = field(default_factory=list)
    id_maps: list[str] = field(default_factory=list)

    def skip(self, file: str, line: int | None, what: str, reason: str) -> None:
        self.skipped.append((file, line, what, reason))

    def assume(self, text: str) -> None:
        if text not in self.assumptions:
            self.assumptions.append(text)

    def skipped_lines(self) -> list[str]:
        return [f"{f} line {n}: {w}: {r}" if n is not None else f"{f}: {w}: {r}" for f, n, w, r in self.skipped]

    def format(self) -> str:
        """The report as text: read, skipped (with file and line) and assumed."""
        out = ["read:"] + [f"  {x}" for x in self.read]
        out += [f"skipped ({len(self.skipped)}):"] + [f"  {x}" for x in self.skipped_lines()]
        if not self.skipped:
            out[-1] = "skipped: nothing"
        out += ["assumptions:"] + [f"  - {x}" for x in self.assumptions]
        if self.id_maps:
            out += ["identifiers:"] + [f"  {x}" for x in self.id_maps]
        return "\n".join(out)


class TableBuilder:
    """One case table being built: its columns, units, source and rows, with the origin of every row (the file
    and line it came from, or the assumption that made it)."""

    def __init__(self, name: str, columns: list[str], units: dict[str, str], source: str, sources=None):
        unknown = [c for c in columns if c not in SCHEMA[name]]
        assert not unknown, (name, unknown)
        self.name, self.columns, self.units, self.source = name, list(columns), dict(units), source
        self.sources = dict(sources or {})
        self.rows: list[list] = []
        self.origins: list[str] = []

    def add(self, origin: str, **values) -> None:
        self.rows.append([values[c] for c in self.columns])
        self.origins.append(origin)

    def __len__(self) -> int:
        return len(self.rows)

    def raw(self) -> dict:
        d = {"source": self.source, "units": self.units, "columns": self.columns, "rows": self.rows}
        if self.sources:
            d["sources"] = self.sources
        return d


@dataclass
class Imported:
    """An imported case: ``raw`` (the mapping :func:`~wind_grid_envs.sim.case.parse_case` reads, as a TOML case
    file parses to), the row origins per table and the :class:`ImportReport`."""

    raw: dict
    origins: dict[str, list[str]]
    report: ImportReport
    path: Path

    def case(self):
        """The validated :class:`~wind_grid_envs.sim.case.Case`; a validation error names the input line."""
        try:
            return parse_case(self.raw, path=self.path)
        except CaseError as exc:
            msg = str(exc)
            m = re.search(r"table \[(\w+)\] row (\d+)", msg)
            if m and m.group(1) in self.origins and int(m.group(2)) < len(self.origins[m.group(1)]):
                msg += f" (that row is {self.origins[m.group(1)][int(m.group(2))]})"
            if self.report.skipped:
                msg += f"; the import skipped {len(self.report.skipped)} record(s): " + "; ".join(
                    self.report.skipped_lines()[:5]
                )
            raise CaseError(msg) from None


def assemble(header: dict, tables: list[TableBuilder], report: ImportReport, path: Path) -> Imported:
    """The raw case mapping from its header and the non-empty tables."""
    raw = {"case": header}
    origins = {}
    for tb in tables:
        if len(tb):
            raw[tb.name] = tb.raw()
            origins[tb.name] = tb.origins
    return Imported(raw, origins, report, path)


_PI = decimal.Decimal("3.14159265358979323846264338327950288419716939937510582097494459")


def deg_to_rad(text: str) -> float:
    """Radians of an angle written in degrees, correctly rounded from the decimal text (so that any double in
    radians can be written in degrees and read back bit for bit, which ``math.radians`` cannot do)."""
    with decimal.localcontext() as ctx:
        ctx.prec = 50
        return float(decimal.Decimal(text.strip()) * _PI / 180)


def rad_to_deg_text(rad: float) -> str:
    """The shortest decimal text in degrees that :func:`deg_to_rad` reads back as ``rad`` exactly."""
    with decimal.localcontext() as ctx:
        ctx.prec = 50
        d = decimal.Decimal(rad) * 180 / _PI
    for digits in range(1, 40):
        t = f"{d:.{digits}g}"
        if deg_to_rad(t) == rad:
            return t
    raise ValueError(f"cannot write {rad!r} rad in degrees")


def listed(items, most: int = 10) -> str:
    """``items`` as a short list for one report line: the first ``most``, then how many in all."""
    items = [str(x) for x in items]
    if len(items) <= most:
        return ", ".join(items)
    return ", ".join(items[:most]) + f" ... ({len(items)} in all)"


def finite(path, line, what: str, v: float) -> float:
    if not math.isfinite(v):
        raise file_error(path, line, f"{what} = {v!r} is not finite")
    return v
