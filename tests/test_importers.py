"""Case import (wind_grid_envs.sim.importers): PSS/E RAW + DYR and MATPOWER files against the TOML cases.

The 39-bus round trip: tests/data/ieee39.raw and ieee39.dyr are written from wind_grid_envs/cases/ieee39.toml by
tools/write_ieee39_psse.py; imported, they give the TOML case's power flow and fault trajectory (bit for bit on
this engine, asserted to 1e-9 pu). MATPOWER: tests/data/case9.m (MATPOWER's case9 as PYPOWER ships it, BSD)
against PYPOWER's own power flow of the same data.
"""

import re
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from wind_grid_envs.sim import BusFault, CaseError, Simulation, build_system, load_case, solve_power_flow
from wind_grid_envs.sim.cli import main
from wind_grid_envs.sim.importers import import_case, write_toml

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).parent.parent
RAW, DYR, CASE9 = DATA / "ieee39.raw", DATA / "ieee39.dyr", DATA / "case9.m"


def _quiet_build(case):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # ieee39: xl above xd2, as published
        return build_system(case)


@pytest.fixture(scope="module")
def ieee39_pair():
    return _quiet_build("ieee39"), _quiet_build(str(RAW))


def _fault16(system):
    sim = Simulation(system, events=[BusFault(16, 1.0, 1.1, r=0.0, x=1e-4)], h=0.002)
    return sim.run(tf=3.0, t_eval=np.arange(0, 3, 0.01)).columns()


def test_written_psse_files_are_up_to_date(tmp_path):
    subprocess.run(
        [sys.executable, str(ROOT / "tools" / "write_ieee39_psse.py"), str(tmp_path)], check=True, capture_output=True
    )
    assert (tmp_path / "ieee39.raw").read_text() == RAW.read_text()
    assert (tmp_path / "ieee39.dyr").read_text() == DYR.read_text()


def test_ieee39_raw_dyr_round_trip_power_flow(ieee39_pair):
    toml, raw = ieee39_pair
    assert toml.bus_ids == raw.bus_ids
    assert np.max(np.abs(toml.pf.v - raw.pf.v)) < 1e-9
    assert np.array_equal(toml.pf.v, raw.pf.v)  # bit for bit: every number is written to convert back exactly
    assert np.array_equal(toml.pf.s_gen, raw.pf.s_gen)
    case = raw.case
    assert set(case.tables) == {
        "bus",
        "line",
        "transformer",
        "shunt",
        "load",
        "generator",
        "genrou",
        "ieeex1",
        "tgov1",
        "ieeest",
    }
    assert list(case["transformer"]["id"]) == [f"Line_{k}" for k in range(35, 47)]
    assert case["transformer"]["tap"][list(case["transformer"]["id"]).index("Line_36")] == 0.9


def test_ieee39_raw_dyr_round_trip_fault_trajectory(ieee39_pair):
    toml, raw = ieee39_pair
    assert toml.machine_ids == raw.machine_ids
    a, b = _fault16(toml), _fault16(raw)
    omega = [k for k in a if k.startswith("omega_G")]
    volts = [k for k in a if k.startswith("V_B")]
    assert len(omega) == 10 and len(volts) == 39
    d_omega = max(np.max(np.abs(a[k] - b[k])) for k in omega)
    d_v = max(np.max(np.abs(a[k] - b[k])) for k in volts)
    assert d_omega < 1e-9 and d_v < 1e-9, (d_omega, d_v)
    assert min(np.min(a[k]) for k in volts) < 0.05  # the fault happened
    # BusFreq has no PSS/E DYR model in the importer's scope: only its measurement columns are missing
    assert {k for k in set(a) - set(b) if not k.startswith("f_BusFreq_")} <= {"delta_G5_G10_rad"}


def test_import_writes_a_toml_case_that_reads_back_the_same(tmp_path, capsys):
    out = tmp_path / "ieee39_psse.toml"
    assert main(["import", str(RAW), "--dyr", str(DYR), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "PSS/E RAW revision 33" in text and "skipped" in text and f"wrote {out}" in text
    assert "generator/machine 10: bus 39, machine id '1'" in text
    assert "# ieee39.raw line 4" in out.read_text()  # each row carries its origin
    a, b = import_case(RAW).case(), load_case(out)
    assert set(a.tables) == set(b.tables)
    for name, tb in a.tables.items():
        for col, arr in tb.columns.items():
            assert np.array_equal(arr, b[name][col]), (name, col)
    assert solve_power_flow(b).v.tolist() == solve_power_flow(a).v.tolist()


def _psse_variant(tmp_path, name, raw_edit=None, dyr_edit=None, dyr=True):
    raw_lines = RAW.read_text().splitlines()
    dyr_lines = DYR.read_text().splitlines()
    if raw_edit:
        raw_lines = raw_edit(raw_lines)
    if dyr_edit:
        dyr_lines = dyr_edit(dyr_lines)
    p = tmp_path / f"{name}.raw"
    p.write_text("\n".join(raw_lines) + "\n")
    if dyr:
        (tmp_path / f"{name}.dyr").write_text("\n".join(dyr_lines) + "\n")
    return p


def test_unsupported_records_are_reported_with_their_lines(tmp_path):
    def add_three_winding(lines):
        k = next(i for i, t in enumerate(lines) if t.startswith("0 / END OF BRANCH DATA")) + 1
        rec = [
            "16, 19, 21, '1', 1, 1, 1, 0.0, 0.0, 2, 'THREEW', 1, 1, 1.0",
            "0.001, 0.05, 100.0, 0.001, 0.05, 100.0, 0.001, 0.05, 100.0, 1.0, 0.0",
            "1.0, 0.0, 0.0",
            "1.0, 0.0, 0.0",
            "1.0, 0.0, 0.0",
        ]
        return lines[:k] + rec + lines[k:], k + 1

    holder = {}

    def raw_edit(lines):
        out, holder["line"] = add_three_winding(lines)
        return out

    def dyr_edit(lines):
        holder["esac4a"] = len(lines) + 1
        return lines + ["30 'ESAC4A' 1 0.0 10.0 -10.0 1.0 10.0 200.0 0.01 5.0 -5.0 0.0 /",
                        "39 'GENROU' 7 " + "1.0 " * 14 + "/"]  # fmt: skip

    p = _psse_variant(tmp_path, "ieee39x", raw_edit, dyr_edit)
    imp = import_case(p)
    lines = imp.report.skipped_lines()
    assert not any("three-winding" in x for x in lines), lines  # modelled (its star equivalent), not skipped
    assert any("three-winding transformers are their star equivalent" in a for a in imp.report.assumptions)
    assert any(
        f"ieee39x.dyr line {holder['esac4a']}: model ESAC4A at bus 30" in x and "not supported" in x for x in lines
    ), lines
    assert any("GENROU at bus 39 machine '7'" in x and "no generator" in x for x in lines), lines
    assert "skipped (" in imp.report.format()
    imp.case()  # the rest is a valid case


def test_ieeest_bus_frequency_input_reads_a_busfreq_the_case_gets_on_its_bus(tmp_path):
    def ics2(lines):  # bus 30's stabiliser (machine 1) takes the bus frequency (ICS 2) instead of its power (3)
        return [t.replace("30 'IEEEST' 1 3 ", "30 'IEEEST' 1 2 ") for t in lines]

    imp = import_case(_psse_variant(tmp_path, "ieee39f", dyr_edit=ics2))
    case = imp.case()
    assert list(case["ieeest"]["MODE"]) == [2] + [3] * 9 and not case.has("busfreq")
    assert any("ICS 2" in a and "BusFreq" in a for a in imp.report.assumptions)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the published xl > xd2
        system = build_system(case)
    assert system.busfreq_ids == [1] and system.active_bus[system.busfreq_a[0]] == system.bus_ids.index(30)
    assert system.state_names[-2:] == ["busfreq_lag_F1", "busfreq_wo_F1"]
    sim = Simulation(system, events=[BusFault(16, 1.0, 1.1, r=0.0, x=1e-4)], h=0.002)
    cols = sim.run(tf=3.0, t_eval=np.arange(0.0, 3.0, 0.01)).columns()
    assert sim.stable[0], sim.status_text()
    assert np.ptp(cols["sig_IEEEST1"]) > 1e-4  # the frequency deviation at bus 30 moves its PSS

    # ICS 6 (dV/dt) is still skipped, with its line
    def ics6(lines):
        return [t.replace("30 'IEEEST' 1 3 ", "30 'IEEEST' 1 6 ") for t in lines]

    imp = import_case(_psse_variant(tmp_path, "ieee39g", dyr_edit=ics6))
    assert any("ieee39g.dyr line" in x and "ICS 6" in x for x in imp.report.skipped_lines())


def test_psse_fields_read_as_the_manual_defines_them(tmp_path):
    """YQ is capacitive positive (b = +YQ/SBASE, as the fixed shunt's BL); v33's COD1 is winding line 1's 7th
    field; two generators on one bus without DYR records are one default machine; a 'NON-TRANSFORMER BRANCH'
    heading is the branch section; a number with an underscore and a negative VS are refused with their lines."""

    def edit(old, new):
        return lambda lines: [new if t == old else t for t in lines]

    load4 = "4, '1', 1, 1, 1, 450.0, 184.0, 0.0, 0.0, 0.0, 0.0, 1, 1, 0"
    yq = edit(load4, load4.replace("0.0, 0.0, 1, 1", "0.0, 50.0, 1, 1"))
    sh = import_case(_psse_variant(tmp_path, "yq", yq)).case()["shunt"]
    assert sh["b_pu"][list(sh["id"]).index("Y_4_1")] == 0.5  # +50 MVAr capacitive at 1 pu
    raw = RAW.read_text().splitlines()
    k = next(i for i, t in enumerate(raw) if "BEGIN TRANSFORMER DATA" in t) + 3  # the first's winding line 1
    f = [x.strip() for x in raw[k].split(",")]
    for cod, cont, reported in ((1, 0, True), (0, 5, False)):
        g = list(f)
        g[6], g[7] = str(cod), str(cont)
        imp = import_case(_psse_variant(tmp_path, f"cod{cod}", edit(raw[k], ", ".join(g))))
        assert any("COD1" in a for a in imp.report.assumptions) == reported
    gen30 = next(t for t in raw if t.startswith("30, '1', "))
    twin = gen30.replace("30, '1', 436.086385", "30, '2', 100.0")
    two = _psse_variant(tmp_path, "two30", lambda ls: [x for t in ls for x in ((t, twin) if t == gen30 else (t,))],
                        dyr=False)  # fmt: skip
    imp = import_case(two)
    assert sorted(imp.case()["gencls"]["id"]) == list(range(1, 12))  # the second generator at bus 30: its own
    assert any("bus 30" in a and "its own machine" in a for a in imp.report.assumptions)
    heading = "0 / END OF GENERATOR DATA, BEGIN BRANCH DATA"
    ntb = edit(heading, heading.replace("BRANCH", "NON-TRANSFORMER BRANCH"))
    imp = import_case(_psse_variant(tmp_path, "ntb", ntb))
    assert len(imp.case()["line"]) == 34
    with pytest.raises(CaseError, match=r"us\.raw line 45: load record: field 6 \(PL\) must be a number"):
        import_case(_psse_variant(tmp_path, "us", edit(load4, load4.replace("450.0", "4_50.0"))))
    with pytest.raises(CaseError, match="generator at bus 30: VS must be > 0"):
        import_case(_psse_variant(tmp_path, "vs", edit(gen30, gen30.replace("1.035534", "-1.035534"))))


def test_matpower_block_comments_are_comments_and_a_negative_vg_is_refused(tmp_path):
    text = CASE9.read_text()
    p = tmp_path / "block.m"
    p.write_text(text.replace("mpc.baseMVA = 100;", "mpc.baseMVA = 100;\n%{\nmpc.baseMVA = 1000;\n%}"))
    assert import_case(p).case().base_mva == 100.0
    p.write_text(text.replace("mpc.baseMVA = 100;", "mpc.baseMVA = 100;\n%{\nmpc.baseMVA = 1000;"))
    with pytest.raises(CaseError, match="block comment %{ is not closed"):
        import_case(p)
    p.write_text(text.replace("2\t163\t0\t300\t-300\t1\t100", "2\t163\t0\t300\t-300\t-1.04\t100"))
    with pytest.raises(CaseError, match=r"block\.m line 41: generator at bus 2: VG must be > 0"):
        import_case(p)


def test_machine_without_dyr_record_gets_default_gencls(tmp_path):
    def drop_g3(lines):
        return [t for t in lines if not t.startswith("32 ")]  # all of machine 3's DYR records (two GENROU lines)

    def drop_cont(lines):  # the GENROU record of bus 32 spans two lines: drop its second line too
        out, skip = [], False
        for t in lines:
            if t.startswith("32 'GENROU'"):
                skip = True
                continue
            if skip:
                skip = False
                continue
            out.append(t)
        return drop_g3(out)

    p = _psse_variant(tmp_path, "ieee39d", dyr_edit=drop_cont)
    imp = import_case(p)
    case = imp.case()
    assert list(case["gencls"]["id"]) == [3]
    assert case["gencls"]["xd1"][0] == 0.02566  # x'd = ZX of its RAW generator (ZSORCE)
    assert any("machine 3 (bus 32, id '1')" in x and "default" in x for x in imp.report.skipped_lines())
    assert any("default dynamics" in a for a in imp.report.assumptions)
    # no DYR file at all: every machine classical
    q = tmp_path / "alone.raw"
    shutil.copy(RAW, q)
    assert len(load_case(q)["gencls"]) == 10


def test_raw_v34_reads_like_v33(tmp_path):
    """The v34 layout: system-wide data, NREG in the generator record, NAME and RATE1..12 in branches and
    transformer windings, a system switching device section, switched shunts with an ID."""

    def to_v34(lines):
        out, sec = [], "bus"
        out.append(lines[0].replace("0, 100.0, 33,", "0, 100.0, 34,"))
        out += lines[1:3] + [
            "GENERAL, THRSHZ=0.0001, PQBRAK=0.7, BLOWUP=5.0",
            "0 / END OF SYSTEM-WIDE DATA, BEGIN BUS DATA",
        ]
        xf_part = 0
        for t in lines[3:]:
            if t.startswith("0 /"):
                m = re.search(r"BEGIN (.*) DATA", t)
                sec = m.group(1) if m else ""
                if sec == "TRANSFORMER":
                    out += [
                        "0 / END OF BRANCH DATA, BEGIN SYSTEM SWITCHING DEVICE DATA",
                        "0 / END OF SYSTEM SWITCHING DEVICE DATA, BEGIN TRANSFORMER DATA",
                    ]
                    continue
                out.append(t)
                continue
            f = [x.strip() for x in t.split(",")]
            if sec == "GENERATOR":
                f = f[:8] + ["0"] + f[8:]
            elif sec == "BRANCH":
                f = f[:6] + ["'        '"] + ["0.0"] * 12 + f[9:]
            elif sec == "SWITCHED SHUNT":  # an ID after I, NREG after SWREG, a status S1 before N1
                f = f[:1] + ["'S1'"] + f[1:7] + ["0"] + f[7:10] + ["1"] + f[10:]
            elif sec == "TRANSFORMER":
                if xf_part == 2:
                    f = f[:3] + ["0.0"] * 12 + f[6:8] + ["0"] + f[8:]
                xf_part = (xf_part + 1) % 4
            out.append(", ".join(f))
        return out

    def v33_shunt(lines):
        k = next(i for i, t in enumerate(lines) if "BEGIN SWITCHED SHUNT DATA" in t) + 1
        return lines[:k] + ["4, 0, 0, 1, 1.05, 0.95, 0, 100.0, '', 50.0, 1, 50.0"] + lines[k:]

    a = import_case(_psse_variant(tmp_path, "v33", v33_shunt)).case()
    imp = import_case(_psse_variant(tmp_path, "v34", lambda x: to_v34(v33_shunt(x))))
    b = imp.case()
    assert "revision 34" in imp.report.read[0]
    assert 0.5 in list(b["shunt"]["b_pu"]) and 0.5 in list(a["shunt"]["b_pu"])
    for name in ("bus", "line", "transformer", "shunt", "load", "generator", "genrou"):
        for col, arr in a[name].columns.items():
            if col != "id" or name not in ("shunt",):
                assert np.array_equal(arr, b[name][col]), (name, col)
    assert np.array_equal(solve_power_flow(a).v, solve_power_flow(b).v)


# --- malformed files: a CaseError naming the file and the line


def _bad_raw(tmp_path, lineno, old, new):
    lines = RAW.read_text().splitlines()
    assert old in lines[lineno - 1]
    lines[lineno - 1] = lines[lineno - 1].replace(old, new, 1)
    p = tmp_path / "bad.raw"
    p.write_text("\n".join(lines) + "\n")
    shutil.copy(DYR, tmp_path / "bad.dyr")
    return p


def test_raw_bus_record_with_a_non_number_names_its_line(tmp_path):
    p = _bad_raw(tmp_path, 7, "345.0", "3x5")
    with pytest.raises(CaseError, match=r"bad\.raw line 7: bus record: field 3 \(BASKV\) must be a number"):
        load_case(p)
    assert main(["pflow", str(p)]) == 2


def test_cli_import_of_a_malformed_file_exits_2_with_the_line(tmp_path, capsys):
    p = _bad_raw(tmp_path, 67, "'1', ", "'1', 4.3.6, ")
    assert main(["import", str(p), "--out", str(tmp_path / "x.toml")]) == 2
    err = capsys.readouterr().err
    assert re.search(r"wind-grid-sim: error: .*bad\.raw line 67: generator record: field 3 \(PG\)", err), err
    assert not (tmp_path / "x.toml").exists()


def _bad_dyr(tmp_path, edit):
    shutil.copy(RAW, tmp_path / "bad.raw")
    (tmp_path / "bad.dyr").write_text("\n".join(edit(DYR.read_text().splitlines())) + "\n")
    return tmp_path / "bad.raw"


def test_dyr_record_without_its_slash_names_its_line(tmp_path):
    def drop_slash(lines):
        k = next(i for i, t in enumerate(lines) if "'TGOV1'" in t)
        lines[k] = lines[k].replace(" /", "")
        return lines

    k = next(i for i, t in enumerate(DYR.read_text().splitlines()) if "'TGOV1'" in t) + 1
    with pytest.raises(CaseError, match=rf"bad\.dyr line {k}: TGOV1 record .*a '/' is missing"):
        load_case(_bad_dyr(tmp_path, drop_slash))

    def drop_last_slash(lines):
        lines[-1] = lines[-1].replace(" /", "")
        return lines

    n = len(DYR.read_text().splitlines())
    with pytest.raises(CaseError, match=rf"bad\.dyr line {n}: the record 'IEEEST' starting here is not terminated"):
        load_case(_bad_dyr(tmp_path, drop_last_slash))


def test_dyr_lines_of_andes_own_models_are_reported_and_skipped(tmp_path):
    """ANDES's DYR files carry records of its own (a Toggle, a Fault), which start with a model name instead of a
    bus number: the import reports each with its line and goes on (it aborted on the first)."""
    lines = DYR.read_text().splitlines()
    edited = lines + ["Line 'Toggle' Line_8 2.0 /", "Bus 'Fault' 16 1.0 1.1 /"]
    imp = import_case(_bad_dyr(tmp_path, lambda _: edited))
    skipped = "\n".join(imp.report.skipped_lines())
    assert f"bad.dyr line {len(lines) + 1}: record 'Line Toggle Line_8'" in skipped
    assert (
        f"bad.dyr line {len(lines) + 2}: record 'Bus Fault 16'" in skipped and "not a PSS/E dynamic record" in skipped
    )
    reference = import_case(RAW).case()
    assert sorted(imp.case().tables) == sorted(reference.tables)  # everything else read as before


def test_dyr_record_with_too_few_parameters_names_its_line(tmp_path):
    def drop_param(lines):
        k = next(i for i, t in enumerate(lines) if "'IEEEX1'" in t)
        lines[k] = lines[k].replace(" 0.23 ", " ", 1)
        return lines

    k = next(i for i, t in enumerate(DYR.read_text().splitlines()) if "'IEEEX1'" in t) + 1
    with pytest.raises(
        CaseError,
        match=rf"bad\.dyr line {k}: IEEEX1 record at bus 30 machine '1': 15 parameters, "
        "PSS/E IEEEX1 has 16",
    ):
        load_case(_bad_dyr(tmp_path, drop_param))


def test_matpower_matrix_with_a_wrong_column_count_names_its_line(tmp_path):
    lines = CASE9.read_text().splitlines()
    k = next(i for i, t in enumerate(lines) if t.startswith("\t5\t1\t90"))
    lines[k] = lines[k].replace("\t1.1\t0.9;", "\t1.1;")
    p = tmp_path / "bad9.m"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(CaseError, match=rf"bad9\.m line {k + 1}: mpc\.bus row has 12 columns, the first row"):
        load_case(p)
    lines[k] = lines[k].replace("\t90\t", "\t9O\t")
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(CaseError, match=rf"bad9\.m line {k + 1}: expected a number, got '9O'"):
        load_case(p)


# --- MATPOWER


def _pypower_pf(ppc):
    import pypower.api as pypower  # a dev dependency: the cross-check must run, never skip

    res, ok = pypower.runpf(ppc, pypower.ppoption(VERBOSE=0, OUT_ALL=0, PF_TOL=1e-13))
    assert ok
    return res


def test_matpower_case9_power_flow_matches_pypower():
    from pypower.case9 import case9

    imp = import_case(CASE9)
    case = imp.case()
    pf = solve_power_flow(case)
    res = _pypower_pf({k: np.asarray(v, float) if k != "version" else v for k, v in case9().items()})
    assert np.max(np.abs(pf.vm - res["bus"][:, 7])) < 1e-9
    assert np.max(np.abs(pf.va_rad - np.radians(res["bus"][:, 8]))) < 1e-9
    for g in res["gen"]:
        assert abs(pf.s_gen[int(g[0]) - 1] * 100 - complex(g[1], g[2])) < 1e-7
    # MATPOWER's case9 as PYPOWER solves it: bus 9 at 0.9576 pu, -4.350 deg; the slack makes 71.95 MW
    assert abs(pf.vm[8] - 0.957621) < 1e-6 and abs(np.degrees(pf.va_rad[8]) + 4.349934) < 1e-6
    assert abs(pf.s_gen[0].real * 100 - 71.9547) < 1e-3
    skipped = imp.report.skipped_lines()
    assert any("mpc.gencost" in x for x in skipped) and any("mpc.areas" in x for x in skipped)
    assert any("GENCLS with H = 5.0 s" in a for a in imp.report.assumptions)
    # Sn = max(MBASE, 1.2 |PG + j QG|, 1.2 |S| of the solved power flow): generator 2 makes 163 + j6.65 MVA
    sn = [max(mb, 1.2 * abs(complex(p, 0.0)), 1.2 * abs(pf.s_gen[i]) * 100) for i, (mb, p) in
          enumerate(((100.0, 0.0), (100.0, 163.0), (100.0, 85.0)))]  # fmt: skip
    assert case.has("gencls") and list(case["gencls"]["sn_mva"]) == sn and sn[1] > 1.2 * 163


def test_matpower_case9_simulates_with_default_dynamics():
    system = build_system(str(CASE9))
    sim = Simulation(system, events=[BusFault(7, 0.5, 0.55, r=0.0, x=1e-3)], h=0.002)
    cols = sim.run(tf=3.0, t_eval=np.arange(0, 3, 0.01)).columns()
    assert sim.stable[0], sim.status_text()
    pre = cols["t"] < 0.5
    assert np.max(np.abs(cols["omega_G2"][pre] - 1.0)) < 1e-9  # a steady state from the power flow
    assert np.min(cols["V_B7"]) < 0.05 and np.max(np.abs(cols["omega_G2"] - 1.0)) > 1e-4


FEATURES_M = """function mpc = features
%FEATURES  MATPOWER syntax and data the importer must read
mpc.version = '2';
mpc.baseMVA = 100.0;   % MVA
mpc.bus = [
  1, 3, 0,   0,  0,  0,  1, 1.02, 0,  230, 1, 1.1, 0.9;
  2  1  90   30  0   19  1  1     0   230  1  1.1  0.9   % commas optional
  3  2  0    0   0   0   1  1     0   ...
     230  1  1.1  0.9;
  4  1  100  35  5   0   1  1     0   138  1  1.1  0.9;
  5  4  0    0   0   0   1  1     0   138  1  1.1  0.9;
];
mpc.bus_name = {
  'ONE';
  'TWO';
  'THREE';
  'FOUR';
  'ISO';
};
mpc.gen = [
  1  0    0  300 -300 1.02  100 1 250 10;
  3  60   0  300 -300 1.01  100 1 300 10;
  3  40   0  300 -300 1.01  50  1 300 10;
  2  50   0  300 -300 1.00  100 0 300 10;
  5  10   0  300 -300 1.00  100 1 300 10;
];
mpc.branch = [
  1  2  0.01  0.085 0.176 250 250 250 0     0   1 -360 360;
  2  3  0.017 0.092 0.158 250 250 250 0     0   1 -360 360;
  1  3  0.039 0.17  0.358 150 150 150 0     0   1 -360 360;
  3  4  0     0.0586 0    300 300 300 1.05  3.0 1 -360 360;
  2  4  0.0119 0.1008 0.209 150 150 150 0.98 0  0 -360 360;
  4  5  0.01  0.05  0     100 100 100 0     0   1 -360 360;
];
mpc.gencost = [2 0 0 3 0.1 1 0; 2 0 0 3 0.1 1 0; 2 0 0 3 0.1 1 0; 2 0 0 3 0.1 1 0; 2 0 0 3 0.1 1 0];
"""


def test_matpower_syntax_isolated_bus_shared_bus_generators_and_taps_match_pypower(tmp_path):
    p = tmp_path / "features.m"
    p.write_text(FEATURES_M)
    imp = import_case(p)
    case = imp.case()
    assert list(case["bus"]["id"]) == [1, 2, 3, 4] and list(case["bus"]["name"]) == ["ONE", "TWO", "THREE", "FOUR"]
    gen = case["generator"]
    assert list(gen["bus"]) == [1, 3, 3] and list(gen["p_pu"][1:]) == [0.6, 0.4]  # 60 and 40 MW on bus 3, each
    assert list(case["line"]["in_service"]) == [1, 1, 1, 1, 0] and case["line"]["tap"][3] == 1.05
    sn = list(case["gencls"]["sn_mva"])
    assert sn[1:] == [100.0, 50.0]  # each machine on its own MBASE; the slack's raised to 1.2 |S| of the solution
    assert sn[0] == 1.2 * abs(solve_power_flow(case).s_unit[1]) * 100 > 100.0
    skipped = "\n".join(imp.report.skipped_lines())
    assert "features.m line 11: bus 5: isolated" in skipped
    assert "features.m line 24: generator at bus 2: out of service" in skipped
    assert "features.m line 25: generator at bus 5: on an isolated bus" in skipped
    assert "Line_6 (4-5)" in skipped
    assert any("its own machine" in a and "bus 3" in a for a in imp.report.assumptions)

    pf = solve_power_flow(case)
    rows = [r for r in FEATURES_M.split("mpc.bus = [")[1].split("];")[0].replace("...\n", " ").split("\n")]
    bus = np.array([[float(x) for x in re.split(r"[\s,]+", r.split("%")[0].strip(" ;"))] for r in rows if r.strip()])
    blk = FEATURES_M.split("mpc.gen = [")[1].split("];")[0]
    gens = np.array([[float(x) for x in r.strip(" ;").split()] + [0] * 11 for r in blk.strip().split("\n")])
    blk = FEATURES_M.split("mpc.branch = [")[1].split("];")[0]
    br = np.array([[float(x) for x in r.strip(" ;").split()] for r in blk.strip().split("\n")])
    res = _pypower_pf({"version": "2", "baseMVA": 100.0, "bus": bus, "gen": gens, "branch": br})
    live = res["bus"][:, 1] != 4
    assert np.max(np.abs(pf.vm - res["bus"][live, 7])) < 1e-9
    assert np.max(np.abs(pf.va_rad - np.radians(res["bus"][live, 8]))) < 1e-9
    # each generator's output as PYPOWER dispatches it (equal Q ranges on bus 3: its Q shared equally)
    on = res["gen"][:, 7] > 0
    ours = np.array([pf.s_unit[g] for g in gen["id"]]) * 100.0
    assert np.max(np.abs(ours - (res["gen"][on, 1] + 1j * res["gen"][on, 2])[:3])) < 1e-6


def test_cli_import_matpower_writes_a_loadable_case(tmp_path, capsys):
    out = tmp_path / "c9.toml"
    assert main(["import", str(CASE9), "--out", str(out), "--dynamics", "genrou"]) == 0
    assert "GENROU with the typical data" in capsys.readouterr().out
    case = load_case(out)
    assert len(case["genrou"]) == 3 and not case.has("gencls")
    assert np.max(np.abs(solve_power_flow(case).v - solve_power_flow(import_case(CASE9).case()).v)) < 1e-12


def test_write_toml_keeps_the_report_and_origins(tmp_path):
    imp = import_case(CASE9)
    text = write_toml(imp, tmp_path / "c9.toml").read_text()
    assert "# skipped (2):" in text and "case9.m line 69: mpc.gencost" in text
    assert "# case9.m line 27" in text  # bus 2's row
    assert "default dynamics for generator 1" in text
