"""The IEEE 39-bus case and its families (IEEEX1, TGOV1N, IEEEST, BusFreq) against ANDES 2.0.

References (tests/data, ANDES 2.0.0 runs): ``ieee39/`` (ieee39_full: power flow, eigenvalues,
the bus-16 fault at h = 2 ms, sampled every 10 ms) and ``kundur_ieeest`` (one IEEEST with every filter stage
active, on G1 of kundur_full, and a BusFreq: the bus-8 fault at h = 2 ms and its 61 eigenvalues)."""

import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import read_csv

import wind_grid_envs.cases as cases_pkg
from wind_grid_envs.sim import BusFault, Simulation, build_system
from wind_grid_envs.sim.case import CaseError, parse_case
from wind_grid_envs.sim.cli import main
from wind_grid_envs.sim.models.exciters import (
    ET_IEEEX1,
    EX_LA,
    EX_VP,
)
from wind_grid_envs.sim.models.layout import (
    MC_EXC,
    control_state,
)
from wind_grid_envs.sim.models.pss import (
    PT_IEEEST,
)
from wind_grid_envs.sim.network.events import EventError, GenTrip, parse_gen_trip_spec
from wind_grid_envs.sim.studies.modal import modal_analysis

SPEED_TOL_PU = 2e-4
VOLTAGE_TOL_PU = 0.02
FAULT16 = [BusFault(16, 1.0, 1.1, r=0.0, x=1e-4)]


@pytest.fixture(scope="module")
def ieee39():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the published xl > xd2 (checked below)
        return build_system("ieee39")


@pytest.fixture(scope="module")
def fault16(ieee39):
    ref = read_csv("traj_ieee39_fault16_10ms.csv")
    sim = Simulation(ieee39, events=FAULT16, h=0.002)
    tr = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"])
    assert sim.stable[0], sim.status_text()
    return ref, tr


def test_ieee39_power_flow_matches_andes_within_1e6(ieee39):
    ref = read_csv("ieee39_full_pflow_bus.csv")
    v = np.array([ieee39.pf.v[ieee39.bus_pos[int(i)]] for i in ref["idx"]])
    assert np.max(np.abs(np.abs(v) - ref["v"])) < 1e-6
    assert np.max(np.abs(np.angle(v) - ref["a"])) < 1e-6


def test_ieee39_has_andes_families_and_warns_of_the_published_leakage_reactance():
    from wind_grid_envs.sim.models import synchronous

    synchronous._XL_WARNED.discard("ieee39")  # warned once per process: forget this process's warning
    with pytest.warns(UserWarning, match="xl is not below xd2"):
        s = build_system("ieee39")
    assert (s.etype == ET_IEEEX1).all() and (s.ptype == PT_IEEEST).all()
    assert len(s.ieeest_ids) == len(s.busfreq_ids) == len(s.machine_ids) == 10
    assert len(s.branches.ids) == 46 and s.branches.ids[0] == "Line_1" and s.branches.ids[-1] == "Line_46"
    # TR = 0 and TB = 0: no sensing-lag and no lead-lag state; the IEEEST keeps its T4 lag and its washout
    assert int(s.state_mask.sum()) == 10 * (6 + 3 + 2) + 10 * 2 + 10 * 2


def test_ieee39_bus16_fault_speeds_and_bus_voltages_match_andes_at_every_sample(ieee39, fault16):
    ref, tr = fault16
    cols = tr.columns()
    worst = max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])) for i in range(1, 11))
    v = np.abs(tr.bus_voltages())
    dv = max(np.max(np.abs(v[:, ieee39.bus_pos[b]] - ref[f"V_B{b}"])) for b in ieee39.bus_ids)
    print(f"ieee39 bus-16 fault: max |d omega| = {worst:.2e} pu, max |d V| = {dv:.4f} pu")
    assert worst < SPEED_TOL_PU
    assert dv < VOLTAGE_TOL_PU
    # the fault itself: the faulted bus at ANDES's depth while it is on
    on = (ref["t"] > 1.0) & (ref["t"] < 1.1)
    assert np.max(np.abs(v[on, ieee39.bus_pos[16]] - ref["V_B16"][on])) < 1e-3


def test_ieee39_electromechanical_modes_match_andes(ieee39):
    """Every ANDES mode above 0.5 Hz with under 30 % damping (the nine electromechanical modes) has ours within
    2 % in frequency and 0.5 points in damping."""
    ref = read_csv("ieee39_full_eigenvalues.csv")
    ours = modal_analysis(ieee39)
    osc = ours.oscillatory(0.5)
    em = ref[(ref["imag"] > 0) & (ref["freq_hz"] > 0.5) & (ref["damping_pct"] < 30)]
    assert len(em) == 9
    for r in em:
        i = osc[np.argmin(np.abs(ours.freq_hz[osc] - r["freq_hz"]))]
        assert abs(ours.freq_hz[i] - r["freq_hz"]) / r["freq_hz"] < 0.02
        assert abs(ours.damping_ratio[i] * 100 - r["damping_pct"]) < 0.5
    # the issue's three: 0.639 Hz at 18.8 %, 0.962 Hz at 18.3 %, 1.114 Hz at 20.6 %
    for f, z in ((0.639, 18.8), (0.962, 18.3), (1.114, 20.6)):
        i = osc[np.argmin(np.abs(ours.freq_hz[osc] - f))]
        assert abs(ours.freq_hz[i] - f) / f < 0.02 and abs(ours.damping_ratio[i] * 100 - z) < 0.5


def test_ieeex1_regulator_and_ieeest_output_follow_andes_through_the_fault(ieee39):
    """IEEEX1's regulator output VR, exciter voltage and the IEEEST output of G6 and G7 against ANDES's own
    (tests/data/andes_ieee39_fault16_controls.csv, tools/andes_ieee39_exciter_reference.py). VR is held at the
    plain VRMAX while the fault depresses Vt: ANDES declares VRMAX Vt but computes VRMAX (G6: 5.0 at Vt = 0.59).
    Off its limit VR is KA (40 for G7) times a small error, so the field voltage vp is compared over the run
    (VR itself was measured within 2.1 % of its range, vp within 1.0 % (G6) and 2.7 % (G7), the PSS output within
    0.08 %; the speeds, which these drive, within 8e-6 pu)."""
    ref = read_csv("andes_ieee39_fault16_controls.csv")
    sim = Simulation(ieee39, events=FAULT16, h=0.002)
    tr = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"])
    cols = tr.columns()
    vmax = ieee39.exciter_params[:, 9]  # EP_VRMAX
    for k in (5, 6):
        g = f"G{k + 1}"
        oe = control_state(ieee39.fam, ieee39.mctl, k, MC_EXC)  # its exciter's first state
        assert ieee39.state_names[oe + EX_LA] == f"ieeex1_la_{g}"
        la = tr.x[0, :, oe + EX_LA]
        vp = tr.x[0, :, oe + EX_VP]
        on = (ref["t"] > 1.03) & (ref["t"] < 1.1)
        assert np.allclose(ref[f"LA_y_{g}"][on], vmax[k]) and np.allclose(la[on], vmax[k])  # at VRMAX
        assert np.max(ref[f"LS_y_{g}"][on]) < 0.75  # while Vt is below 0.75: VRMAX Vt would be below VRMAX
        assert np.max(np.abs(vp - ref[f"vp_{g}"])) < 0.05 * np.ptp(ref[f"vp_{g}"])  # measured 1.0 %, 2.7 %
        assert np.max(np.abs(cols[f"vsout_IEEEST{k + 1}"] - ref[f"vsout_{g}"])) < 0.01 * np.ptp(ref[f"vsout_{g}"])


@pytest.fixture(scope="module")
def kundur_ieeest():
    return build_system("kundur_andes", variant="ieeest")


def test_ieeest_with_every_filter_stage_matches_andes_on_kundur(kundur_ieeest):
    """kundur_ieeest: MODE 1 (speed), A1..A6 = T1..T6 = 1, KS = 1, limits 0.2, VCU/VCL 1.2/0.8, and ANDES's BusFreq
    at bus 1; the bus-8 fault at h = 2 ms."""
    ref = read_csv("traj_kundur_ieeest_fault8_h0.002.csv")
    sim = Simulation(kundur_ieeest, events=[BusFault(8, 1.0, 1.1, r=0.0, x=1e-4)], h=0.002)
    cols = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"]).columns()
    assert max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])) for i in range(1, 5)) < SPEED_TOL_PU
    assert np.max(np.abs(cols["sig_IEEEST1"] - ref["sig_IEEEST1"])) < SPEED_TOL_PU
    # the PSS output (range 3.6e-3 pu) within 3 % of its range, the measured frequency within 1e-4 pu
    assert np.max(np.abs(cols["vsout_IEEEST1"] - ref["vsout_IEEEST1"])) < 0.03 * np.ptp(ref["vsout_IEEEST1"])
    assert np.max(np.abs(cols["f_BusFreq_B1"] - ref["f_BusFreq_B1"])) < 1e-4


@pytest.mark.parametrize("mode, reference", [(1, "kundur_ieeest_eigenvalues.csv"),
                                             (2, "kundur_ieeest_mode2_eigenvalues.csv")])  # fmt: skip
def test_ieeest_and_busfreq_eigenvalues_match_andes_on_kundur(mode, reference, request):
    """All 61 eigenvalues, the IEEEST filter's (F1 -0.4249 +- j0.9121; F2 -0.5 +- j0.866) and BusFreq's included;
    MODE 1 (speed input) and MODE 2 (the BusFreq's frequency)."""
    system = request.getfixturevalue("kundur_ieeest" if mode == 1 else "kundur_ieeest_mode2")
    ref = read_csv(reference)
    lam_ref = ref["real"] + 1j * ref["imag"]
    ours = modal_analysis(system).eigenvalues
    assert len(ours) == len(lam_ref) == 61
    for lam in ours:
        assert np.min(np.abs(lam_ref - lam)) <= 1e-3 * max(1.0, abs(lam))


def _kundur_ieeest_raw(mode: int, busfreq: bool = True) -> dict:
    """The kundur_andes case text with variant ieeest's IEEEST at ``mode``, with or without its [busfreq] row."""
    raw = tomllib.loads((Path(cases_pkg.__file__).parent / "kundur_andes.toml").read_text())
    add = raw["variants"]["ieeest"]["add"]
    add["ieeest"]["rows"][0][add["ieeest"]["columns"].index("MODE")] = mode
    if not busfreq:
        del add["busfreq"]
    return raw


@pytest.fixture(scope="module")
def kundur_ieeest_mode2():
    return build_system(parse_case(_kundur_ieeest_raw(2), variant="ieeest"))


def test_ieeest_bus_frequency_input_mode2_matches_andes_on_kundur(kundur_ieeest_mode2):
    """kundur_ieeest with MODE 2: the PSS reads f - 1 of the BusFreq at bus 1 (Tf = 0.02 s, Tw = 0.1 s); ANDES 2.0
    reference from tools/andes_ieeest_mode2_reference.py, the bus-8 fault at h = 2 ms, 10 s."""
    ref = read_csv("traj_kundur_ieeest_mode2_fault8_h0.002.csv")
    sim = Simulation(kundur_ieeest_mode2, events=[BusFault(8, 1.0, 1.1, r=0.0, x=1e-4)], h=0.002)
    cols = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"]).columns()
    assert max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])) for i in range(1, 5)) < SPEED_TOL_PU
    assert max(np.max(np.abs(cols[f"V_B{i}"] - ref[f"V_B{i}"])) for i in range(1, 11)) < VOLTAGE_TOL_PU
    # its input is the measured frequency's deviation, as ANDES's sig
    assert np.max(np.abs(cols["f_BusFreq_B1"] - ref["f_BusFreq_B1"])) < 1e-4
    assert np.max(np.abs(cols["sig_IEEEST1"] - ref["sig_IEEEST1"])) < 1e-4
    assert np.max(np.abs(cols["sig_IEEEST1"] - (cols["f_BusFreq_B1"] - 1.0))) < 1e-12
    assert np.max(np.abs(cols["vsout_IEEEST1"] - ref["vsout_IEEEST1"])) < 0.03 * np.ptp(ref["vsout_IEEEST1"])


def test_ieeest_mode2_without_a_busfreq_gets_one_on_its_bus_as_andes_adds(kundur_ieeest_mode2):
    auto = build_system(parse_case(_kundur_ieeest_raw(2, busfreq=False), variant="ieeest"))
    assert auto.busfreq_ids == [1] and auto.state_names == kundur_ieeest_mode2.state_names
    assert np.array_equal(
        auto.busfreq_params, kundur_ieeest_mode2.busfreq_params
    )  # the table's defaults = ANDES's (0.02 s, 0.1 s)
    runs = [Simulation(s, events=[BusFault(8, 1.0, 1.1, r=0.0, x=1e-4)], h=0.002).run(tf=2.0) for s in
            (auto, kundur_ieeest_mode2)]  # fmt: skip
    assert np.array_equal(runs[0].x, runs[1].x)
    # a MODE-1 stabiliser adds none; a MODE-2 one naming a missing BusFreq is refused by name
    assert build_system(parse_case(_kundur_ieeest_raw(1, busfreq=False), variant="ieeest")).busfreq_ids == []
    raw = _kundur_ieeest_raw(2)
    add = raw["variants"]["ieeest"]["add"]["ieeest"]
    add["columns"].append("busf")
    add["rows"][0].append(7)
    with pytest.raises(CaseError, match="ieeest 1: busf 7 is not a \\[busfreq\\] id"):
        build_system(parse_case(raw, variant="ieeest"))


def test_a_linearisation_after_a_generator_trip_takes_the_machine_out_and_freezes_it():
    """linearise(events=[GenTrip], topology=1): f0 is dx/dt of the post-trip network with the machine's injection
    gone and its states frozen, as the simulation's first step computes it."""
    from wind_grid_envs.sim.studies.modal import linearise

    s = build_system("kundur_andes")
    ev = [GenTrip("GENROU_2", 0.0)]
    lm = linearise(s, events=ev, topology=1)
    sim = Simulation(s, events=ev, h=0.005)
    sim.advance(1e-8)
    slope = ((sim.x[0] - s.x0) / 1e-8)[lm.state_index]
    own = [i for i, n in enumerate(lm.state_names) if n.endswith("_G2")]
    assert np.all(lm.f0[own] == 0.0) and np.all(lm.a[own] == 0.0)
    assert np.max(np.abs(lm.f0 - slope)) < 1e-4  # was 82 (the machine still injecting its current)


def test_a_trajectory_and_a_measurement_plan_follow_set_events_as_they_should():
    """A recorded trajectory keeps the networks it was recorded in; the measurement plan takes the new ones."""
    from wind_grid_envs.sim.engine import kernel
    from wind_grid_envs.sim.network.events import LineTrip

    s = build_system("kundur_andes")
    sim = Simulation(s, events=[BusFault(8, 1.0, 1.1)], h=0.005)
    tr = sim.run(1.5, record_dt=0.05)
    v8 = tr.column("V_B8").copy()
    sim.set_events([BusFault(3, 1.0, 1.1), LineTrip("Line_4", 1.2)])
    assert np.array_equal(tr.column("V_B8"), v8)
    tie = s.tie_branches[0]
    sim = Simulation(s)
    sim.measurement_plan([[kernel.M_PBRANCH_FROM, tie, 0, 0]])
    sim.set_events([LineTrip(s.branches.ids[tie], 0.0)])
    sim.reset()
    sim.advance(0.0)
    assert sim.br_on.shape[1] == 2  # the plan's branch table has both networks (it kept the one: read past it)
    assert sim.measure()[0, 0] == 0.0  # the tripped tie carries nothing


@pytest.mark.parametrize(
    "column, value, message",
    [("MODE", 6, "MODE 6 is not supported"), ("T2", 0.0, "lead-lag 1 has T1 > 0 with T2 = 0"),
     ("machine", 7, "machine 7 is not a genrou/gencls id")],
)  # fmt: skip
def test_ieeest_bad_rows_are_refused_with_the_offending_field(column, value, message):
    raw = tomllib.loads((Path(cases_pkg.__file__).parent / "kundur_andes.toml").read_text())
    add = raw["variants"]["ieeest"]["add"]["ieeest"]
    add["rows"][0][add["columns"].index(column)] = value
    with pytest.raises(CaseError, match=message):
        build_system(parse_case(raw, variant="ieeest"))


def test_generator_trip_takes_the_machine_off_and_the_system_frequency_falls(ieee39):
    sim = Simulation(ieee39, events=[GenTrip("GENROU_9", 1.0)], h=0.002)
    tr = sim.run(tf=6.0, t_eval=np.arange(0.0, 6.0, 0.01))
    cols = tr.columns()
    assert sim.stable[0], sim.status_text()
    after = cols["t"] > 1.0 + 1e-9
    assert np.all(np.abs(cols["Pe_G9"][after]) < 1e-9)  # no current from the tripped machine
    assert np.ptp(cols["omega_G9"][after]) == 0.0  # its states frozen, as ANDES's u = 0
    # and its controls' (the exciter, governor and IEEEST families' devices of G9), while G8's still move
    own = [i for i, n in enumerate(ieee39.state_names) if n.endswith(("_G9", "_PSS9"))]
    assert len(own) == 6 + 5 + 2 + 7  # every slot of its machine, exciter, governor (TGOV1N's 2) and IEEEST
    assert np.all(np.ptp(tr.x[0][after][:, own], axis=0) == 0.0)
    g8_exc = ieee39.state_names.index("ieeex1_vp_G8")
    assert np.ptp(tr.x[0][after][:, g8_exc]) > 1e-4
    assert cols["omega_G1"][-1] < 1.0 - 1e-3  # the lost 765 MW: the remaining machines slow down
    assert parse_gen_trip_spec("GENROU_9:1.0") == GenTrip("GENROU_9", 1.0)
    with pytest.raises(EventError, match="GENROU_11"):
        Simulation(ieee39, events=[GenTrip("GENROU_11", 1.0)])


def test_cli_runs_the_issue_command_with_andes_names_and_a_generator_trip(tmp_path, capsys):
    out = tmp_path / "ieee39.csv"
    argv = ["run", "ieee39", "--tf", "3", "--fault", "16:1.0:1.1:0:0.0001", "--trip", "Line_23:0.6",
            "--trip-gen", "GENROU_1:2.0", "--out", str(out)]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(argv) == 0
    assert "status: ok" in capsys.readouterr().out
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert data["V_B16"][(data["t"] > 1.01) & (data["t"] < 1.09)].max() < 0.01  # the fault
    assert np.all(np.abs(data["Pe_G1"][data["t"] > 2.0 + 1e-9]) < 1e-9)  # G1 off after 2 s
    assert main(["run", "ieee39", "--tf", "1", "--trip-gen", "GENROU_12:0.5", "--out", str(out)]) == 2
    assert "GENROU_12" in capsys.readouterr().err
