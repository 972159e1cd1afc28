"""The WECC generic type-3 wind chain (sim/models/wecc/) against ANDES 2.0's kundur_wtdta1 (tests/data,
ANDES 2.0.0 runs; summary.md section 8): the chain alone driven by ANDES's voltages, then the
whole case closed loop, for the bus-8 fault and the shipped Line_8 toggle.

ANDES artefacts the comparisons leave out (summary.md 8.5): in ANDES's 2 ms run a diverged Newton iterate at
1.172 s restarted REECA1's Iqinj hold timer, so its hold ends at 3.1719 s instead of 3.1001 s; a model of the hold
steps Iqcmd down by 0.22 pu 70 ms earlier, so the reactive signals are compared outside 3.09-3.19 s, and that step
is checked on its own. ANDES's own step-size sensitivity (h = 2 ms against 1 ms) is 0.125 pu in the plant's P and
Q and 0.004 pu in its generator speed.
"""

import numpy as np
import pytest
from conftest import read_csv

from wind_grid_envs.sim import BusFault, LineClose, LineTrip, Simulation, build_system
from wind_grid_envs.sim.models import wecc as wecc_model
from wind_grid_envs.sim.studies.wecc_replay import replay

SPEED_TOL_PU = 2e-4
TIE_TOL_FRACTION_OF_RANGE = 0.02
BUS_V_TOL_PU = 0.02
ANDES_H_SENSITIVITY_PQ = 0.125  # pu, ANDES h = 2 ms vs 1 ms, Pe/Qe of REGCA1
ANDES_H_SENSITIVITY_WG = 0.004  # pu, the same for the generator speed
HOLD_ARTEFACT = (3.09, 3.19)  # s


@pytest.fixture(scope="module")
def wecc_system():
    return build_system("kundur_wtdta1")


@pytest.fixture(scope="module")
def fault8_wecc_reference():
    return read_csv("traj_kundur_wtdta1_fault8_h0.002.csv")


def _outside_hold_artefact(t):
    return (t < HOLD_ARTEFACT[0]) | (t > HOLD_ARTEFACT[1])


def test_case_initialises_the_chain_at_andes_operating_point(wecc_system):
    s = wecc_system
    assert s.wecc_ids == [1] and len(s.machine_ids) == 3
    o = s.wecc_offset(0)
    x = s.x0[o : o + wecc_model.NS_WECC]
    p = s.wecc_params[0]
    # ANDES: 7 + j1.0609 pu at 1.0 pu; Ipmax = sqrt(10^2 - 1.0609^2) = 9.9436; Temax raised to 7; Vref = |V_B10|
    assert x[wecc_model.WS_IP] == pytest.approx(7.0, abs=1e-6) and x[wecc_model.WS_IQ] == pytest.approx(
        1.0609094, abs=1e-6
    )
    assert x[wecc_model.WM_IPMAXH] == pytest.approx(9.94356431, abs=1e-6)
    assert p[wecc_model.WP_TEMAX] == pytest.approx(7.0, abs=1e-6) and p[wecc_model.WP_KSHAFT] == pytest.approx(1.5)
    assert p[wecc_model.WP_VREF_PC] == pytest.approx(0.98377143, abs=1e-6)
    assert np.max(np.abs(s.derivs(s.x0))) < 1e-8


def test_chain_driven_by_andes_voltages_reproduces_andes_plant_signals(wecc_system, fault8_wecc_reference):
    """Open loop: the chain alone, its terminal (bus 4) and REPCA1 branch (Line_14, bus 4 to 10) voltages taken
    from ANDES's bus-8 fault run."""
    ref = fault8_wecc_reference
    s = wecc_system
    o = s.wecc_offset(0)
    v = {b: ref[f"V_B{b}"] * np.exp(1j * ref[f"theta_B{b}_rad"]) for b in (4, 10)}
    out = replay(s.wecc_params[0], s.x0[o : o + wecc_model.NS_WECC], ref["t"], v[4], v[4], v[10])
    keep = _outside_hold_artefact(ref["t"])
    for name in ("Pe", "Qe", "Ipcmd", "Iqcmd", "Pord", "Pref"):
        err = np.abs(out[name] - ref[f"{name}_{'REGCA1' if name in ('Pe', 'Qe') else 'REECA1'}"])[keep]
        print(f"{name}: max |d| = {err.max():.4f} pu")
        assert err.max() < ANDES_H_SENSITIVITY_PQ, name
    for name, col in (("wg", "wg_WTDTA1"), ("wt", "wt_WTDTA1")):
        err = np.abs(out[name] - ref[col])
        print(f"{name}: max |d| = {err.max():.5f} pu")
        assert err.max() < ANDES_H_SENSITIVITY_WG, name
    assert np.max(np.abs(out["theta"] - ref["theta_WTPTA1"])) < 0.01 * np.ptp(ref["theta_WTPTA1"]) + 1e-3
    # the Iqinj hold (Thld = -2 s after the dip ends at 1.1 s) ends at 3.1 s: Iqcmd steps down by about 0.22 pu
    t = ref["t"]
    before, after = np.searchsorted(t, 3.09), np.searchsorted(t, 3.11)
    assert out["Iqcmd"][before] - out["Iqcmd"][after] == pytest.approx(0.218, abs=0.02)


def test_bus8_fault_matches_andes_closed_loop(wecc_system, fault8_wecc_reference):
    ref = fault8_wecc_reference
    sim = Simulation(wecc_system, events=[BusFault(8, 1.0, 1.1, r=0.0, x=1e-4)], h=0.002)
    cols = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"]).columns()
    assert sim.stable[0]
    worst_speed = max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])) for i in (1, 2, 3))
    tie = ref["P_tie_area1to2_total"]
    tie_err = np.max(np.abs(cols["P_tie_area1to2_total"] - tie)) / np.ptp(tie)
    worst_v = max(np.max(np.abs(cols[f"V_B{b}"] - ref[f"V_B{b}"])) for b in range(1, 11))
    print(f"max |d omega| = {worst_speed:.2e} pu, |d P_tie| = {tie_err:.3%} of range, |d V| = {worst_v:.4f} pu")
    assert worst_speed < SPEED_TOL_PU
    assert tie_err < TIE_TOL_FRACTION_OF_RANGE
    assert worst_v < BUS_V_TOL_PU
    keep = _outside_hold_artefact(ref["t"])
    for name in ("Pe_REGCA1", "Qe_REGCA1"):
        err = np.abs(cols[f"{name}_1"] - ref[name])[keep]
        print(f"{name}: max |d| = {err.max():.4f} pu")
        assert err.max() < 1.5 * ANDES_H_SENSITIVITY_PQ, name
    wg_err = np.max(np.abs(cols["wg_WTDTA1_1"] - ref["wg_WTDTA1"]))
    print(f"wg: max |d| = {wg_err:.5f} pu")
    assert wg_err < 0.01 * np.ptp(ref["wg_WTDTA1"])


def test_shipped_line8_toggle_matches_andes():
    """The case's own disturbance as ANDES ships it: Line_8 out at 2.0 s, back at 2.1 s (reference at h = 1/30 s)."""
    ref = read_csv("traj_kundur_wtdta1_builtin_line8toggle_h1of30.csv")
    sim = Simulation(build_system("kundur_wtdta1"), events=[LineTrip("Line_8", 2.0), LineClose("Line_8", 2.1)],
                     h=1.0 / 30.0)  # fmt: skip
    cols = sim.run(tf=float(ref["t"][-1]), t_eval=ref["t"]).columns()
    # ANDES saves the sample at a switching instant after the switching, this engine before it: skip those
    keep = np.min(np.abs(ref["t"][:, None] - np.array([2.0, 2.1])[None, :]), axis=1) > 1e-6
    worst_speed = max(np.max(np.abs(cols[f"omega_G{i}"] - ref[f"omega_G{i}"])[keep]) for i in (1, 2, 3))
    tie = ref["P_tie_area1to2_total"]
    tie_err = np.max(np.abs(cols["P_tie_area1to2_total"] - tie)[keep]) / np.ptp(tie)
    worst_v = max(np.max(np.abs(cols[f"V_B{b}"] - ref[f"V_B{b}"])[keep]) for b in range(1, 11))
    wg_err = np.max(np.abs(cols["wg_WTDTA1_1"] - ref["wg_WTDTA1"])[keep])
    print(f"max |d omega| = {worst_speed:.2e}, |d P_tie| = {tie_err:.3%}, |d V| = {worst_v:.4f}, |d wg| = {wg_err:.5f}")
    assert worst_speed < SPEED_TOL_PU
    assert tie_err < TIE_TOL_FRACTION_OF_RANGE
    assert worst_v < BUS_V_TOL_PU
    assert wg_err < 0.01 * np.ptp(ref["wg_WTDTA1"])


def test_kundur_wtdta1_modes_match_andes_eigenvalues(wecc_system):
    """Inter-area 0.796 Hz at 1.25 %, local 1.110 Hz, drive-train torsional 0.130 Hz at 42.8 % (summary.md 8.8),
    and every oscillatory ANDES eigenvalue above 0.05 Hz, within 2 % in frequency and 0.5 pp in damping. ANDES
    has 67 eigenvalues: these 65 plus its BusFreq measurement's two states (a filter this engine does not need:
    REPCA1's frequency path is off, Fflag = 0)."""
    from wind_grid_envs.sim.studies.modal import modal_analysis

    ref = read_csv("kundur_wtdta1_eigenvalues.csv")
    ours = modal_analysis(wecc_system)
    assert len(ours.eigenvalues) == len(ref) - 2
    ref_osc = ref[(ref["imag"] > 0) & (ref["freq_hz"] > 0.05) & (ref["damping_ratio"] < 0.9)]
    assert len(ref_osc) == 7
    for r in ref_osc:
        i = int(np.argmin(np.abs(ours.eigenvalues - (r["real"] + 1j * r["imag"]))))
        print(f"ANDES {r['freq_hz']:.3f} Hz {r['damping_ratio']:.2%}, ours {ours.freq_hz[i]:.3f} Hz "
              f"{ours.damping_ratio[i]:.2%}")  # fmt: skip
        assert abs(ours.freq_hz[i] - r["freq_hz"]) / r["freq_hz"] < 0.02
        assert abs(ours.damping_ratio[i] - r["damping_ratio"]) < 0.005
    for f_hz, zeta in ((0.796, 0.0125), (1.110, 0.0875), (0.130, 0.428)):
        i = int(np.argmin(np.abs(ours.freq_hz - f_hz) + 10 * (ours.eigenvalues.imag < 0)))
        assert abs(ours.freq_hz[i] - f_hz) / f_hz < 0.02 and abs(ours.damping_ratio[i] - zeta) < 0.005


def test_cli_runs_kundur_wtdta1_with_andes_line_names(tmp_path, capsys):
    from wind_grid_envs.sim.cli import main

    out = tmp_path / "traj.csv"
    rc = main(["run", "kundur_wtdta1", "--tf", "3", "--fault", "8:1.0:1.1:0:0.0001", "--trip", "Line_9:1.2",
               "--out", str(out)])  # fmt: skip
    assert rc == 0 and "status: ok" in capsys.readouterr().out
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert np.all(np.isfinite(data["wg_WTDTA1_1"])) and np.all(np.isfinite(data["Pe_REGCA1_1"]))
    assert data["Pe_REGCA1_1"][0] == pytest.approx(7.0, abs=1e-6)
    during = (data["t"] > 1.01) & (data["t"] < 1.09)
    assert np.all(data["Pe_REGCA1_1"][during] < 1e-6)  # LVG: no active current below 0.4 pu


def test_two_area_wecc_env_poses_the_two_area_task_on_the_wecc_plant():
    """WindGrid/TwoAreaWECC-v0: Scenario I with the WECC plant instead of the DFIG farm; the same spaces, reward
    signals and info keys (the converter's current instead of the rotor current), and the action reaches the
    plant's Q reference."""
    import gymnasium as gym

    dfig, wecc = gym.make("WindGrid/TwoArea-v0"), gym.make("WindGrid/TwoAreaWECC-v0")
    assert dfig.observation_space == wecc.observation_space and dfig.action_space == wecc.action_space
    assert wecc.unwrapped.kind == "two_area_wecc" and wecc.unwrapped.core.farm_mva == pytest.approx(10.0)
    _, i_d = dfig.reset(seed=0)
    _, i_w = wecc.reset(seed=0)
    # the same operating point: the plant takes the DFIG farm's power-flow injection (P = 4.95 MW, Q = 0)
    assert i_w["p_wind_mw"] == pytest.approx(i_d["p_wind_mw"], abs=1e-6)
    assert i_w["v_wind_pu"] == pytest.approx(i_d["v_wind_pu"], abs=1e-6)
    assert set(i_w) - {"i_conv_pu"} == set(i_d) - {"i_rotor_pu"}
    q = []
    for a in (0.0, 1.0):
        wecc.reset(seed=0)
        for _ in range(10):
            _, r, term, trunc, info = wecc.step(np.array([a, 0.0]))
            assert np.isfinite(r) and not term
        q.append(info["q_wind_mvar"])
    # +1 is +dq_max_pu of the 10 MVA rating on REECA1's Q reference: Q rises (the plant's current lag, 0.1 s)
    assert q[1] - q[0] > 0.5 * wecc.unwrapped.core.dq_max * 10.0


def test_reset_returns_the_wecc_plants_q_reference_to_zero():
    """A reset zeroes every supplementary input, the WECC plant's Delta Q_ref too: after an episode at +1, a
    reset episode without control repeats a fresh env's, in the single env and in a vector env's autoreset."""
    import gymnasium as gym

    def zero_episode(env, n=8):
        return np.array([env.step(np.zeros(2))[0] for _ in range(n)])

    fresh = gym.make("WindGrid/TwoAreaWECC-v0")
    fresh.reset(seed=0)
    expected = zero_episode(fresh)
    env = gym.make("WindGrid/TwoAreaWECC-v0")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.array([1.0, 0.0]))
    assert env.unwrapped.core.sim.wecc_params[0, 0, wecc_model.WP_DQREF] != 0.0
    env.reset(seed=0)
    assert env.unwrapped.core.sim.wecc_params[0, 0, wecc_model.WP_DQREF] == 0.0
    np.testing.assert_array_equal(zero_episode(env), expected)
    system = build_system("two_area_wecc")
    sim = Simulation(system, batch=2)
    sim.wecc_params[:, :, wecc_model.WP_DQREF] = 0.1
    sim.reset_systems([1])
    assert sim.wecc_params[0, 0, wecc_model.WP_DQREF] == 0.1 and sim.wecc_params[1, 0, wecc_model.WP_DQREF] == 0.0
    sim.reset()
    assert not sim.wecc_params[:, :, wecc_model.WP_DQREF].any()


def test_two_area_wecc_episode_survives_the_scenario_fault_without_control():
    import gymnasium as gym

    env = gym.make("WindGrid/TwoAreaWECC-v0")
    env.reset(seed=0)
    n, term, trunc = 0, False, False
    while not (term or trunc):
        _, _, term, trunc, info = env.step(np.zeros(2))
        n += 1
    assert trunc and not term and n == 525
    assert abs(info["delta12_rad"] - info["ref"]["delta12_rad"]) < 0.05


def test_wecc_vs_dfig_script_writes_the_figure_and_the_peaks(tmp_path):
    from benchmarks.studies.wecc_vs_dfig import main

    rows = main(["--out", str(tmp_path), "--tf", "7"])
    assert (tmp_path / "wecc_vs_dfig.png").stat().st_size > 10_000
    assert (tmp_path / "wecc_vs_dfig.csv").read_text().count("\n") == 3
    dfig, wecc = rows.values()
    assert dfig["p_pre_mw"] == pytest.approx(wecc["p_pre_mw"], rel=1e-6)  # the same operating point
    assert wecc["p_min_mw"] < 1e-6  # no active current below Lvpnt0 during the fault


def test_spec_reading_variant_starts_at_its_own_operating_point():
    """Variant ``spec``: the sheet's columns read on the generator's 900 MVA base with its Ht, Hg, Kshaft (case
    notes): 0.78 pu of the plant base, w_ref = 0.984 from the WTTQA1 curve, the torque PI inside Temax = 1.2."""
    s = build_system("kundur_wtdta1", variant="spec")
    o = s.wecc_offset(0)
    x, p = s.x0[o : o + wecc_model.NS_WECC], s.wecc_params[0]
    assert p[wecc_model.WP_SRATIO] == pytest.approx(9.0) and x[wecc_model.WS_IP] == pytest.approx(7.0 / 9.0, rel=1e-6)
    assert x[wecc_model.WS_WG] == pytest.approx(0.86 + (7.0 / 9.0 - 0.6) * 0.7, rel=1e-9)
    assert p[wecc_model.WP_TEMAX] == pytest.approx(1.2) and p[wecc_model.WP_KSHAFT] == pytest.approx(1.0)
    assert p[wecc_model.WP_H2T] + p[wecc_model.WP_H2G] == pytest.approx(12.0)
    assert np.max(np.abs(s.derivs(s.x0))) < 1e-8


@pytest.mark.parametrize("agent", ["pi", "pod", "lqr"])
def test_compare_runs_the_two_area_wecc_scenario(tmp_path, agent):
    """``wind-grid-bench compare --scenarios two-area-wecc`` jobs (the engineer's baselines here; the online
    learners run the same way): a result with the two-area metrics, the converter's current peak in place of the
    rotor current's."""
    from benchmarks.jobs import Job, run_job

    res = run_job(Job(agent, "two-area-wecc", 0), tmp_path)
    m = res["metrics"]
    assert res["env_id"] == "WindGrid/TwoAreaWECC-v0" and res["kind"] == "two_area_wecc"
    assert m["stable"] and np.isfinite(m["cost"]) and "i_conv_peak_pu" in m and "p12_peak_dev_pu" in m
    assert (tmp_path / "results" / f"{res['key']}.json").exists()


def test_chain_limits_freezes_and_holds_through_a_voltage_dip():
    """The drawn logic, on the chain alone (kundur_wtdta1's data): a dip to 0.3 pu for 0.1 s, then 0.9 pu.
    Below Lvpnt0 no active current (LVG) and the P order frozen (REECA1 in a dip); after the dip the Kqv
    injection (20 x (1 - 0.9 - 0.02) = 1.6 pu) held for |Thld| = 2 s; Ipmax held at its pre-dip value for
    Thld2 = 1 s, then following the reactive current (Q priority)."""
    s = build_system("kundur_wtdta1")
    o = s.wecc_offset(0)
    va = s.network_solution(s.x0)
    v4_0, v10_0 = va[s.wecc_a[0, 0]], va[s.wecc_a[0, 2]]
    t = np.round(np.arange(0.0, 4.0, 0.001), 6)
    mag = np.where(t < 1.0, 1.0, np.where(t < 1.1, 0.3, 0.9)) * abs(v4_0)
    v4 = mag * np.exp(1j * np.angle(v4_0))
    out = replay(s.wecc_params[0], s.x0[o : o + wecc_model.NS_WECC], t, v4, v4, v4 - (v4_0 - v10_0))

    def at(name, when):
        return out[name][np.searchsorted(t, when)]

    ipmax0 = np.sqrt(10.0**2 - 1.0609094**2)
    assert at("Pe", 1.05) == 0.0 and at("Pe", 1.09) == 0.0
    assert at("Pord", 1.09) == at("Pord", 1.01)  # frozen in the dip (from its first step: the input ramps in 1 ms)
    assert at("Iqcmd", 2.0) > 1.0609 + 1.5  # the injection held after the dip (REPCA1 moves Q slowly meanwhile)
    assert at("Iqcmd", 3.09) - at("Iqcmd", 3.11) == pytest.approx(1.6, abs=0.01)  # the hold ends at 1.1 + 2 s
    # Ipmax held through Thld2 = 1 s at its value of the last step before the dip (the input ramps into the dip in
    # 1 ms, so that value is within 2e-4 of the steady 9.9436), not the live sqrt(Imax^2 - Iqcmd^2) = 9.57
    assert at("Ipcmd", 1.5) == at("Ipcmd", 1.9) == pytest.approx(ipmax0, abs=2e-4)
    assert at("Ipcmd", 1.5) - np.sqrt(100.0 - at("Iqcmd", 1.5) ** 2) > 0.3
    iq = at("Iqcmd", 2.5)
    assert at("Ipcmd", 2.5) == pytest.approx(np.sqrt(100.0 - iq * iq), abs=1e-3)  # then Q priority
