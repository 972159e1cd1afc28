"""kundur_andes against ANDES 2.0 for faults and line trips across the network (tests/data/andes_kundur_full_*.csv,
made by benchmarks/studies/andes_references.py), with uniform steps and with the step schedule."""

import numpy as np
import pytest
from conftest import read_csv

from benchmarks.studies.andes_references import DISTURBANCES
from wind_grid_envs.sim import BusFault, LineTrip, Simulation
from wind_grid_envs.sim.engine.simulation import DEFAULT_STEP_S

SPEED_TOL_PU = 2e-4
TIE_TOL_FRACTION_OF_RANGE = 0.02
CASES = [name for name in DISTURBANCES if name != "fault8_check"]


def _events(name: str) -> list:
    faults, trips = DISTURBANCES[name]
    ev = [BusFault(bus, t_on, t_off, r=rf, x=xf) for bus, t_on, t_off, rf, xf in faults]
    return ev + [LineTrip(line, t) for line, t in trips]


@pytest.mark.parametrize("h, coarse", [(0.002, 1), (DEFAULT_STEP_S, 1), (0.002, 5)])
@pytest.mark.parametrize("name", CASES)
def test_speeds_and_tie_power_match_andes_for_a_disturbance_anywhere(andes_system, name, h, coarse):
    ref = read_csv(f"andes_kundur_full_{name}.csv")
    sim = Simulation(andes_system, events=_events(name), h=h, coarse_step_multiple=coarse, event_window_s=0.1)
    cols = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"]).columns()
    assert sim.stable[0]
    # ANDES saves the sample at a switching instant after the switching, this engine before it: skip those
    switching = np.array([e for f in DISTURBANCES[name][0] for e in f[1:3]] + [t for _, t in DISTURBANCES[name][1]])
    keep = np.min(np.abs(ref["t"][:, None] - switching[None, :]), axis=1) > 1e-6
    worst_speed = max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])[keep]) for i in range(1, 5))
    tie = ref["P_tie_area1to2_total"]
    tie_err = np.max(np.abs(cols["P_tie_area1to2_total"] - tie)[keep]) / np.ptp(tie)
    print(f"{name} h={h} x{coarse}: max |d omega| = {worst_speed:.2e} pu, max |d P_tie| = {tie_err:.3%} of range")
    assert worst_speed < SPEED_TOL_PU
    assert tie_err < TIE_TOL_FRACTION_OF_RANGE
