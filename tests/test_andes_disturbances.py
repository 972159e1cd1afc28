"""kundur_andes against ANDES 2.0 for faults and line trips across the network (tests/data/andes_kundur_full_*.csv,
made by benchmarks/studies/andes_references.py), with uniform steps and with the step schedule."""

import pytest
from conftest import read_csv

from benchmarks.studies.andes_references import DISTURBANCES
from benchmarks.studies.validation_vs_andes import disturbance_errors
from wind_grid_envs.sim.engine.simulation import DEFAULT_STEP_S

SPEED_TOL_PU = 2e-4
TIE_TOL_FRACTION_OF_RANGE = 0.02
CASES = [name for name in DISTURBANCES if name != "fault8_check"]


@pytest.mark.parametrize("h, coarse", [(0.002, 1), (DEFAULT_STEP_S, 1), (0.002, 5)])
@pytest.mark.parametrize("name", CASES)
def test_speeds_and_tie_power_match_andes_for_a_disturbance_anywhere(andes_system, name, h, coarse):
    """The comparison of benchmarks/studies/validation_vs_andes.py (which tabulates it for the Validation page):
    every sample but the switching instants; a run that loses stability raises."""
    ref = read_csv(f"andes_kundur_full_{name}.csv")
    worst_speed, tie_err = disturbance_errors(andes_system, *DISTURBANCES[name], ref, h, coarse)
    print(f"{name} h={h} x{coarse}: max |d omega| = {worst_speed:.2e} pu, max |d P_tie| = {tie_err:.3%} of range")
    assert worst_speed < SPEED_TOL_PU
    assert tie_err < TIE_TOL_FRACTION_OF_RANGE
