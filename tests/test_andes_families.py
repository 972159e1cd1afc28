"""More exciter and governor families against ANDES 2.0: Kundur's system with each model (ANDES's cases of the same
names), a three-phase fault at bus 8 (1.0-1.1 s, x = 1e-4 pu) simulated at h = 2 ms, and the electromechanical
modes. The references (tests/data) are ANDES 2.0.0 runs with its implicit trapezoid at 2 ms, sampled every 10 ms;
ANDES inserts samples at the event times, so the comparison leaves out the samples within 11 ms of 1.0 s and
1.1 s."""

import numpy as np
import pytest
from conftest import read_csv

from wind_grid_envs.sim import BusFault, Simulation, build_system
from wind_grid_envs.sim.case import load_case
from wind_grid_envs.sim.studies.modal import modal_analysis

SPEED_TOL_PU = 2e-4
VOLTAGE_TOL_PU = 0.02
FREQ_TOL_REL = 0.02
DAMPING_TOL = 0.005  # 0.5 percentage points
#: case -> (fault bus, the ANDES state count: every state of ours a model uses is one of ANDES's)
CASES = {"kundur_sexs": (8, 40)}


def _reference(case: str, bus: int):
    return read_csv(f"traj_{case}_fault{bus}_10ms.csv")


@pytest.mark.parametrize("case", sorted(CASES))
def test_bus_fault_matches_andes_in_speed_and_every_bus_voltage(case):
    bus, _ = CASES[case]
    ref = _reference(case, bus)
    sim = Simulation(build_system(case), events=[BusFault(bus, 1.0, 1.1, r=0.0, x=1e-4)], h=0.002)
    cols = sim.run(tf=10.0, t_eval=ref["t"]).columns()
    assert sim.stable[0]
    away = (np.abs(ref["t"] - 1.0) > 0.011) & (np.abs(ref["t"] - 1.1) > 0.011)
    speeds = [k for k in ref.dtype.names if k.startswith("omega_")]
    volts = [k for k in ref.dtype.names if k.startswith("V_B")]
    assert speeds and volts
    worst_speed = max(np.max(np.abs(cols[k] - ref[k])[away]) for k in speeds)
    worst_v = max(np.max(np.abs(cols[k] - ref[k])[away]) for k in volts)
    print(f"{case}: max |d omega| {worst_speed:.2e} pu, max |d V| {worst_v:.2e} pu")
    assert worst_speed < SPEED_TOL_PU
    assert worst_v < VOLTAGE_TOL_PU


@pytest.mark.parametrize("case", sorted(CASES))
def test_electromechanical_modes_match_andes_eigenvalues(case):
    _, n_states = CASES[case]
    ref = read_csv(f"{case}_eigenvalues.csv")
    lam_ref = ref["re"] + 1j * ref["im"]
    ours = modal_analysis(build_system(case))
    assert len(ours.eigenvalues) == len(lam_ref) == n_states

    def modes(lam):
        f = np.abs(lam.imag) / (2 * np.pi)
        keep = (lam.imag > 0) & (f > 0.2) & (f < 3.0)
        return sorted(zip(f[keep], -lam.real[keep] / np.abs(lam[keep]), strict=True))

    ref_modes, our_modes = modes(lam_ref), modes(ours.eigenvalues)
    assert len(ref_modes) == len(our_modes) == 3  # the inter-area mode and the two local modes
    for (f, z), (f_ref, z_ref) in zip(our_modes, ref_modes, strict=True):
        assert abs(f - f_ref) / f_ref < FREQ_TOL_REL
        assert abs(z - z_ref) < DAMPING_TOL


def test_dyr_importer_reads_sexs_into_its_table(tmp_path):
    """A SEXS record (PSS/E CONs TA/TB, TB, K, TE, EMIN, EMAX) replaces a machine's IEEEX1: the case gets a
    [sexs] row with those values and initialises."""
    from test_importers import DYR, RAW

    lines = [ln for ln in DYR.read_text().splitlines() if not ln.startswith("30 'IEEEX1'")]
    lines.append("30 'SEXS' 1 0.1 10.0 100.0 0.05 -10.0 10.0 /")
    (tmp_path / "sx.raw").write_text(RAW.read_text())
    (tmp_path / "sx.dyr").write_text("\n".join(lines) + "\n")
    case = load_case(tmp_path / "sx.raw")
    sexs = case["sexs"]
    assert len(sexs) == 1 and int(sexs["machine"][0]) == int(sexs["id"][0])
    assert [float(sexs[c][0]) for c in ("TATB", "TB", "K", "TE", "EMIN", "EMAX")] == [0.1, 10.0, 100.0, 0.05, -10.0,
                                                                                        10.0]  # fmt: skip
    system = build_system(case)
    assert any(n.startswith("sexs_efd_G") for n in system.state_names)


@pytest.mark.parametrize("case", sorted(CASES))
def test_power_flow_matches_andes(case):
    ref = read_csv(f"{case}_pflow_bus.csv")
    system = build_system(case)
    names = ref.dtype.names
    for row in ref:
        b = system.bus_pos[int(row[names[0]])]
        v = system.pf.v[b]
        assert abs(abs(v) - row[names[1]]) < 1e-6
        assert abs(np.angle(v) - row[names[2]]) < 1e-6
