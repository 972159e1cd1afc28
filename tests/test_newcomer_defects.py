"""Small defects a new user met with files nobody here wrote: report texts, notices, titles."""

from __future__ import annotations

from pathlib import Path

import pytest

from wind_grid_envs.sim.importers import import_case

DATA = Path(__file__).parent / "data"
CASE9, RAW, DYR = DATA / "case9.m", DATA / "ieee39.raw", DATA / "ieee39.dyr"

PGLIB_HEAD = """%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%
%%%%  a licence block before the function line, as pglib-opf files have  %%%%
%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%%
function mpc = pglib_opf_case9_like
mpc.version = '2';
%% system MVA base
"""


def test_a_pglib_file_takes_its_name_as_title_not_a_section_comment(tmp_path):
    body = CASE9.read_text().split("mpc.baseMVA", 1)[1]
    p = tmp_path / "pglib_opf_case9_like.m"
    p.write_text(PGLIB_HEAD + "mpc.baseMVA" + body)
    assert import_case(p).case().title == "pglib_opf_case9_like (MATPOWER)"
    assert import_case(CASE9).case().title.startswith("case9: Power flow data for 9 bus")  # MATPOWER's H1 line


def test_base_kv_zero_is_one_notice_listing_the_buses(tmp_path):
    lines = CASE9.read_text().splitlines()
    start = next(i for i, t in enumerate(lines) if t.startswith("mpc.bus = ["))
    for i in range(start + 1, start + 10):
        f = lines[i].split("\t")
        f[10] = "0"  # BASE_KV (column 10; the row starts with a tab)
        lines[i] = "\t".join(f)
    p = tmp_path / "kv0.m"
    p.write_text("\n".join(lines) + "\n")
    notes = [a for a in import_case(p).report.assumptions if "BASE_KV 0" in a]
    assert notes == ["buses with BASE_KV 0 are given 1 kV (only per-unit data are used): bus 1, 2, 3, 4, 5, 6, 7, 8, 9"]


def test_a_dyr_file_of_machine_models_only_says_it_has_no_controls(tmp_path):
    dyr = [t for t in DYR.read_text().splitlines() if "'GENROU'" in t or t.startswith("    ")]
    (tmp_path / "m.raw").write_text(RAW.read_text())
    (tmp_path / "m.dyr").write_text("\n".join(dyr) + "\n")
    read = import_case(tmp_path / "m.raw").report.read
    assert read[-1] == "m.dyr: no machine controls; machines: 10 from the DYR file, 0 default", read


@pytest.mark.slow
def test_a_command_on_ieee39_shows_its_data_notice_without_a_python_source_line(tmp_path):
    import subprocess
    import sys

    cmd = [
        sys.executable,
        "-m",
        "wind_grid_envs.sim.cli",
        "run",
        "ieee39",
        "--tf",
        "0.02",
        "--out",
        str(tmp_path / "t"),
    ]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert "wind-grid-sim: warning: case 'ieee39': genrou" in out.stderr
    assert "UserWarning" not in out.stderr and "warnings.warn" not in out.stderr, out.stderr
