"""Write a case mapping (as :func:`~wind_grid_envs.sim.case.parse_case` reads it) as a TOML case file, each row
followed by its origin as a comment, the import report at the top."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

from .common import Imported


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} to TOML")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def to_toml(imp: Imported) -> str:
    """The TOML text of an imported case."""
    out = [f"# {line}" if line else "#" for line in imp.report.format().splitlines()]
    out = ["# Case imported by wind_grid_envs.sim.importers (wind-grid-sim import). Import report:"] + out + [""]
    out.append("[case]")
    for k, v in imp.raw["case"].items():
        out.append(f"{_key(k)} = {_value(v)}")
    for name, tb in imp.raw.items():
        if name == "case":
            continue
        out += ["", f"[{_key(name)}]"]
        for key in ("source", "sources", "units", "columns"):
            if key in tb:
                out.append(f"{key} = {_value(tb[key])}")
        out.append("rows = [")
        origins = imp.origins.get(name, [])
        for i, row in enumerate(tb["rows"]):
            note = f"  # {origins[i]}" if i < len(origins) else ""
            out.append(f"  {_value(row)},{note}")
        out.append("]")
    return "\n".join(out) + "\n"


def write_toml(imp: Imported, out: str | Path) -> Path:
    """Write :func:`to_toml` to ``out`` atomically: a temporary file beside it, read back as a case, then renamed
    over ``out`` (a failure leaves ``out`` as it was and no temporary file). Returns the path."""
    from ..case import load_case

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.tmp{os.getpid()}.toml")
    try:
        tmp.write_text(to_toml(imp))
        load_case(tmp)  # the written file reads back
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    return out
