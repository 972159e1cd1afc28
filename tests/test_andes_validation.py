"""Time-domain and modal validation of kundur_andes against ANDES 2.0 (tests/data, ANDES 2.0.0 runs)."""

import numpy as np
import pytest
from conftest import read_csv

from wind_grid_envs.sim import BusFault, Simulation
from wind_grid_envs.sim.engine.simulation import DEFAULT_STEP_S
from wind_grid_envs.sim.studies.modal import modal_analysis

SPEED_TOL_PU = 2e-4
TIE_TOL_FRACTION_OF_RANGE = 0.02


@pytest.mark.parametrize("h, coarse", [(0.002, 1), (DEFAULT_STEP_S, 1), (0.002, 5)])
def test_bus8_fault_speeds_and_tie_power_match_andes_at_every_sample(andes_system, fault8_reference, h, coarse):
    """Uniform steps, and the step schedule (``coarse`` x h outside 0.1 s after each event)."""
    ref = fault8_reference
    sim = Simulation(andes_system, events=[BusFault(8, 1.0, 1.1, r=0.0, x=1e-4)], h=h, coarse_step_multiple=coarse,
                     event_window_s=0.1)  # fmt: skip
    cols = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"]).columns()
    assert sim.stable[0]
    worst_speed = max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])) for i in range(1, 5))
    tie = ref["P_tie_area1to2_total"]
    tie_err = np.max(np.abs(cols["P_tie_area1to2_total"] - tie)) / (tie.max() - tie.min())
    print(f"h={h} x{coarse}: max |d omega| = {worst_speed:.2e} pu, max |d P_tie| = {tie_err * 100:.3f} % of range")
    assert worst_speed < SPEED_TOL_PU
    assert tie_err < TIE_TOL_FRACTION_OF_RANGE
    # the per-line tie flows and the fault-bus voltage dip are right too
    assert np.max(np.abs(cols["P_Line_4_7to8"] - ref["P_Line_4_7to8"])) < TIE_TOL_FRACTION_OF_RANGE * np.ptp(tie)
    during = (ref["t"] > 1.0) & (ref["t"] < 1.1)
    assert np.max(np.abs(cols["V_B8"][during] - ref["V_B8"][during])) < 1e-3


def test_kundur_andes_modes_match_andes_eigenvalues(andes_system):
    ref = read_csv("kundur_full_eigenvalues.csv")
    ours = modal_analysis(andes_system)
    assert len(ours.eigenvalues) == len(ref) == 52
    osc = ours.oscillatory(0.5)
    ref_osc = ref[(ref["imag"] > 0) & (ref["freq_hz"] > 0.5)]
    assert len(osc) == len(ref_osc) == 3  # inter-area and two local modes
    for r in ref_osc:
        i = osc[np.argmin(np.abs(ours.freq_hz[osc] - r["freq_hz"]))]
        assert abs(ours.freq_hz[i] - r["freq_hz"]) / r["freq_hz"] < 0.02
        assert abs(ours.damping_ratio[i] - r["damping_ratio"]) < 0.005
    inter = osc[0]
    assert abs(ours.freq_hz[inter] - 0.647) < 0.01 and abs(ours.damping_ratio[inter] - 0.0343) < 0.005
    # every eigenvalue with a non-trivial imaginary part has an ANDES partner within 2 %
    for lam in ours.eigenvalues[ours.eigenvalues.imag > 0.05]:
        ref_lam = ref["real"] + 1j * ref["imag"]
        assert np.min(np.abs(ref_lam - lam)) / abs(lam) < 0.02


def test_kundur_andes_inter_area_mode_shape_is_area1_against_area2(andes_system):
    modes = modal_analysis(andes_system)
    inter = modes.oscillatory(0.5)[0]
    shape = modes.speed_shape(inter)
    ang = np.degrees(np.angle(shape))
    # ANDES: G4 1 at 0 deg, G3 0.83 at -1 deg, G1 0.58 at -171 deg, G2 0.42 at -169 deg
    assert np.allclose(np.abs(shape), [0.58, 0.42, 0.83, 1.0], atol=0.03)
    assert abs(ang[2]) < 5 and abs(abs(ang[0]) - 171) < 5 and abs(abs(ang[1]) - 169) < 5
