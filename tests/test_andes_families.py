"""More exciter and governor families against ANDES 2.0: Kundur's system with each model (ANDES's cases of the same
names) and the IEEE 14-bus system (ANDES's ieee14_full), a three-phase fault at bus 8 (bus 4 on the 14-bus system;
1.0-1.1 s, x = 1e-4 pu) simulated at h = 2 ms, the electromechanical modes and the power flow. The references
(tests/data) are ANDES 2.0.0 runs with its implicit trapezoid at 2 ms, sampled every 10 ms; ANDES inserts samples
at the event times, so the comparison leaves out the samples within 11 ms of 1.0 s and 1.1 s."""

import numpy as np
import pytest
from conftest import read_csv

from wind_grid_envs.sim import BusFault, Simulation, build_system
from wind_grid_envs.sim.case import load_case
from wind_grid_envs.sim.models.exciters import ESST3A_ALGEBRAIC_S
from wind_grid_envs.sim.studies.modal import modal_analysis

SPEED_TOL_PU = 2e-4
VOLTAGE_TOL_PU = 0.02
FREQ_TOL_REL = 0.02
DAMPING_TOL = 0.005  # 0.5 percentage points
#: case -> (fault bus, our state count, ANDES's case). Every state of ours is one of ANDES's; ANDES has one more per
#: ESST3A whose inner loop we take at its quasi-steady state (models/exciters.py), each an eigenvalue faster than
#: -1/1 ms. ieee14 is ANDES's ieee14_full (GENROU, TGOV1, EXST1, ESST3A with TA = 0, BusFreq, shunts)
CASES = {
    "kundur_sexs": (8, 40, "kundur_sexs"),
    "kundur_exst1": (8, 48, "kundur_exst1"),
    "kundur_esdc2a": (8, 52, "kundur_esdc2a"),
    "kundur_esst3a": (8, 44, "kundur_esst3a"),
    "kundur_ieeeg1": (8, 62, "kundur_ieeeg1"),
    "ieee14": (4, 62, "ieee14_full"),
}


def _reference(case: str, bus: int):
    return read_csv(f"traj_{CASES[case][2]}_fault{bus}_10ms.csv")


@pytest.mark.parametrize("case", sorted(CASES))
def test_bus_fault_matches_andes_in_speed_and_every_bus_voltage(case):
    bus, _, _ = CASES[case]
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
    _, n_states, andes = CASES[case]
    ref = read_csv(f"{andes}_eigenvalues.csv")
    lam_ref = ref["re"] + 1j * ref["im"]
    ours = modal_analysis(build_system(case))
    assert len(ours.eigenvalues) == n_states <= len(lam_ref)
    fast = np.sort(lam_ref.real)[: len(lam_ref) - n_states]  # ANDES's algebraic-here inner loops
    assert np.all(fast < -1.0 / ESST3A_ALGEBRAIC_S)

    def modes(lam):
        f = np.abs(lam.imag) / (2 * np.pi)
        keep = (lam.imag > 0) & (f > 0.2) & (f < 3.0)
        return sorted(zip(f[keep], -lam.real[keep] / np.abs(lam[keep]), strict=True))

    ref_modes, our_modes = modes(lam_ref), modes(ours.eigenvalues)
    # Kundur: the inter-area mode, the two local modes (and ESDC2A's four exciter modes near 1.7 Hz, 78 %
    # damped); IEEE 14: four modes, 0.95-1.23 Hz
    assert len(ref_modes) == len(our_modes) >= 3
    for (f, z), (f_ref, z_ref) in zip(our_modes, ref_modes, strict=True):
        assert abs(f - f_ref) / f_ref < FREQ_TOL_REL
        assert abs(z - z_ref) < DAMPING_TOL


#: a DYR record of each new exciter, its table, the columns its CONs fill (PSS/E order) and a state of its model
DYR_RECORDS = {
    "SEXS": ("sexs", "0.1 10.0 100.0 0.05 -10.0 10.0", ("TATB", "TB", "K", "TE", "EMIN", "EMAX"), "sexs_efd"),
    "ESDC2A": ("esdc2a", "0.01 80.0 0.04 1.0 1.0 7.3 -7.3 1.0 0.8 0.1 1.0 0.0 0.0 0.0 1.0 1.0",
               ("TR", "KA", "TA", "TB", "TC", "VRMAX", "VRMIN", "KE", "TE", "KF", "TF1"), "esdc2a_la"),
    "EXST1": ("exst1", "0.02 0.2 0.0 1.0 1.0 50.0 0.05 8.0 -3.0 0.2 0.1 1.0",
              ("TR", "VIMAX", "VIMIN", "TC", "TB", "KA", "TA", "VRMAX", "VRMIN", "KC", "KF", "TF"), "exst1_lr"),
    "ESST3A": ("esst3a", "0.02 0.2 -0.2 8.0 1.0 5.0 20.0 0.0 99.0 -99.0 1.0 3.67 0.435 5.48 0.01 0.0098 3.86 3.33 "
               "0.4 99.0 0.0", ("TR", "VIMAX", "VIMIN", "KM", "TC", "TB", "KA", "TA", "VRMAX", "VRMIN", "KG", "KP"),
               "esst3a_vm"),
    "IEEEG1": ("ieeeg1", "0 0 20.0 1.0 2.0 0.1 0.1 -0.1 1.0 0.0 0.4 0.4 0.0 10.0 0.6 0.0 0.05 0.0 0.0 0.1 0.0 0.0",
               (), "ieeeg1_p"),
}  # fmt: skip


@pytest.mark.parametrize("model", sorted(DYR_RECORDS))
def test_dyr_importer_reads_each_new_exciter_into_its_table(tmp_path, model):
    """A record of the model replaces the machine's IEEEX1 (a governor: its TGOV1) in the 39-bus DYR file: the case
    gets a row of its table with the record's values in PSS/E order, and initialises."""
    from test_importers import DYR, RAW

    table, cons, cols, state = DYR_RECORDS[model]
    replaced = "30 'TGOV1'" if table == "ieeeg1" else "30 'IEEEX1'"  # the machine's governor or exciter
    lines = [ln for ln in DYR.read_text().splitlines() if not ln.startswith(replaced)]
    lines.append(f"30 '{model}' 1 {cons} /")
    (tmp_path / "sx.raw").write_text(RAW.read_text())
    (tmp_path / "sx.dyr").write_text("\n".join(lines) + "\n")
    case = load_case(tmp_path / "sx.raw")
    tb = case[table]
    assert len(tb) == 1 and int(tb["machine"][0]) == int(tb["id"][0])
    values = [float(v) for v in cons.split()]
    assert [float(tb[c][0]) for c in cols] == values[: len(cols)]
    if model == "IEEEG1":  # after the ICONs JBUS = 0 (no second machine) and M: K .. K8, on MBASE
        assert [float(tb[c][0]) for c in ("K", "T1", "T2", "T3", "UO", "UC", "PMAX")] == values[2:9]
        assert int(tb["syn2"][0]) == 0 and float(tb["Tn"][0]) == float(
            case["genrou"]["sn_mva"][list(case["genrou"]["id"]).index(int(tb["machine"][0]))]
        )
    if model == "ESST3A":  # KI and XL move to the system-base current: times SBASE / MBASE
        sn = float(case["genrou"]["sn_mva"][list(case["genrou"]["id"]).index(int(tb["machine"][0]))])
        assert float(tb["KI"][0]) == pytest.approx(0.435 * case.base_mva / sn)
        assert float(tb["XL"][0]) == pytest.approx(0.0098 * case.base_mva / sn)
    system = build_system(case)
    assert any(n.startswith(f"{state}_G") for n in system.state_names)


@pytest.mark.parametrize("case", sorted(CASES))
def test_power_flow_matches_andes(case):
    ref = read_csv(f"{CASES[case][2]}_pflow_bus.csv")
    system = build_system(case)
    names = ref.dtype.names
    for row in ref:
        b = system.bus_pos[int(row[names[0]])]
        v = system.pf.v[b]
        assert abs(abs(v) - row[names[1]]) < 1e-6
        assert abs(np.angle(v) - row[names[2]]) < 1e-6
