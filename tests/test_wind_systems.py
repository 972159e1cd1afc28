"""The paper's three systems with the DFIG farm and the STATCOM."""

import copy

import numpy as np
import pytest
from conftest import pypower_case

from benchmarks.studies.step_schedule import scenario, worst_change
from wind_grid_envs.analysis import dominant_mode, settling_time
from wind_grid_envs.sim import (
    BusFault,
    CaseError,
    PowerFlowError,
    Simulation,
    SimulationError,
    build_system,
    load_case,
)
from wind_grid_envs.sim.models.converter_tables import DeviceInitError, cp_optimum
from wind_grid_envs.sim.models.layout import (
    D_IGD,
    D_IGQ,
    D_VDC,
    DP_HDC,
    DP_IRMAX,
    DP_RG,
    DP_RR,
    DP_RS,
    DP_SRATIO,
    DS_IR,
    DS_PE,
    DS_PG,
    DS_PREF,
    DS_PROT,
    DS_PS,
    DS_QS,
    DS_TM,
    DS_V,
    NS_DFIG,
    SC_IQ,
    SC_VDC,
    SC_VM,
    SP_DROOP,
    SP_IMAX,
    SP_SRATIO,
    SP_VREF0,
)  # fmt: skip
from wind_grid_envs.sim.studies.modal import modal_analysis
from wind_grid_envs.sim.studies.stability import tie_power_pu, transfer_limit, with_dispatch

WIND_CASES = ["two_area_wind_s1", "two_area_wind_s2", "zhangdong"]


@pytest.fixture(scope="module", params=WIND_CASES)
def wind_system(request):
    return build_system(request.param)


@pytest.fixture(scope="module")
def s1():
    return build_system("two_area_wind_s1")


def _farm_signals(system, x):
    """Signals of farm 0 at state x, in the pre-disturbance network (System.network_solution)."""
    from wind_grid_envs.sim.engine import kernel

    va = system.network_solution(x)
    return kernel.device_signals(
        x, system.fam, va, system.dfig_params, system.statcom_params, system.dfig_a, system.stat_a
    )


def test_each_wind_system_holds_10_s_at_its_setpoints(wind_system):
    sim = Simulation(wind_system)
    traj = sim.run(10.0, record_dt=0.5)
    assert sim.stable[0]
    drift = np.max(np.abs(traj.x[0] - wind_system.x0))
    print(f"{wind_system.case.name}: max state drift over 10 s = {drift:.2e}")
    assert drift < 1e-5
    sd, ss = _farm_signals(wind_system, traj.x[0, -1])
    for j in range(len(wind_system.dfig_ids)):
        o = wind_system.dfig_offset(j)
        assert abs(traj.x[0, -1, o + D_VDC] - 1.0) < 1e-9  # dc link at its reference
        assert abs(sd[j, DS_QS] - wind_system.dfig_params[j, 31]) < 1e-9  # stator Q at Qs0 (DP_QREF)
        assert abs(sd[j, DS_PE] - sd[j, DS_PREF]) < 1e-9  # MPPT power reference met
    for j in range(len(wind_system.statcom_ids)):
        o = wind_system.statcom_offset(j)
        sp = wind_system.statcom_params[j]
        vm, iq = traj.x[0, -1, o + SC_VM], traj.x[0, -1, o + SC_IQ]
        assert abs(vm - (sp[SP_VREF0] - sp[SP_DROOP] * iq)) < 1e-9  # on its droop line through Vs0 = 1
        assert abs(traj.x[0, -1, o + SC_VDC] - 1.0) < 1e-9


def test_farm_output_at_11_ms_matches_aerodynamic_power_less_losses(wind_system):
    case = wind_system.case
    row = case["dfig"].row(0)
    t = case.param_sets["dfig_types"][row["type"]]
    _, cp_max = cp_optimum(tuple(t[f"cp_c{i}"] for i in range(1, 7)))
    # 1/2 rho A from the turbine normalisation: k_p P_mech at base wind and lambda_opt
    half_rho_a = t["p_at_base_wind_pu"] * t["unit_mw"] * 1e6 / (cp_max * t["rated_wind_ms"] ** 3)
    radius = np.sqrt(half_rho_a / (0.5 * t["rho_kg_m3"] * np.pi))
    analytic_w = half_rho_a * cp_max * row["wind_ms"] ** 3 * row["n_turbines"]
    sd, _ = _farm_signals(wind_system, wind_system.x0)
    dp = wind_system.dfig_params[0]
    o = wind_system.dfig_offset(0)
    x = wind_system.x0
    s_farm_w = row["n_turbines"] * t["unit_mva"] * 1e6
    i_s = np.hypot(sd[0, DS_PS], sd[0, DS_QS]) / sd[0, DS_V]
    i_g = np.hypot(x[o + D_IGD], x[o + D_IGQ])
    losses = dp[DP_RS] * i_s**2 + dp[DP_RR] * sd[0, DS_IR] ** 2 + dp[DP_RG] * i_g**2
    p_out_w = sd[0, DS_PE] * s_farm_w
    expected_w = analytic_w - losses * s_farm_w
    err = abs(p_out_w - expected_w) / expected_w
    print(
        f"{case.name}: R_eq = {radius:.1f} m, 1/2 rho A Cp v^3 N = {analytic_w / 1e6:.3f} MW, losses "
        f"{losses * s_farm_w / 1e6:.3f} MW, model output {p_out_w / 1e6:.3f} MW, error {err * 100:.3f} %"
    )
    assert abs(radius - 26.2) < 0.1
    assert err < 0.01


def test_power_balance_and_dc_link_in_steady_state(wind_system):
    sd, _ = _farm_signals(wind_system, wind_system.x0)
    dp = wind_system.dfig_params[0]
    x = wind_system.x0
    o = wind_system.dfig_offset(0)
    p_mech = sd[0, DS_TM] * x[o + 2]  # T_m * w_t
    i_s = np.hypot(sd[0, DS_PS], sd[0, DS_QS]) / sd[0, DS_V]
    copper = dp[DP_RS] * i_s**2 + dp[DP_RR] * sd[0, DS_IR] ** 2
    p_rotor_out = -sd[0, DS_PROT]
    # stator power + rotor power = mechanical power - losses
    assert abs(sd[0, DS_PS] + p_rotor_out - (p_mech - copper)) < 1e-3
    # the GSC passes the rotor power to the grid, less its choke loss; the dc link holds its reference
    i_g = np.hypot(x[o + D_IGD], x[o + D_IGQ])
    assert abs(sd[0, DS_PG] - (p_rotor_out - dp[DP_RG] * i_g**2)) < 1e-9
    assert x[o + D_VDC] == pytest.approx(1.0, abs=1e-12)


def test_zhangdong_power_flow_matches_pypower_on_the_same_data():
    import pypower.api as pypower

    system = build_system("zhangdong")
    case = system.case
    farm_bus = int(case["dfig"]["bus"][0])
    s_farm = system.pf.s_gen[system.bus_pos[farm_bus]]
    ppopt = pypower.ppoption(VERBOSE=0, OUT_ALL=0, PF_TOL=1e-12)
    res, success = pypower.runpf(pypower_case(case, {farm_bus: s_farm}), ppopt)
    assert success
    assert np.max(np.abs(system.pf.vm - res["bus"][:, 7])) < 1e-6
    assert np.max(np.abs(system.pf.va_rad - np.radians(res["bus"][:, 8]))) < 1e-6
    # Table I dispatch is reproduced: 600 MW units with 91 and 238 MVAr, the farm at 346 MW
    assert abs(system.pf.s_gen[0] - (6.0 + 0.91j)) < 0.05
    assert abs(system.pf.s_gen[15] - (6.0 + 2.38j)) < 0.05
    assert abs(s_farm.real - 3.46) < 0.01


def _scenario_run(system, tail_s=15.0):
    ev = system.scenario_events
    t_on = ev[0].t_on_s
    t_off = ev[0].t_off_s
    sim = Simulation(system, events=ev)
    sim.reset(max(0.0, t_on - 1.0))
    cols = sim.run(t_off + tail_s, record_dt=0.02).columns()
    return sim, cols, t_on, t_off


def test_pi_only_fault_run_is_stable_with_voltage_dip_recovery_and_decaying_p12(wind_system):
    sim, cols, t_on, t_off = _scenario_run(wind_system)
    assert sim.stable[0], sim.status_text()
    t = cols["t"]
    w = wind_system.dfig_ids[0]
    v = cols[f"V_W{w}"]
    v0 = v[0]
    during = (t > t_on + 0.01) & (t < t_off)
    assert v[during].min() < 0.85 * v0  # the dip (a single-phase fault far away dips less than a bolted one)
    assert v[during].mean() < 0.9 * v0
    after = t > t_off + 2.0
    assert np.all(np.abs(v[after] - v0) < 0.05)  # recovery
    p12 = cols["P_tie_area1to2_total"]
    sel = t >= t_off + 0.3
    mode = dominant_mode(t[sel], p12[sel])
    assert mode is not None and mode.damping_ratio > 0.0 and mode.residual < 0.05
    ts = settling_time(t, p12, 0.05, t_off)
    print(
        f"{wind_system.case.name}: P12 mode {mode.freq_hz:.3f} Hz, damping {mode.damping_ratio * 100:.1f} %, "
        f"fit residual {mode.residual:.1e}; settling (5 % band) {ts:.2f} s after clearing; "
        f"PCC/farm voltage min {v[during].min():.3f} pu"
    )
    assert ts < 14.0
    # the oscillation really decays: the last 2 s swing far less than the first 2 s after clearing
    early = (t > t_off) & (t < t_off + 2)
    late = t > t[-1] - 2
    assert np.ptp(p12[late]) < 0.2 * np.ptp(p12[early])


def test_dq_ref_step_moves_farm_reactive_power_with_rsc_dynamics_and_saturates(s1):
    sim = Simulation(s1)
    cols = sim.run(3.0, record_dt=0.01, inputs=[(0.5, {"dq_ref": 0.1})]).columns()
    t, q = cols["t"], cols["Q_W1"] / s1.dfig_params[0, DP_SRATIO]  # pu of the farm rating
    assert abs(q[t < 0.5]).max() < 1e-9
    assert abs(q[-1] - 0.1) < 2e-3  # reaches the new reference
    i63 = np.argmax(q > 0.063)
    tau = t[i63] - 0.5
    print(f"Q step +0.1 pu: 63 % after {tau * 1e3:.0f} ms")
    assert 0.02 < tau < 1.0  # the RSC Q loop, neither instantaneous nor sluggish
    # a step beyond the rotor-current limit (about +0.54 pu of Q at 11 m/s): the limit holds the rotor current
    # and, with reactive priority, curtails the active power instead
    sim.reset()
    tr = sim.run(4.0, record_dt=0.01, inputs=[(0.5, {"dq_ref": 0.6})])
    sd, _ = tr.device_signals()
    cols = tr.columns()
    assert sim.stable[0]
    print(
        f"Q step +0.6 pu: max |I_r| = {sd[:, 0, DS_IR].max():.4f} pu (limit {s1.dfig_params[0, DP_IRMAX]}), "
        f"P {cols['P_W1'][0]:.2f} -> {cols['P_W1'][-1]:.2f} MW"
    )
    assert sd[:, 0, DS_IR].max() <= s1.dfig_params[0, DP_IRMAX] + 0.01
    assert cols["P_W1"][-1] < 0.6 * cols["P_W1"][0]


def test_dv_ref_step_moves_statcom_voltage_and_is_bounded_by_its_rating(s1):
    sim = Simulation(s1)
    cols = sim.run(3.0, record_dt=0.01, inputs=[(0.5, {"dv_ref": 0.02})]).columns()
    v = cols["V_S1"]
    assert v[-1] - v[0] > 0.01
    sim.reset()
    cols = sim.run(3.0, record_dt=0.01, inputs=[(0.5, {"dv_ref": 0.5})]).columns()
    q_pu = cols["Q_S1"] / s1.statcom_params[0, SP_SRATIO]
    assert sim.stable[0]
    imax = s1.statcom_params[0, SP_IMAX]
    assert np.all(q_pu <= imax * cols["V_S1"] + 1e-6)  # |I| <= rating
    assert q_pu[-1] > 0.95 * imax * cols["V_S1"][-1]  # it saturates there


@pytest.mark.parametrize("case", WIND_CASES)
def test_halving_the_step_changes_no_scenario_signal_by_more_than_half_a_percent(case):
    system, ev, t0, t_eval = scenario(case)  # the scenario fault, from 0.5 s before it to 5 s after clearing
    runs = []
    h0 = Simulation(system).h  # the case's default step
    assert h0 == system.case.header["default_step_s"]
    for h in (h0, h0 / 2):
        sim = Simulation(system, events=ev, h=h)
        sim.reset(t0)
        runs.append(sim.run(float(t_eval[-1]), t_eval=t_eval).columns())
        assert sim.stable[0]
    worst, name = worst_change(runs[0], runs[1])
    print(f"{case}: halving h = {h0 * 1e3} ms: worst change {worst * 100:.3f} % of range ({name})")
    assert worst < 0.005


def test_batched_wind_runs_equal_separate_runs(s1):
    events = [s1.scenario_events, [BusFault(7, 1.0, 1.05)], [], [BusFault(10, 0.5, 0.6, 0.0, 0.01)]]
    inputs = [[(0.2, {"dq_ref": 0.05})], [], [(0.1, {"dv_ref": 0.01})], []]
    batch = Simulation(s1, events=events, batch=4)
    batch.advance(0.1)
    batch.set_inputs(dv_ref=np.array([0.0, 0.0, 0.01, 0.0]))
    batch.advance(0.2)
    batch.set_inputs(dq_ref=np.array([0.05, 0.0, 0.0, 0.0]))
    batch.advance(6.0)
    for b in range(4):
        one = Simulation(s1, events=events[b])
        for t_in in (0.1, 0.2):
            one.advance(t_in)
            for tt, v in inputs[b]:
                if abs(tt - t_in) < 1e-12:
                    one.set_inputs(**v)
        one.advance(6.0)
        assert np.array_equal(one.x[0], batch.x[b]), b


def test_wind_speed_outside_the_supported_range_is_named():
    case = load_case("two_area_wind_s1")
    bad = copy.deepcopy(case)
    bad["dfig"].columns["wind_ms"][0] = 25.0
    with pytest.raises(CaseError, match=r"\[dfig\] row 0 wind_ms = 25.0"):
        build_system(bad)


def test_statcom_rating_must_be_positive():
    import tomllib

    from wind_grid_envs.sim.case import CASES_DIR, parse_case
    from wind_grid_envs.sim.case import load_case as _lc

    raw = tomllib.loads((CASES_DIR / "two_area_wind_s1.toml").read_text())
    raw["statcom"]["rows"][0][3] = 0.0
    raw.update({k: v for k, v in tomllib.loads((CASES_DIR / "_dfig_1p5mw.toml").read_text()).items()})
    with pytest.raises(CaseError, match=r"\[statcom\] row 0 column 's_mva': must be > 0"):
        parse_case(raw)
    assert _lc("two_area_wind_s1").has("statcom")


def test_dfig_parameters_without_a_steady_state_are_named():
    case = load_case("two_area_wind_s1")
    bad = copy.deepcopy(case)
    bad.param_sets["dfig_types"]["dfig_1p5mw"].values["ir_max_pu"] = 0.2  # below the 0.6 pu it needs
    with pytest.raises(
        DeviceInitError,
        match=r"wind farm 1: the operating point needs a rotor current of 0.6\d+ pu, above ir_max_pu = 0.2",
    ):
        build_system(bad)


def test_non_finite_supplementary_inputs_are_refused(s1):
    sim = Simulation(s1)
    with pytest.raises(SimulationError, match="dq_ref must be finite"):
        sim.set_inputs(dq_ref=np.nan)
    with pytest.raises(SimulationError, match="dv_ref must be finite"):
        sim.set_inputs(dv_ref=np.inf)
    zd = Simulation(build_system("zhangdong"))
    with pytest.raises(SimulationError, match="no STATCOM"):
        zd.set_inputs(dv_ref=0.1)


def test_statcom_dc_link_energy_matches_table_iii(s1):
    # Table III Scenario I: 3333 uF at 12 kV on 10 MVA -> H_dc = C V^2 / (2 S) = 24 ms
    from wind_grid_envs.sim.models.layout import SP_HDC

    assert s1.statcom_params[0, SP_HDC] == pytest.approx(0.5 * 3333e-6 * 12e3**2 / 10e6)
    s2 = build_system("two_area_wind_s2")
    assert s2.statcom_params[0, SP_HDC] == pytest.approx(0.5 * 20000e-6 * 40e3**2 / 200e6)
    assert s1.dfig_params[0, DP_HDC] == pytest.approx(0.5 * 10000e-6 * 1150**2 / 1.6667e6)
    assert NS_DFIG == 19


def test_statcom_power_is_v_times_conjugate_of_its_injected_current(s1):
    """Regression: the STATCOM's reported P and Q are V conj(I) of the current it actually injects."""
    from wind_grid_envs.sim.models.statcom import statcom_injection

    sim = Simulation(s1, events=s1.scenario_events)
    sim.reset(4.9)
    tr = sim.run(5.6, record_dt=0.01)
    cols = tr.columns()
    o = s1.statcom_offset(0)
    v = cols["V_B4"] * np.exp(1j * cols["theta_B4_rad"])
    for i in range(0, len(cols["t"]), 5):
        inj = statcom_injection(tr.x[0, i], o, 0, s1.statcom_params)  # system base
        s = v[i] * np.conj(inj)
        assert abs(s.real - cols["P_S1"][i]) < 1e-9
        assert abs(s.imag - cols["Q_S1"][i]) < 1e-9


@pytest.mark.parametrize("case", ["two_area_wind_s1", "two_area_wind_s2"])
def test_converter_dc_links_stay_in_a_credible_band_through_the_scenario(case):
    system = build_system(case)
    sim, cols, _, _ = _scenario_run(system, tail_s=5.0)
    assert sim.stable[0]
    for k in ("vdc_S1", "vdc_W1"):
        lo, hi = cols[k].min(), cols[k].max()
        print(f"{case}: {k} within [{lo:.3f}, {hi:.3f}] pu")
        assert 0.7 < lo and hi < 1.4


def test_zhangdong_infinite_bus_variant_overrides_the_grid_equivalent():
    base = build_system("zhangdong")
    inf = build_system("zhangdong", variant="infinite_bus")
    k = inf.machine_ids.index(8)
    assert inf.machine_params[k, 0] == pytest.approx(200000.0 * 10000 / 100) and base.machine_params[
        k, 0
    ] == pytest.approx(10.0 * 10000 / 100)
    sim = Simulation(inf)
    traj = sim.run(5.0, record_dt=0.5)
    assert np.max(np.abs(traj.x[0] - inf.x0)) < 1e-6
    # the ideal source holds its angle through the scenario's fault
    sim = Simulation(inf, events=inf.scenario_events)
    sim.reset(29.5)
    cols = sim.run(32.0, record_dt=0.01).columns()
    assert sim.stable[0] and np.ptp(cols["delta_G8_rad"]) < 1e-3 < np.ptp(cols["delta_G1_rad"])


def test_variant_set_items_must_name_an_existing_row_and_column():
    import tomllib

    from wind_grid_envs.sim.case import CASES_DIR, parse_case

    raw = tomllib.loads((CASES_DIR / "zhangdong.toml").read_text())
    raw.update(tomllib.loads((CASES_DIR / "_dfig_1p5mw.toml").read_text()))
    raw["variants"]["infinite_bus"]["set"].append(["gencls", 99, "M", 1.0])
    with pytest.raises(CaseError, match="no row 99 in table \\[gencls\\]"):
        parse_case(raw, variant="infinite_bus")
    raw["variants"]["infinite_bus"]["set"][-1] = ["gencls", 8, "M", -1.0]
    with pytest.raises(CaseError, match="column 'M': must be > 0"):
        parse_case(raw, variant="infinite_bus")


# -- Scenario II: the per-unit reading (default) and the ohmic variant ------------------


def _unit_ratio(c1, c2) -> float:
    """Factor from a pu impedance on c1's base to one on c2's base when both systems have the same per-unit
    values on their own unit ratings: (S_unit1 / S_base1) (S_base2 / S_unit2)."""
    u1, u2 = c1["genrou"]["sn_mva"][0], c2["genrou"]["sn_mva"][0]
    return (u1 / c1.base_mva) * (c2.base_mva / u2)


def test_scenario_ii_default_is_scenario_is_per_unit_system_on_400_mva_units_with_one_tie_circuit():
    s1c, s2c = load_case("two_area_wind_s1"), load_case("two_area_wind_s2")
    assert s2c.variant is None
    assert set(s2c["genrou"]["sn_mva"]) == {400.0}
    k = _unit_ratio(s1c, s2c)  # 9/4 here: z on 100 MVA with 400 MVA units = z on 1 MVA with 9 MVA units x 9/4
    assert k == pytest.approx(9 / 4)
    l1, l2 = s1c["line"], s2c["line"]
    for i, ident in enumerate(l1["id"]):
        j = l2.index_of(ident)
        for col, f in (("r_pu", k), ("x_pu", k), ("b_pu", 1 / k)):
            assert l2[col][j] == pytest.approx(l1[col][i] * f, rel=1e-6), (ident, col)
        assert l2["in_service"][j] == (0 if ident in ("L7-8b", "L8-9b") else 1), ident  # the lower circuit out
    for ident in ("T1-5", "T2-6", "T3-11", "T4-10"):
        t1, t2 = s1c["transformer"], s2c["transformer"]
        assert t2["x_pu"][t2.index_of(ident)] == pytest.approx(t1["x_pu"][t1.index_of(ident)] * k, rel=1e-9)
    for table, cols in (("load", ("p_pu", "q_pu")), ("shunt", ("b_pu",))):
        for col in cols:
            np.testing.assert_allclose(s2c[table][col], s1c[table][col] / k, rtol=1e-6)
    for table in ("genrou", "st_tgr", "pss_leadlag", "tgov1"):  # the machines and their controls: Scenario I's
        for col, v in s1c[table].columns.items():
            if col not in ("sn_mva",):
                np.testing.assert_array_equal(s2c[table][col], v, err_msg=f"[{table}] {col}")
    n1 = s1c["dfig"]["n_turbines"][0]
    assert s2c["dfig"]["n_turbines"][0] == round(n1 * 400 / 9)  # the farm scaled with the units
    st = s2c["statcom"].row(0)
    assert (st["s_mva"], st["vdc_kv"], st["c_uf"]) == (200.0, 40.0, 20000.0)  # Table III, Scenario II
    gen = s2c["generator"]
    p1 = gen["p_pu"][gen.index_of(1)]
    assert gen["p_pu"][gen.index_of(2)] == p1
    assert p1 < s1c["generator"]["p_pu"][0] / k  # generation shifted from G1, G2 to G3 (see the next test)
    assert "per-unit system on a 400 MVA unit base" in s2c.notes and 'Variant "ohmic"' in s2c.notes


def test_ohmic_variant_is_the_earlier_reading_on_kundurs_network_in_ohms():
    ohm = load_case("two_area_wind_s2", variant="ohmic")
    pu, book = load_case("two_area_wind_s2"), load_case("kundur_book")
    for i, ident in enumerate(book["line"]["id"]):
        j = ohm["line"].index_of(ident)
        for col in ("r_pu", "x_pu", "b_pu"):
            assert ohm["line"][col][j] == book["line"][col][i], (ident, col)  # the book's ohms on 100 MVA, 230 kV
    np.testing.assert_array_equal(ohm["line"]["in_service"], pu["line"]["in_service"])
    gen = ohm["generator"]
    for g in (1, 2):
        assert gen["p_pu"][gen.index_of(g)] == pytest.approx(700.0 / 900.0 * 400.0 / 100.0, abs=1e-6)  # 7/9 pu
    assert set(ohm["tgov1"]["VMAX"]) == {1.2}
    for table in ("bus", "transformer", "shunt", "load", "genrou", "st_tgr", "pss_leadlag", "dfig", "statcom"):
        for col, v in pu[table].columns.items():
            np.testing.assert_array_equal(ohm[table][col], v, err_msg=f"[{table}] {col}")
    system = build_system(ohm)
    m = modal_analysis(system)
    i = m.inter_area(1, 3)
    print(f"ohmic variant: inter-area mode {m.freq_hz[i]:.3f} Hz at {m.damping_ratio[i] * 100:.2f} %")
    # the earlier reading's mode (its notes and the README before the per-unit reading): 0.869 Hz at 17.3 %
    assert m.freq_hz[i] == pytest.approx(0.869, abs=0.002)
    assert m.damping_ratio[i] == pytest.approx(0.1728, abs=0.001)


def test_scenario_ii_dispatch_is_the_largest_whole_mw_with_a_5_percent_transfer_margin():
    case = load_case("two_area_wind_s2")
    base = case.base_mva
    p = float(case["generator"]["p_pu"][case["generator"].index_of(1)])
    tie = tie_power_pu(case, build_system(case).pf)
    lo, hi, s_lim = transfer_limit(case, (1, 2), p, p + 0.3, tol_pu=1e-4)
    tie_lim = tie_power_pu(s_lim.case, s_lim.pf)
    more = with_dispatch(case, (1, 2), p + 1.0 / base)  # 1 MW more per unit
    tie_next = tie_power_pu(more, build_system(more).pf)
    print(
        f"Scenario II: G1 = G2 = {p * base:.0f} MW, P12 = {tie * base:.1f} MW; transfer limit at G1 = G2 = "
        f"{lo * base:.2f} MW, P12 = {tie_lim * base:.1f} MW: margin {(tie_lim / tie - 1) * 100:.2f} % "
        f"({(tie_lim / tie_next - 1) * 100:.2f} % at 1 MW more)"
    )
    assert tie_lim >= 1.05 * tie  # WECC N-1 real-power margin (case notes)
    assert tie_lim < 1.05 * tie_next  # and the largest whole-MW dispatch that keeps it
    with pytest.raises(PowerFlowError):  # Scenario I's dispatch (7/9 of the rating) has no power flow here
        build_system(with_dispatch(case, (1, 2), 7.0 / 9.0 * 400.0 / base))


def test_scenario_ii_tie_power_mode_is_slower_and_decays_more_slowly_but_has_a_higher_damping_ratio():
    """The PI-only inter-area (tie-power) mode of Scenario II against Scenario I, from the eigenvalues and from the
    matrix-pencil fit of the PI-only scenario's P12. The paper's "much more vulnerable" was first read as a less
    damped mode: in this reading it is slower and its envelope decays more slowly (real part closer to zero), but
    its damping ratio is higher (case notes). The ohmic variant is stiffer than both."""
    res = {}
    for name, variant in (("two_area_wind_s1", None), ("two_area_wind_s2", None), ("two_area_wind_s2", "ohmic")):
        system = build_system(name, variant=variant)
        m = modal_analysis(system)
        assert m.eigenvalues.real.max() < 1e-6  # small-signal stable with the PI loops alone
        i = m.inter_area(1, 3)
        _, cols, _, t_off = _scenario_run(system)
        sel = cols["t"] >= t_off + 0.3
        fit = dominant_mode(cols["t"][sel], cols["P_tie_area1to2_total"][sel])
        lam = m.eigenvalues[i]
        print(
            f"{name} {variant or ''}: eigenvalue {lam:.4f} ({m.freq_hz[i]:.3f} Hz, {m.damping_ratio[i] * 100:.2f} %); "
            f"P12 fit {fit.freq_hz:.3f} Hz, {fit.damping_ratio * 100:.2f} %, sigma {fit.sigma:.3f} 1/s"
        )
        assert fit.freq_hz == pytest.approx(m.freq_hz[i], abs=0.01)  # the trajectory shows the eigenvalue's mode
        assert fit.damping_ratio == pytest.approx(m.damping_ratio[i], abs=0.005)
        res[variant or name] = (lam, m.damping_ratio[i], fit)
    (l1, z1, f1), (l2, z2, f2), (lo, zo, fo) = res["two_area_wind_s1"], res["two_area_wind_s2"], res["ohmic"]
    assert l2.imag < l1.imag < lo.imag and f2.freq_hz < f1.freq_hz < fo.freq_hz  # slower than Scenario I
    assert lo.real < l1.real < l2.real and fo.sigma < f1.sigma < f2.sigma  # decays more slowly in time
    assert z1 < z2 < zo and f1.damping_ratio < f2.damping_ratio < fo.damping_ratio  # but a higher damping ratio
