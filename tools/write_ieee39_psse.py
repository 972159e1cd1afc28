"""Write the IEEE 39-bus case (wind_grid_envs/cases/ieee39.toml) as PSS/E RAW v33 + DYR files:
tests/data/ieee39.raw and tests/data/ieee39.dyr, the round-trip data of tests/test_importers.py.

Every number is written so that the importer's conversion (MW / SBASE, degrees -> radians, M = 2H) gives back
the TOML value bit for bit: a value is written as the shortest decimal that converts exactly (the nearest
double is searched if the plain product does not). Line_1..Line_34 are non-transformer branch records,
Line_35..Line_46 two-winding transformer records (CW = CZ = CM = 1, WINDV1 = the TOML tap, WINDV2 = 1). The
GENROU ZSORCE is (ra, x''d) on MBASE = Sn. TGOV1N is written as TGOV1 (the same dynamics from a steady state),
IEEEST MODE 3 as ICS 3. BusFreq (a frequency measurement) has no PSS/E DYR model here and is not carried.

Usage: python tools/write_ieee39_psse.py [OUT_DIR]   (default tests/data)
"""

from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from wind_grid_envs.sim.importers.common import rad_to_deg_text  # noqa: E402
from wind_grid_envs.sim.importers.dyr import PARAMS  # noqa: E402  (the order the importer reads)

SBASE = 100.0


def exact(target: float, forward, guess: float) -> float:
    """A double x near ``guess`` with ``forward(x) == target`` (bit-identical after the importer's conversion),
    else the one that comes closest."""
    lo = hi = guess
    best = guess
    for _ in range(200):
        for x in (lo, hi):
            if forward(x) == target:
                return x
            if abs(forward(x) - target) < abs(forward(best) - target):
                best = x
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
    return best


def mw(pu: float) -> float:
    return exact(pu, lambda x: x / SBASE, pu * SBASE)


def deg(rad: float) -> str:
    return rad_to_deg_text(rad)  # the importer reads degrees correctly rounded to radians


def f(x: float) -> str:
    return repr(float(x))


def rows(raw: dict, table: str) -> list[dict]:
    t = raw[table]
    return [dict(zip(t["columns"], r, strict=True)) for r in t["rows"]]


def main(out_dir: Path) -> None:
    raw = tomllib.loads((ROOT / "wind_grid_envs" / "cases" / "ieee39.toml").read_text())
    assert raw["case"]["base_mva"] == SBASE
    buses = rows(raw, "bus")
    vn = {b["id"]: b["vn_kv"] for b in buses}
    gens = rows(raw, "generator")
    kind = {g["bus"]: g["kind"] for g in gens}
    slack = next(g for g in gens if g["kind"] == "slack")
    bus39 = next(b for b in buses if b["id"] == slack["bus"])
    assert bus39["a0_rad"] == slack["angle_rad"], "the slack angle is its bus VA"
    machines = {m["gen"]: m for m in rows(raw, "genrou")}
    gen_of = {g["id"]: g for g in gens}

    out = [
        f"0, {f(SBASE)}, 33, 0, 0, {f(raw['case']['freq_hz'])}     / PSS(R)E-33 RAW written by "
        "tools/write_ieee39_psse.py",
        "IEEE 39-bus New England system (ANDES 2.0 ieee39_full), from wind_grid_envs/cases/ieee39.toml",
        "Athay, Podmore, Virmani, IEEE Trans. PAS-98 (1979) 573-584",
    ]
    for b in buses:
        ide = {"slack": 3, "pv": 2}.get(kind.get(b["id"]), 1)
        out.append(
            f"{b['id']}, '{b['name']:<12}', {f(b['vn_kv'])}, {ide}, {b['area']}, 1, 1, {f(b['v0_pu'])}, "
            f"{deg(b['a0_rad'])}, 1.1, 0.9, 1.1, 0.9"
        )
    out.append("0 / END OF BUS DATA, BEGIN LOAD DATA")
    for ld in rows(raw, "load"):
        assert ld["p_z"] == ld["q_z"] == 1.0
        out.append(f"{ld['bus']}, '1', 1, 1, 1, {f(mw(ld['p_pu']))}, {f(mw(ld['q_pu']))}, 0.0, 0.0, 0.0, 0.0, 1, 1, 0")
    out.append("0 / END OF LOAD DATA, BEGIN FIXED SHUNT DATA")
    for sh in rows(raw, "shunt"):
        out.append(f"{sh['bus']}, '1', 1, {f(mw(sh['g_pu']))}, {f(mw(sh['b_pu']))}")
    out.append("0 / END OF FIXED SHUNT DATA, BEGIN GENERATOR DATA")
    for g in gens:
        m = machines[g["id"]]
        assert m["vn_kv"] == vn[g["bus"]] and m["xd2"] == m["xq2"]
        out.append(
            f"{g['bus']}, '1', {f(mw(g['p_pu']))}, 0.0, 9999.0, -9999.0, {f(g['v_pu'])}, 0, "
            f"{f(m['sn_mva'])}, {f(m['ra'])}, {f(m['xd2'])}, 0.0, 0.0, 1.0, 1, 100.0, 9999.0, -9999.0, "
            "1, 1.0, 0, 1.0, 0, 1.0, 0, 1.0, 0, 1.0"
        )
    out.append("0 / END OF GENERATOR DATA, BEGIN BRANCH DATA")
    lines = rows(raw, "line")
    is_xf = [ln["tap"] != 1.0 or ln["phase_deg"] != 0.0 or vn[ln["from_bus"]] != vn[ln["to_bus"]] for ln in lines]
    k = is_xf.index(True)
    assert all(is_xf[k:]) and not any(is_xf[:k]), "transformers after the lines keep the Line_k numbering"
    for ln in lines[:k]:
        out.append(
            f"{ln['from_bus']}, {ln['to_bus']}, '1', {f(ln['r_pu'])}, {f(ln['x_pu'])}, {f(ln['b_pu'])}, "
            "0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1, 1, 0.0, 1, 1.0"
        )
    out.append("0 / END OF BRANCH DATA, BEGIN TRANSFORMER DATA")
    for ln in lines[k:]:
        assert ln["b_pu"] == 0.0
        out += [
            f"{ln['from_bus']}, {ln['to_bus']}, 0, '1', 1, 1, 1, 0.0, 0.0, 2, '{ln['id']:<12}', 1, 1, 1.0, 0, 1.0, "
            "0, 1.0, 0, 1.0, '            '",
            f"{f(ln['r_pu'])}, {f(ln['x_pu'])}, {f(SBASE)}",
            f"{f(ln['tap'])}, 0.0, {f(ln['phase_deg'])}, 0.0, 0.0, 0.0, 0, 0, 1.1, 0.9, 1.1, 0.9, 33, 0, 0.0, 0.0, 0.0",
            "1.0, 0.0",
        ]
    out.append("0 / END OF TRANSFORMER DATA, BEGIN AREA DATA")
    for a in sorted({b["area"] for b in buses}):
        out.append(f"{a}, 0, 0.0, 10.0, 'AREA{a}'")
    for done, nxt in (
        ("AREA", "TWO-TERMINAL DC"),
        ("TWO-TERMINAL DC", "VSC DC LINE"),
        ("VSC DC LINE", "IMPEDANCE CORRECTION"),
        ("IMPEDANCE CORRECTION", "MULTI-TERMINAL DC"),
        ("MULTI-TERMINAL DC", "MULTI-SECTION LINE"),
        ("MULTI-SECTION LINE", "ZONE"),
        ("ZONE", "INTER-AREA TRANSFER"),
        ("INTER-AREA TRANSFER", "OWNER"),
        ("OWNER", "FACTS DEVICE"),
        ("FACTS DEVICE", "SWITCHED SHUNT"),
        ("SWITCHED SHUNT", "GNE DEVICE"),
        ("GNE DEVICE", "INDUCTION MACHINE"),
    ):
        out.append(f"0 / END OF {done} DATA, BEGIN {nxt} DATA")
    out += ["0 / END OF INDUCTION MACHINE DATA", "Q"]
    (out_dir / "ieee39.raw").write_text("\n".join(out) + "\n")

    dyr = []
    note = " / written by tools/write_ieee39_psse.py from ieee39.toml (BusFreq not carried)"
    for i, m in enumerate(rows(raw, "genrou")):
        bus = gen_of[m["gen"]]["bus"]
        h = m["M"] / 2.0
        assert 2.0 * h == m["M"]
        p = [h if c == "H" else m[c] for c in PARAMS["GENROU"]]
        dyr.append(f"{bus} 'GENROU' 1 " + " ".join(map(f, p[:8])))
        dyr.append("    " + " ".join(map(f, p[8:])) + (note if i == 0 else " /"))
    mach_bus = {m["id"]: gen_of[m["gen"]]["bus"] for m in rows(raw, "genrou")}
    for e in rows(raw, "ieeex1"):
        p = [0 if c == "SWITCH" else e[c] for c in PARAMS["IEEEX1"]]
        dyr.append(f"{mach_bus[e['machine']]} 'IEEEX1' 1 " + " ".join(map(f, p)) + " /")
    for g in rows(raw, "tgov1n"):
        p = [g[c] for c in PARAMS["TGOV1"]]
        dyr.append(f"{mach_bus[g['machine']]} 'TGOV1' 1 " + " ".join(map(f, p)) + " /")
    for s in rows(raw, "ieeest"):
        icons = f"{s['MODE']} {s.get('bus', 0)}"
        p = [s.get(c, 0.0) for c in PARAMS["IEEEST"][2:]]
        dyr.append(f"{mach_bus[s['machine']]} 'IEEEST' 1 {icons} " + " ".join(map(f, p)) + " /")
    (out_dir / "ieee39.dyr").write_text("\n".join(dyr) + "\n")
    print(f"wrote {out_dir / 'ieee39.raw'} and {out_dir / 'ieee39.dyr'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "tests" / "data")
