"""Case import from MATPOWER (``.m``) and PSS/E (``.raw`` + ``.dyr``) files.

Each importer turns its files into the mapping a TOML case file parses to (the input of
:func:`~wind_grid_envs.sim.case.parse_case`), every table with its units and source and every row with its
origin (file and line, or the assumption that made it), plus an :class:`ImportReport`: what was read, what was
skipped (with file, line and reason) and what was assumed. :func:`~wind_grid_envs.sim.case.load_case` (and so
``build_system``) reads these files directly; ``wind-grid-sim import`` writes them as a TOML case file
(:func:`write_toml`).

* :mod:`.matpower`: MATPOWER case format version 2, with default dynamics (:mod:`.defaults`);
* :mod:`.psse`: PSS/E RAW revisions 32 to 35; :mod:`.dyr`: its DYR dynamics (GENROU, GENCLS, IEEEX1, EXDC2,
  TGOV1, IEEEST).
"""

from __future__ import annotations

from pathlib import Path

from .common import Imported, ImportReport
from .matpower import read_matpower
from .psse import read_raw
from .toml_writer import to_toml, write_toml

#: file suffixes :func:`import_case` reads (lower case)
SUFFIXES = (".m", ".raw")


def companion_dyr(raw: Path) -> Path | None:
    """The DYR file next to a RAW file (same stem, suffix ``.dyr`` in any case), if there is one."""
    for suf in (".dyr", ".DYR", ".Dyr"):
        p = raw.with_suffix(suf)
        if p.exists():
            return p
    return None


def import_case(path: str | Path, dyr: str | Path | None = None, dynamics: str = "gencls", **kw) -> Imported:
    """Import a MATPOWER ``.m`` or PSS/E ``.raw`` file; for a RAW file, ``dyr`` defaults to the DYR file of
    the same stem next to it (:func:`companion_dyr`). ``dynamics``: the default machine model for generators
    without dynamic data, ``"gencls"`` or ``"genrou"`` (:mod:`.defaults`)."""
    from ..case import CaseError

    p = Path(path)
    suf = p.suffix.lower()
    if suf == ".m":
        if dyr is not None:
            raise CaseError(f"{p}: a DYR file goes with a PSS/E RAW file, not a MATPOWER case")
        return read_matpower(p, dynamics=dynamics, **kw)
    if suf == ".raw":
        if not p.exists():
            raise CaseError(f"{p}: no such file")
        return read_raw(p, dyr if dyr is not None else companion_dyr(p), dynamics=dynamics, **kw)
    raise CaseError(f"{p}: cannot import a {suf or 'suffix-less'} file (MATPOWER .m or PSS/E .raw)")


__all__ = [
    "ImportReport",
    "Imported",
    "SUFFIXES",
    "companion_dyr",
    "import_case",
    "read_matpower",
    "read_raw",
    "to_toml",
    "write_toml",
]
