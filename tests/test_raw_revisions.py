"""PSS/E RAW revisions 32 to 35 and three-winding transformers, on small files written here.

Each revision's record layouts (PSS/E Program Operation Manual, "Power Flow Raw Data File Contents", of that
revision) differ in the fields after the ones the importer reads, and in a few it reads:
- v32: the bus record ends at VA (v33 adds NVHI, NVLO, EVHI, EVLO); the load record at SCALE (v33 adds INTRPT);
  the transformer record has no VECGRP; no induction machine section;
- v34 and v35: a system-wide data section after the title lines; NREG after IREG in the generator record;
  NAME and RATE1..RATE12 in the branch record and in each winding record; a system switching device section;
- v35: BASLOD after PB in the generator record; NODE1 after CONT1 in the winding records; DGENP, DGENQ, DGENF
  and LOADTYPE in the load record; an ID in the switched shunt record.
The same network written in each revision must import to the same tables and the same power flow.

The three-winding transformer (a star point with Z1 = (Z12 + Z31 - Z23)/2 ...) is checked against ANDES 2.0's
power flow of the file ``three_winding_raw(33)`` (tests/data/andes_three_winding_pflow.csv, written by
tools/andes_three_winding_reference.py; ANDES is used as an external reference only).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from wind_grid_envs.sim import CaseError, solve_power_flow
from wind_grid_envs.sim.importers import import_case

DATA = Path(__file__).parent / "data"
REVISIONS = (32, 33, 34, 35)


def _bus(rev, i, name, kv, ide, vm=1.0, va=0.0):
    rec = f"{i}, '{name}', {kv}, {ide}, 1, 1, 1, {vm}, {va}"
    return rec + (", 1.1, 0.9, 1.1, 0.9" if rev >= 33 else "")


def _load(rev, i, pl, ql, yp=0.0, yq=0.0):
    rec = f"{i}, '1', 1, 1, 1, {pl}, {ql}, 0.0, 0.0, {yp}, {yq}, 1, 1"
    if rev >= 33:
        rec += ", 0"
    if rev >= 35:
        rec += ", 0.0, 0.0, 0, ''"
    return rec


def _gen(rev, i, pg, vs, mbase=200.0):
    head = f"{i}, '1', {pg}, 0.0, 300.0, -300.0, {vs}, 0"
    if rev >= 34:
        head += ", 0"  # NREG
    rec = head + f", {mbase}, 0.0, 0.25, 0.0, 0.0, 1.0, 1, 100.0, 9999.0, -9999.0"
    if rev >= 35:
        rec += ", 1"  # BASLOD
    rec += ", 1, 1.0"
    return rec + (", 0, 1.0" if rev >= 33 else "")


def _branch(rev, i, j, r, x, b):
    if rev >= 34:
        return f"{i}, {j}, '1', {r}, {x}, {b}, 'L{i}{j}', " + ", ".join(["0.0"] * 12) + ", 0.0, 0.0, 0.0, 0.0, 1, 1"
    return f"{i}, {j}, '1', {r}, {x}, {b}, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1, 1, 0.0, 1, 1.0"


def _winding(rev, windv, ang=0.0):
    if rev >= 34:
        rec = f"{windv}, 0.0, {ang}, " + ", ".join(["0.0"] * 12) + ", 0, 0"
        return rec + (", 0" if rev >= 35 else "") + ", 1.1, 0.9, 1.1, 0.9, 33, 0, 0.0, 0.0, 0.0"
    return f"{windv}, 0.0, {ang}, 0.0, 0.0, 0.0, 0, 0, 1.1, 0.9, 1.1, 0.9, 33, 0, 0.0, 0.0" + (
        ", 0.0" if rev >= 33 else ""
    )


def _transformer_head(rev, i, j, k, name):
    rec = f"{i}, {j}, {k}, '1', 1, 1, 1, 0.0, 0.0, 2, '{name}', 1, 1, 1.0"
    if rev >= 33:
        rec += ", 'YNyn0'"
    if rev >= 35:
        rec += ", 0"
    return rec


def _switched_shunt(rev, i, binit):
    if rev >= 34:
        return f"{i}, 'S1', 0, 0, 1, 1.05, 0.95, 0, 0, 100.0, '', {binit}, 1, 1, {binit}"
    return f"{i}, 0, 0, 1, 1.05, 0.95, 0, 100.0, '', {binit}, 1, {binit}"


def _sections(rev) -> list[str]:
    names = ["LOAD", "FIXED SHUNT", "GENERATOR", "BRANCH"]
    names += ["SYSTEM SWITCHING DEVICE"] if rev >= 34 else []
    names += ["TRANSFORMER", "AREA", "TWO-TERMINAL DC", "VSC DC LINE", "IMPEDANCE CORRECTION", "MULTI-TERMINAL DC",
              "MULTI-SECTION LINE", "ZONE", "INTER-AREA TRANSFER", "OWNER", "FACTS DEVICE", "SWITCHED SHUNT",
              "GNE DEVICE"]  # fmt: skip
    names += ["INDUCTION MACHINE"] if rev >= 33 else []
    names += ["SUBSTATION"] if rev >= 34 else []
    return names


def network_raw(rev: int, three_winding: bool = False) -> str:
    """A 4-bus network (a 5th, the star point, with the three-winding transformer) in RAW revision ``rev``: a
    slack and a PV generator, a line, a two-winding transformer (WINDV1 1.025, ANG1 -2 deg), loads (without an
    admittance part, YP and YQ: ANDES books them as constant power, PSS/E and this importer as constant admittance),
    a fixed and a switched shunt; ``three_winding``: a 230/115/13.8 kV unit joins buses 2, 3 and
    4 in place of the 2-4 line."""
    head = [f"0, 100.0, {rev}, 0, 0, 60.0     / PSS/E-{rev} RAW written by tests/test_raw_revisions.py",
            "four-bus network", f"revision {rev}"]  # fmt: skip
    if rev >= 34:
        head += ["GENERAL, THRSHZ=0.0001", "0 / END OF SYSTEM-WIDE DATA, BEGIN BUS DATA"]
    body = {
        "BUS": [
            _bus(rev, 1, "ONE", 230.0, 3, 1.04),
            _bus(rev, 2, "TWO", 230.0, 2, 1.02),
            _bus(rev, 3, "THREE", 115.0, 1),
            _bus(rev, 4, "FOUR", 13.8, 1),
        ],  # fmt: skip
        "LOAD": [_load(rev, 3, 90.0, 30.0), _load(rev, 4, 25.0, 8.0)],
        "FIXED SHUNT": ["3, '1', 1, 0.0, 12.0"],
        "GENERATOR": [_gen(rev, 1, 0.0, 1.04), _gen(rev, 2, 60.0, 1.02)],
        "BRANCH": [_branch(rev, 1, 2, 0.01, 0.085, 0.176)]
        + ([] if three_winding else [_branch(rev, 2, 4, 0.02, 0.12, 0.0)]),
        "TRANSFORMER": [
            _transformer_head(rev, 1, 3, 0, "T13"),
            "0.002, 0.06, 100.0",
            _winding(rev, 1.025, -2.0),
            "1.0, 0.0",
        ],  # fmt: skip
        "SWITCHED SHUNT": [_switched_shunt(rev, 3, 15.0)],
    }
    if three_winding:
        body["TRANSFORMER"] += [
            _transformer_head(rev, 2, 3, 4, "T234"),
            "0.001, 0.08, 100.0, 0.002, 0.05, 100.0, 0.0015, 0.1, 100.0, 1.0, 0.0",
            _winding(rev, 1.01, 0.0),
            _winding(rev, 0.99, 0.0),
            _winding(rev, 1.0, 1.5),
        ]
    out = head + body["BUS"]
    prev = "BUS"
    for name in _sections(rev):
        out.append(f"0 / END OF {prev} DATA, BEGIN {name} DATA")
        out += body.get(name, [])
        prev = name
    return "\n".join(out + [f"0 / END OF {prev} DATA", "Q"]) + "\n"


def _write(tmp_path, rev, three_winding=False) -> Path:
    p = tmp_path / f"net{'3w' if three_winding else ''}_v{rev}.raw"
    p.write_text(network_raw(rev, three_winding))
    return p


@pytest.mark.parametrize("rev", REVISIONS)
def test_each_raw_revision_reads_the_same_network(tmp_path, rev):
    imp = import_case(_write(tmp_path, rev))
    case = imp.case()
    assert f"revision {rev}" in imp.report.read[0]
    ref = import_case(_write(tmp_path, 33)).case()
    for name in ("bus", "line", "transformer", "shunt", "load", "generator"):
        for col, arr in ref[name].columns.items():
            if col != "id" or name != "shunt":
                assert np.array_equal(arr, case[name][col]), (rev, name, col)
    assert case["transformer"]["tap"][0] == 1.025 and case["transformer"]["phase_deg"][0] == -2.0
    assert 0.15 in list(case["shunt"]["b_pu"]) and 0.12 in list(case["shunt"]["b_pu"])
    assert np.array_equal(solve_power_flow(case).v, solve_power_flow(ref).v)


def test_an_unknown_raw_revision_is_refused_naming_the_ones_read(tmp_path):
    p = tmp_path / "v31.raw"
    p.write_text(network_raw(33).replace("0, 100.0, 33,", "0, 100.0, 31,", 1))
    with pytest.raises(CaseError, match="RAW revision 31 is not supported .32 to 35 are read"):
        import_case(p)


def _andes_reference() -> dict[int, tuple[float, float]]:
    with open(DATA / "andes_three_winding_pflow.csv") as fh:
        return {int(r["bus"]): (float(r["v_pu"]), float(r["a_rad"])) for r in csv.DictReader(fh)}


@pytest.mark.parametrize("rev", REVISIONS)
def test_a_three_winding_transformer_is_its_star_equivalent_and_solves_as_andes(tmp_path, rev):
    imp = import_case(_write(tmp_path, rev, three_winding=True))
    case = imp.case()
    star = [int(b) for b, n in zip(case["bus"]["id"], case["bus"]["name"], strict=True) if n.startswith("STAR")]
    assert star == [5]  # above the file's buses
    xf = case["transformer"]
    wind = [i for i, t in enumerate(xf["id"]) if str(t).endswith(("_1", "_2", "_3")) and xf["to_bus"][i] == 5]
    assert [int(xf["from_bus"][i]) for i in wind] == [2, 3, 4]
    z = [complex(xf["r_pu"][i], xf["x_pu"][i]) for i in wind]
    z12, z23, z31 = 0.001 + 0.08j, 0.002 + 0.05j, 0.0015 + 0.1j
    assert z == pytest.approx([(z12 + z31 - z23) / 2, (z12 + z23 - z31) / 2, (z23 + z31 - z12) / 2], abs=1e-15)
    assert [xf["tap"][i] for i in wind] == [1.01, 0.99, 1.0] and xf["phase_deg"][wind[2]] == 1.5
    assert not any("three-winding" in s for s in imp.report.skipped_lines())
    pf = solve_power_flow(case)
    ref = _andes_reference()
    pos = {int(b): k for k, b in enumerate(case["bus"]["id"])}
    for bus in (1, 2, 3, 4):
        v, a = ref[bus]
        assert abs(pf.vm[pos[bus]] - v) < 5e-8 and abs(pf.va_rad[pos[bus]] - a) < 5e-8, bus  # measured 1e-8


def test_three_winding_status_takes_one_winding_out(tmp_path):
    text = network_raw(33, three_winding=True).replace("2, 'T234', 1,", "2, 'T234', 2,")  # STAT 2: winding 2 out
    p = tmp_path / "stat3.raw"
    p.write_text(text)
    xf = import_case(p).case()["transformer"]
    assert [int(s) for s, t in zip(xf["in_service"], xf["to_bus"], strict=True) if t == 5] == [1, 0, 1]


def test_a_winding_of_zero_star_impedance_puts_the_star_point_on_its_bus(tmp_path):
    """Z31 = Z12 + Z23 makes winding 2's star impedance zero (ANDES 2.0 solves its own wscc9_3wxfr.raw, built so,
    to 0 V at that bus): the star point is bus 3 itself, and the network is two transformers into bus 3."""
    text = (
        network_raw(33, three_winding=True)
        .replace(
            "0.001, 0.08, 100.0, 0.002, 0.05, 100.0, 0.0015, 0.1, 100.0,",
            "0.001, 0.08, 100.0, 0.002, 0.05, 100.0, 0.003, 0.13, 100.0,",
        )
        .replace("0.99, 0.0, 0.0, 0.0,", "1.0, 0.0, 0.0, 0.0,")
    )  # winding 2: ratio 1
    p = tmp_path / "zero2.raw"
    p.write_text(text)
    imp = import_case(p)
    case = imp.case()
    assert 5 not in set(case["bus"]["id"].tolist())
    xf = case["transformer"]
    star = [(int(f), int(t)) for f, t, i in zip(xf["from_bus"], xf["to_bus"], xf["id"], strict=True) if "_" in i[5:]]
    assert star == [(2, 3), (4, 3)]
    assert any("puts the star point on its bus" in a for a in imp.report.assumptions)
    assert solve_power_flow(case).iterations < 10
