"""Shared fixtures. Reference data live in tests/data (ANDES 2.0.0 runs; ANDES 2.0 numbers)."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
import readme_commands

from wind_grid_envs.sim import build_system

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session", autouse=True)
def sb3_logs_in_pytest_tmp(tmp_path_factory):
    """SB3 models learning without a logger of their own log to ``$SB3_LOGDIR``, else to a new, empty
    ``/tmp/SB3-<time>`` folder each: point it into pytest's temporary tree (cleaned by pytest), for this process
    and the subprocesses the tests start."""
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3_logs"))
    return Path(os.environ["SB3_LOGDIR"])


@pytest.fixture(scope="session")
def quick_comparison(tmp_path_factory):
    """The README's full comparison (Results) in its ``--quick`` form, run once through the shell in a fresh
    folder: (its ``bench_full`` output folder, the completed process). tests/test_bench.py checks the outputs,
    tests/test_readme.py that the command ran."""
    cwd = tmp_path_factory.mktemp("results_command")
    cmd = readme_commands.quick_form(readme_commands.RESULTS_COMMAND)
    proc = subprocess.run(["bash", "-c", cmd], cwd=cwd, capture_output=True, text=True, timeout=1200)
    return cwd / "bench_full", proc


def read_csv(name: str) -> np.ndarray:
    return np.genfromtxt(DATA / name, delimiter=",", names=True, dtype=None, encoding="utf-8")


@pytest.fixture(scope="session")
def andes_system():
    return build_system("kundur_andes")


@pytest.fixture(scope="session")
def book_system():
    return build_system("kundur_book")


@pytest.fixture(scope="session")
def fault8_reference():
    return read_csv("traj_kundur_full_fault8_h0.002.csv")


def pypower_case(case, extra_pq=None):
    """The same network data in PYPOWER's format (version 2 case dict); ``extra_pq``: {bus id: S injection, pu}."""
    bus_ids = [int(b) for b in case["bus"]["id"]]
    kind = {int(b): 1 for b in bus_ids}
    gen = case["generator"]
    for i in range(len(gen)):
        kind[int(gen["bus"][i])] = 3 if gen["kind"][i] == "slack" else 2
    pd = dict.fromkeys(bus_ids, 0.0)
    qd = dict.fromkeys(bus_ids, 0.0)
    ld = case["load"]
    for i in range(len(ld)):
        pd[int(ld["bus"][i])] += ld["p_pu"][i] * case.base_mva
        qd[int(ld["bus"][i])] += ld["q_pu"][i] * case.base_mva
    for b, sinj in (extra_pq or {}).items():
        pd[b] -= sinj.real * case.base_mva
        qd[b] -= sinj.imag * case.base_mva
    gs = dict.fromkeys(bus_ids, 0.0)
    bs = dict.fromkeys(bus_ids, 0.0)
    if case.has("shunt"):
        sh = case["shunt"]
        for i in range(len(sh)):
            gs[int(sh["bus"][i])] += sh["g_pu"][i] * case.base_mva
            bs[int(sh["bus"][i])] += sh["b_pu"][i] * case.base_mva
    va0 = {int(g["bus"]): np.degrees(g["angle_rad"]) for g in (gen.row(i) for i in range(len(gen)))}
    vg = {int(gen["bus"][i]): gen["v_pu"][i] for i in range(len(gen))}
    bus = np.array(
        [
            [b, kind[b], pd[b], qd[b], gs[b], bs[b], 1, vg.get(b, 1.0), va0.get(b, 0.0), 230, 1, 1.1, 0.9]
            for b in bus_ids
        ],
        float,
    )
    gens = np.array(
        [
            [gen["bus"][i], gen["p_pu"][i] * case.base_mva, 0, 9999, -9999, gen["v_pu"][i], 100, 1, 9999, -9999]
            + [0] * 11
            for i in range(len(gen))
        ],
        float,
    )
    br = []
    for t in ("line", "transformer"):
        if case.has(t):
            tb = case[t]
            for i in range(len(tb)):
                b = tb["b_pu"][i] if "b_pu" in tb.columns else 0.0
                ratio = 0.0 if t == "line" and tb["tap"][i] == 1.0 else tb["tap"][i]
                br.append(
                    [
                        tb["from_bus"][i],
                        tb["to_bus"][i],
                        tb["r_pu"][i],
                        tb["x_pu"][i],
                        b,
                        0,
                        0,
                        0,
                        ratio,
                        tb["phase_deg"][i],
                        int(tb["in_service"][i]),
                        -360,
                        360,
                    ]
                )
    return {"version": "2", "baseMVA": case.base_mva, "bus": bus, "gen": gens, "branch": np.array(br, float)}
