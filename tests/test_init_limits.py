"""Power flow before dynamics: the power flow needs no dynamic model, and a control limit the dispatch sits on
starts at that limit, while one the dispatch lies beyond names the device and the amount."""

from __future__ import annotations

import copy
import tomllib
import warnings

import numpy as np
import pytest

from wind_grid_envs.sim import InitError, build_system
from wind_grid_envs.sim.case import CASES_DIR, parse_case
from wind_grid_envs.sim.cli import main
from wind_grid_envs.sim.models.governors import GP_VMIN, INIT_LIMIT_TOL_PU
from wind_grid_envs.sim.models.layout import MP_TM0
from wind_grid_envs.sim.system import power_flow

RAW = tomllib.loads((CASES_DIR / "kundur_andes.toml").read_text())


@pytest.fixture(scope="module")
def reference():
    system = build_system(parse_case(copy.deepcopy(RAW)))
    k = system.machine_ids.index(2)
    ps = float(system.case["genrou"]["sn_mva"][k]) / system.case.base_mva
    return system, k, system.machine_params[k, MP_TM0] / ps  # machine 2's torque, pu of its base


def _with_vmin(vmin: float):
    raw = copy.deepcopy(RAW)
    cols = raw["tgov1"]["columns"]
    row = next(r for r in raw["tgov1"]["rows"] if r[cols.index("machine")] == 2)
    row[cols.index("VMIN")] = vmin
    return parse_case(raw)


def test_a_limit_the_dispatch_sits_on_starts_at_the_limit(reference):
    system, k, tm0 = reference
    case = _with_vmin(tm0 + 0.2 * INIT_LIMIT_TOL_PU)
    with pytest.warns(UserWarning, match=r"machine 2: TGOV1 initial valve position .* beyond VMIN .*starts at its"):
        moved = build_system(case)  # (its x0 passes the equilibrium check)
    ps = float(case["genrou"]["sn_mva"][k]) / case.base_mva
    assert moved.governor_params[k, GP_VMIN] == moved.machine_params[k, MP_TM0]
    assert moved.governor_params[k, GP_VMIN] / ps == pytest.approx(tm0, abs=1e-12)
    assert np.max(np.abs(moved.derivs(moved.x0))) < 1e-8


def test_a_dispatch_beyond_a_limit_names_the_device_and_the_amount_and_pflow_still_solves(reference, capsys, tmp_path):
    system, _, tm0 = reference
    case = _with_vmin(tm0 + 0.05)
    with pytest.raises(InitError, match=r"machine 2: TGOV1 initial valve position .* is 0\.05 pu beyond VMIN"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            build_system(case)
    pf = power_flow(case)  # no dynamic model initialised
    assert np.array_equal(pf.v, system.pf.v)
    path = tmp_path / "vmin.toml"
    text = (CASES_DIR / "kundur_andes.toml").read_text()
    old = "  [2, 2, 0.05, 33.0, 0.4, 0.49, 2.1, 7.0, 0.0],"
    assert old in text
    path.write_text(text.replace(old, old.replace("0.4,", f"{float(tm0) + 0.05!r},")))
    assert main(["pflow", str(path)]) == 0
    assert "converged" in capsys.readouterr().out
