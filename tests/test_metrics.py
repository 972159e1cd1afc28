"""Per-episode metrics (wind_grid_envs.metrics) against signals with known answers."""

import math

import numpy as np
import pytest

from wind_grid_envs import analysis
from wind_grid_envs.metrics import (
    MODE_FIT_DELAY_S,
    ModeFit,
    cumulative_cost,
    deviation_integral,
    dominant_mode_fit,
    episode_metrics,
    max_angle_swing_rad,
    min_voltage_during,
    peak_abs_deviation,
    settling_time_s,
    voltage_recovery_time_s,
)


def ringdown(t, t0, f_hz, zeta, amp, phase=0.3):
    """amp exp(sigma (t - t0)) cos(2 pi f (t - t0) + phase), f the damped frequency, zeta = -sigma / |lambda|."""
    wd = 2 * np.pi * f_hz
    sigma = -zeta * wd / np.sqrt(1 - zeta**2)
    x = t - t0
    return amp * np.exp(sigma * x) * np.cos(wd * x + phase)


def env_times(t_begin, t_end, dt=0.02):
    """Sample times computed like the envs: t_start + k * dt (so event times are hit only up to rounding)."""
    return t_begin + np.arange(int(round((t_end - t_begin) / dt)) + 1) * dt


# -- dominant mode --------------------------------------------------------------------------------------------------
def test_mode_fit_recovers_frequency_and_damping_of_a_clean_ringdown_with_zero_residual():
    t = env_times(0.0, 12.0)
    y = np.where(t < 2.0, 7.0, 3.0 + ringdown(t, 2.0, 0.6, 0.05, 0.4))  # a different level before the window
    fit = dominant_mode_fit(t, y, t_start=2.0)
    assert isinstance(fit, ModeFit)
    assert fit.frequency_hz == pytest.approx(0.6, rel=1e-3)
    assert fit.damping_ratio == pytest.approx(0.05, rel=1e-3)
    assert 0 <= fit.residual < 1e-9  # three exponentials (the pair + the offset error) reproduce it exactly


def test_mode_fit_residual_is_the_norm_of_the_reconstruction_error_relative_to_the_deviation():
    t = env_times(0.0, 8.0)
    rng = np.random.default_rng(3)
    y = 1.5 + ringdown(t, 0.0, 0.8, 0.1, 0.2) + 0.01 * rng.standard_normal(len(t))
    pf = analysis.pencil_fit(t, y, order=4)
    explicit = np.linalg.norm(y - pf.reconstruct(t)) / np.linalg.norm(y - pf.offset)
    assert pf.residual == pytest.approx(explicit, rel=1e-12)
    assert dominant_mode_fit(t, y, 0.0, order=4).residual == pytest.approx(explicit, rel=1e-12)
    # the offset of 1.5 is not in the denominator: the residual is about noise / RMS(deviation), not 0.01 / 1.5
    assert pf.residual > 0.05


def test_pencil_fit_gives_the_same_modes_as_fit_modes():
    t = env_times(0.0, 10.0)
    y = 2.0 + ringdown(t, 0.0, 0.55, 0.04, 0.5) + ringdown(t, 0.0, 1.4, 0.12, 0.1, 1.0) + 0.2 * np.exp(-t / 0.7)
    old = analysis.fit_modes(t, y)
    new = analysis.pencil_fit(t, y).modes()
    assert len(old) == len(new) == 2
    for a, b in zip(old, new, strict=True):
        assert a.freq_hz == pytest.approx(b.freq_hz, rel=1e-12)
        assert a.damping_ratio == pytest.approx(b.damping_ratio, rel=1e-12)
        assert a.amplitude == pytest.approx(b.amplitude, rel=1e-12)
        assert a.residual == pytest.approx(b.residual, rel=1e-9)
    assert new[0].freq_hz == pytest.approx(0.55, rel=1e-6) and new[1].freq_hz == pytest.approx(1.4, rel=1e-6)


def test_mode_fit_on_a_noisy_ringdown_is_close_and_its_residual_is_the_noise_to_signal_ratio():
    # 1 % white noise (std 0.004 on an amplitude of 0.4), model order 4 (the auto order would fit the noise).
    # Over 200 noise seeds the estimates scatter with std 1.7e-4 (frequency, relative) and 3.3e-3 (damping,
    # relative), and the residual stays within 0.89-1.1 times std / RMS(deviation): the tolerances below are
    # more than 10 standard deviations wide, so they do not depend on the seed.
    t = env_times(0.0, 10.0)
    clean = 3.0 + ringdown(t, 0.0, 0.6, 0.05, 0.4)
    std = 0.004
    y = clean + std * np.random.default_rng(12345).standard_normal(len(t))
    fit = dominant_mode_fit(t, y, 0.0, order=4)
    assert fit.frequency_hz == pytest.approx(0.6, rel=2e-3)
    assert fit.damping_ratio == pytest.approx(0.05, rel=0.05)
    nsr = std / np.sqrt(np.mean((clean - 3.0) ** 2))
    assert fit.residual == pytest.approx(nsr, rel=0.2)


def test_mode_fit_picks_the_largest_mode_inside_the_frequency_band():
    t = env_times(0.0, 10.0, 0.01)
    y = ringdown(t, 0.0, 5.0, 0.05, 1.0) + ringdown(t, 0.0, 0.7, 0.08, 0.3) + ringdown(t, 0.0, 1.8, 0.1, 0.1)
    fit = dominant_mode_fit(t, y, 0.0)  # the 5 Hz mode is larger but outside 0.1-3 Hz
    assert fit.frequency_hz == pytest.approx(0.7, rel=1e-6)
    assert fit.damping_ratio == pytest.approx(0.08, rel=1e-6)
    high = dominant_mode_fit(t, y, 0.0, fmin_hz=1.0, fmax_hz=3.0)
    assert high.frequency_hz == pytest.approx(1.8, rel=1e-6)


def test_mode_fit_of_a_growing_oscillation_has_negative_damping():
    t = env_times(0.0, 6.0)
    fit = dominant_mode_fit(t, ringdown(t, 0.0, 0.4, -0.02, 0.1), 0.0)
    assert fit.frequency_hz == pytest.approx(0.4, rel=1e-6)
    assert fit.damping_ratio == pytest.approx(-0.02, rel=1e-6)


def test_mode_fit_without_an_oscillation_reports_nan_mode_and_a_zero_residual():
    t = env_times(0.0, 5.0)
    fit = dominant_mode_fit(t, 1.0 + 0.3 * np.exp(-t / 0.4), 0.0)
    assert math.isnan(fit.frequency_hz) and math.isnan(fit.damping_ratio)
    assert fit.residual < 1e-9
    flat = dominant_mode_fit(t, np.full(len(t), 2.0), 0.0)
    assert math.isnan(flat.frequency_hz) and flat.residual == 0.0


def test_mode_fit_needs_twenty_uniform_samples_in_the_window():
    t = env_times(0.0, 1.0)
    with pytest.raises(ValueError, match="need >= 20"):
        dominant_mode_fit(t, np.sin(t), t_start=0.7)
    with pytest.raises(ValueError, match="uniform"):
        dominant_mode_fit(np.r_[t, 1.5], np.sin(np.r_[t, 1.5]), 0.0)


# -- settling time --------------------------------------------------------------------------------------------------
def test_settling_time_of_a_first_order_step_is_tau_ln_one_over_band():
    # y = 1 - exp(-(t - 2)/tau) after a step at 2 s. About y0 = 1 the deviation is d = exp(-(t - 2)/tau), peak
    # D = 1 at 2 s, and d <= band * D from t - 2 = tau ln(1/band) on: tau ln 20 for the 5 % band.
    tau, dt = 0.5, 1e-3
    t = np.arange(0.0, 14.0 + dt / 2, dt)
    y = np.where(t < 2.0, 0.0, 1.0 - np.exp(-(t - 2.0) / tau))
    assert settling_time_s(t, y, 1.0, t_start=2.0) == pytest.approx(tau * math.log(20), abs=1e-6)
    assert settling_time_s(t, y, 1.0, band=0.02, t_start=2.0) == pytest.approx(tau * math.log(50), abs=1e-6)
    # about the final value (the analysis.settling_time convention): the same here, the record ends settled
    assert settling_time_s(t, y, None, t_start=2.0) == pytest.approx(tau * math.log(20), abs=1e-6)
    # consistent with analysis.settling_time, which reports the first sample after the crossing
    ref = analysis.settling_time(t, y, 0.05, 2.0)
    ours = settling_time_s(t, y, None, 0.05, 2.0)
    assert ours <= ref <= ours + dt * (1 + 1e-9)


def test_settling_time_is_inf_if_the_record_ends_outside_the_band_and_zero_without_deviation():
    t = env_times(0.0, 5.0)
    y = 1.0 - np.exp(-t / 0.5)  # settles to 1, never to 0.9
    assert settling_time_s(t, y, 0.9) == math.inf
    assert settling_time_s(t, np.full(len(t), 0.3), 0.3) == 0.0


def test_settling_time_of_a_ringdown_ends_at_the_last_extremum_above_the_band():
    # d = |y - y0| = exp(-t/tau) |cos(w t)|, peak D = 1 at t = 0. Its extrema are at w t_k = k pi - atan(1/(w tau));
    # the envelope falls below 5 % at t_env = tau ln 20. The last extremum before t_env still exceeds the band
    # (checked below), so d leaves the band for the last time between that extremum and t_env.
    tau, w = 1.0, 2 * np.pi
    dt = 1e-4
    t = np.arange(0.0, 10.0 + dt / 2, dt)
    y = 2.0 + np.exp(-t / tau) * np.cos(w * t)
    ts = settling_time_s(t, y, 2.0)
    t_env = tau * math.log(20)
    k = math.floor((w * t_env + math.atan(1 / (w * tau))) / np.pi)
    t_k = (k * np.pi - math.atan(1 / (w * tau))) / w
    assert t_k < t_env and math.exp(-t_k / tau) * abs(math.cos(w * t_k)) > 0.05
    assert t_k < ts < t_env
    # at the reported time the deviation is on the band edge
    assert abs(np.interp(ts, t, y) - 2.0) == pytest.approx(0.05, abs=1e-6)


# -- voltages -------------------------------------------------------------------------------------------------------
def _dip(dt=0.005, t_on=1.0, t_off=1.15, tau=0.2):
    """1 pu; during the fault a parabolic dip, minimum 0.35 pu at 1.075 s; then 1 - 0.4 exp(-(t - t_off) / tau)."""
    t = env_times(0.0, 4.0, dt)
    v = np.ones_like(t)
    on = (t >= t_on - 1e-9) & (t < t_off - 1e-9)
    v[on] = 0.35 + 5.0 * (t[on] - 1.075) ** 2
    post = t >= t_off - 1e-9
    v[post] = 1.0 - 0.4 * np.exp(-(t[post] - t_off) / tau)
    return t, v


def test_voltage_dip_minimum_and_recovery_time_to_0_9_pu():
    # recovery: 1 - 0.4 exp(-x/tau) = 0.9 at x = tau ln 4
    t, v = _dip()
    assert min_voltage_during(t, v, 1.0, 1.15) == pytest.approx(0.35, abs=1e-12)
    assert voltage_recovery_time_s(t, v, 1.15) == pytest.approx(0.2 * math.log(4), abs=2e-5)
    assert voltage_recovery_time_s(t, v, 1.15, level=0.7) == pytest.approx(0.2 * math.log(4 / 3), abs=2e-5)


def test_voltage_recovery_is_zero_if_never_below_and_inf_if_never_recovered():
    t, v = _dip()
    assert voltage_recovery_time_s(t, v, 1.15, level=0.5) == 0.0  # 0.6 pu right after clearing
    assert voltage_recovery_time_s(t, 0.85 * np.ones_like(t), 1.15) == math.inf


def test_fault_window_includes_the_fault_on_sample_and_excludes_the_clearing_sample():
    t = env_times(0.5, 2.0)  # 0.5 + k * 0.02: 1.0 and 1.1 only up to rounding
    v = np.ones_like(t)
    k_on, k_off = 25, 30
    assert t[k_on] == pytest.approx(1.0) and t[k_off] == pytest.approx(1.1)
    v[k_on] = 0.2  # at t_on: the faulted network
    v[k_on + 1 : k_off] = 0.4
    v[k_off] = 0.1  # at t_off: already the post-fault network (made low to see that it is left out)
    assert min_voltage_during(t, v, 1.0, 1.1) == 0.2
    v[k_on] = 0.4
    assert min_voltage_during(t, v, 1.0, 1.1) == 0.4
    with pytest.raises(ValueError, match="no samples in the fault window"):
        min_voltage_during(t, v, 1.001, 1.019)


# -- integrals, peaks, swing, cost ----------------------------------------------------------------------------------
def test_deviation_integral_of_a_decaying_exponential_and_of_a_sine():
    dt = 1e-3
    t = np.arange(0.0, 6.0 + dt / 2, dt)
    a, tau, t0 = 0.3, 0.5, 1.0
    y = np.where(t < t0, 5.0, 1.0 - a * np.exp(-(t - t0) / tau))  # the pre-window part is left out
    exact = a * tau * (1 - math.exp(-(6.0 - t0) / tau))
    assert deviation_integral(t, y, 1.0, t0) == pytest.approx(exact, rel=1e-5)
    s = np.arange(0.0, 2.0 + dt / 2, dt)
    assert deviation_integral(s, 0.9 + np.sin(2 * np.pi * s), 0.9, 0.0) == pytest.approx(4 / math.pi, rel=1e-5)
    assert deviation_integral(s, np.zeros_like(s), 0.0, 2.0) == 0.0  # a single sample


def test_peak_deviation_and_angle_swing_count_both_directions():
    d = 0.4 + np.array([0.0, 0.3, 0.9, 0.2, -1.1, 0.0])
    assert max_angle_swing_rad(d, 0.4) == pytest.approx(1.1)
    assert peak_abs_deviation(d, 0.4) == pytest.approx(1.1)
    assert peak_abs_deviation([2.0, 2.5, 1.8], 2.0) == pytest.approx(0.5)


def test_cumulative_cost_sums_minus_the_rewards_in_a_mask_or_time_window():
    r = np.array([-1.0, -2.0, -0.5, -3.0])
    t = env_times(0.96, 1.02)  # 0.96, 0.98, 1.0 (up to rounding), 1.02
    assert cumulative_cost(r) == pytest.approx(6.5)
    assert cumulative_cost(r, window=np.array([True, False, True, False])) == pytest.approx(1.5)
    assert cumulative_cost(r, t, (1.0, math.inf)) == pytest.approx(3.5)
    assert cumulative_cost(r, t, (0.97, 0.99)) == pytest.approx(2.0)
    with pytest.raises(ValueError, match="needs the reward times"):
        cumulative_cost(r, window=(1.0, 2.0))
    with pytest.raises(ValueError, match="rewards"):
        cumulative_cost([-1.0, math.nan])
    with pytest.raises(ValueError, match="mask"):
        cumulative_cost(r, window=np.array([True, False]))


# -- episode_metrics ------------------------------------------------------------------------------------------------
T_ON, T_OFF = 1.0, 1.1
TWO_AREA_KEYS = {
    "cost", "p12_peak_dev_pu", "p12_settling_s", "p12_mode_freq_hz", "p12_mode_damping", "p12_mode_fit_residual",
    "delta12_max_swing_rad", "v_pcc_min_fault_pu", "v_pcc_recovery_s", "i_rotor_peak_pu", "q_statcom_peak_mvar",
    "stable", "wall_time_s",
}  # fmt: skip
ZHANGDONG_KEYS = {
    "cost", "v_b15_dev_integral_pu_s", "i_b15_dev_integral_pu_s", "v_b15_peak_dev_pu", "i_b15_peak_dev_pu",
    "p_b15_peak_dev_pu", "v_b15_min_fault_pu", "v_b15_recovery_s", "p_b15_settling_s", "p_b15_mode_freq_hz",
    "p_b15_mode_damping", "p_b15_mode_fit_residual", "i_rotor_peak_pu", "stable", "wall_time_s",
}  # fmt: skip


def _fault_shape(t, pre, during, post, t_on=T_ON, t_off=T_OFF):
    """pre before t_on, during(t) for t_on <= t < t_off, post(t) from t_off on (env sampling convention)."""
    out = np.full(len(t), float(pre))
    on = (t >= t_on - 1e-9) & (t < t_off - 1e-9)
    after = t >= t_off - 1e-9
    out[on] = during(t[on])
    out[after] = post(t[after])
    return out


def two_area_episode():
    t = env_times(0.5, 11.1)  # fault 1.0-1.1 s, both on the 20 ms grid (up to rounding)
    sig = {
        "p12_pu": _fault_shape(t, 4.0, lambda s: 1.0 + 0 * s, lambda s: 4.0 + ringdown(s, T_OFF, 0.6, 0.08, 0.8)),
        "delta12_rad": _fault_shape(
            t, 0.9, lambda s: 0.9 + 5 * (s - T_ON), lambda s: 0.9 + ringdown(s, T_OFF, 0.6, 0.08, 0.5, 0.0)
        ),  # fmt: skip
        "v_pcc_pu": _fault_shape(t, 1.02, lambda s: 0.3 + 0 * s, lambda s: 1.02 - 0.3 * np.exp(-(s - T_OFF) / 0.1)),
        "i_rotor_pu": _fault_shape(t, 0.8, lambda s: 1.9 - (s - T_ON), lambda s: 0.8 + 0.2 * np.exp(-(s - T_OFF))),
        "q_statcom_mvar": _fault_shape(t, 5.0, lambda s: 180.0 + 0 * s, lambda s: 5.0 + 40 * np.exp(-(s - T_OFF))),
        "p_wind_pu": np.full(len(t), 0.7),  # extra signals are ignored
    }
    rewards = -0.01 * np.abs(sig["p12_pu"][1:] - 4.0)  # one per step after the reset sample
    ref = {"p12_pu": 4.0, "delta12_rad": 0.9, "v_wind_pu": 1.02, "p_wind_pu": 0.7}
    return t, sig, rewards, ref


Z_ON, Z_OFF = 30.0, 30.15  # the paper's Zhangdong fault; 30.15 s is not on the 20 ms grid from 29.5 s


def zhangdong_episode():
    t = env_times(29.5, 38.0)

    def shape(pre, during, post):
        return _fault_shape(t, pre, during, post, Z_ON, Z_OFF)

    sig = {
        "v_b15_pu": shape(1.01, lambda s: 0.6 + 0 * s, lambda s: 1.01 - 0.2 * np.exp(-(s - Z_OFF) / 0.2)),
        "i_b15_pu": shape(0.5, lambda s: 0.9 + 0 * s, lambda s: 0.5 + 0.1 * np.exp(-(s - Z_OFF) / 0.3)),
        # the trip moves the equilibrium from 0.8 to 0.78 pu
        "p_b15_pu": shape(0.8, lambda s: 0.3 + 0 * s, lambda s: 0.78 + ringdown(s, Z_OFF, 1.2, 0.15, 0.3)),
        "i_rotor_pu": shape(0.7, lambda s: 1.6 + 0 * s, lambda s: 0.7 + 0 * s),
    }
    return t, sig, -0.02 * np.ones(len(t) - 1), {"v_b15_pu": 1.01, "p_b15_pu": 0.8}


def test_two_area_episode_metrics_have_the_documented_keys_and_the_known_values():
    t, sig, rewards, ref = two_area_episode()
    m = episode_metrics("two_area", t, sig, rewards, ref, T_ON, T_OFF, True, 1.25)
    assert set(m) == TWO_AREA_KEYS
    assert all(math.isfinite(v) for k, v in m.items() if k != "stable")
    assert m["stable"] is True and m["wall_time_s"] == 1.25
    assert m["cost"] == pytest.approx(-rewards.sum())
    assert m["p12_peak_dev_pu"] == pytest.approx(3.0)  # 4 -> 1 pu during the fault
    assert m["p12_mode_freq_hz"] == pytest.approx(0.6, rel=1e-6)
    assert m["p12_mode_damping"] == pytest.approx(0.08, rel=1e-6)
    assert m["p12_mode_fit_residual"] < 1e-6
    assert m["p12_settling_s"] == pytest.approx(settling_time_s(t, sig["p12_pu"], None, 0.05, T_OFF))
    assert 0.0 < m["p12_settling_s"] < t[-1] - T_OFF
    assert m["delta12_max_swing_rad"] == pytest.approx(0.5, abs=1e-9)  # at clearing: the ringdown starts at its peak
    assert m["v_pcc_min_fault_pu"] == pytest.approx(0.3)
    assert m["v_pcc_recovery_s"] == pytest.approx(0.1 * math.log(0.3 / 0.12), abs=2e-3)  # 1.02 - 0.3 e^-x = 0.9
    assert m["i_rotor_peak_pu"] == pytest.approx(1.9)
    assert m["q_statcom_peak_mvar"] == pytest.approx(180.0)


def test_zhangdong_episode_metrics_have_the_documented_keys_and_the_known_values():
    t, sig, rewards, ref = zhangdong_episode()
    m = episode_metrics("zhangdong", t, sig, rewards, ref, Z_ON, Z_OFF, False, 0.5)
    assert set(m) == ZHANGDONG_KEYS
    assert all(math.isfinite(v) for k, v in m.items() if k != "stable")
    assert m["stable"] is False and m["wall_time_s"] == 0.5
    assert m["cost"] == pytest.approx(0.02 * (len(t) - 1))
    # 8 samples in the fault (30.00 ... 30.14 s), the first post-fault one at 30.16 s
    assert np.count_nonzero((t >= Z_ON - 1e-9) & (t < Z_OFF - 1e-9)) == 8
    e = math.exp(-0.01 / 0.2)  # the voltage deviation at 30.16 s is 0.2 e
    v_int = 7 * 0.02 * 0.41 + 0.01 * (0.41 + 0.2 * e) + 0.2 * 0.2 * e  # trapezoids in the fault, exponential tail
    assert m["v_b15_dev_integral_pu_s"] == pytest.approx(v_int, rel=2e-3)
    ei = math.exp(-0.01 / 0.3)
    i_int = 7 * 0.02 * 0.4 + 0.01 * (0.4 + 0.1 * ei) + 0.1 * 0.3 * ei  # reference: the last pre-fault sample
    assert m["i_b15_dev_integral_pu_s"] == pytest.approx(i_int, rel=2e-3)
    assert m["v_b15_peak_dev_pu"] == pytest.approx(0.41)
    assert m["i_b15_peak_dev_pu"] == pytest.approx(0.4)
    assert m["p_b15_peak_dev_pu"] == pytest.approx(0.5)
    assert m["v_b15_min_fault_pu"] == pytest.approx(0.6)
    # 1.01 - 0.2 exp(-x / 0.2) = 0.9 at x = 0.2 ln(0.2 / 0.11) after clearing
    assert m["v_b15_recovery_s"] == pytest.approx(0.2 * math.log(0.2 / 0.11), abs=2e-3)
    # this ringdown decays by 1e-4 over the fit window, so the small error of the equilibrium estimate (mean of the
    # last 10 %) falls below the automatic order's singular-value threshold and stays unmodelled: a 2e-4 residual
    # and a few 1e-6 bias, still far inside the 1e-3 that matters for a damping figure
    assert m["p_b15_mode_freq_hz"] == pytest.approx(1.2, rel=1e-4)
    assert m["p_b15_mode_damping"] == pytest.approx(0.15, rel=1e-4)
    assert m["p_b15_mode_fit_residual"] < 1e-3
    # settling is about the post-fault equilibrium: about the pre-fault 0.8 pu it would never settle
    assert m["p_b15_settling_s"] == pytest.approx(settling_time_s(t, sig["p_b15_pu"], None, 0.05, Z_OFF))
    assert 0 < m["p_b15_settling_s"] < 5.0
    assert settling_time_s(t, sig["p_b15_pu"], 0.8, 0.05, Z_OFF) == math.inf
    assert m["i_rotor_peak_pu"] == pytest.approx(1.6)
    # an explicit current reference takes precedence over the pre-fault sample
    m2 = episode_metrics("zhangdong", t, sig, rewards, {**ref, "i_b15_pu": 0.45}, Z_ON, Z_OFF, False, 0.5)
    assert m2["i_b15_peak_dev_pu"] == pytest.approx(0.45)


def test_episode_that_ends_during_the_fault_reports_nan_for_the_post_fault_metrics():
    t, sig, rewards, ref = two_area_episode()
    keep = t < 1.06
    short = {k: v[keep] for k, v in sig.items()}
    m = episode_metrics("two_area", t[keep], short, rewards[: keep.sum() - 1], ref, T_ON, T_OFF, False, 0.1)
    assert set(m) == TWO_AREA_KEYS
    for k in ("p12_settling_s", "p12_mode_freq_hz", "p12_mode_damping", "p12_mode_fit_residual", "v_pcc_recovery_s"):
        assert math.isnan(m[k]), k
    assert m["v_pcc_min_fault_pu"] == pytest.approx(0.3) and m["p12_peak_dev_pu"] == pytest.approx(3.0)


def test_mode_fit_of_episode_metrics_starts_after_the_documented_delay():
    t, sig, rewards, ref = two_area_episode()
    m = episode_metrics("two_area", t, sig, rewards, ref, T_ON, T_OFF, True, 1.0)
    direct = dominant_mode_fit(t, sig["p12_pu"], T_OFF + MODE_FIT_DELAY_S)
    assert m["p12_mode_freq_hz"] == direct.frequency_hz and m["p12_mode_damping"] == direct.damping_ratio


@pytest.mark.parametrize("key", ["p12_pu", "v_pcc_pu", "q_statcom_mvar"])
def test_episode_metrics_name_a_missing_or_non_finite_signal(key):
    t, sig, rewards, ref = two_area_episode()
    missing = {k: v for k, v in sig.items() if k != key}
    with pytest.raises(KeyError, match=key):
        episode_metrics("two_area", t, missing, rewards, ref, T_ON, T_OFF, True, 1.0)
    bad = dict(sig)
    bad[key] = sig[key].copy()
    bad[key][40] = math.nan
    with pytest.raises(ValueError, match=f"{key} has 1 non-finite"):
        episode_metrics("two_area", t, bad, rewards, ref, T_ON, T_OFF, True, 1.0)


def test_episode_metrics_reject_a_missing_reference_bad_lengths_times_and_kinds():
    t, sig, rewards, ref = two_area_episode()
    with pytest.raises(KeyError, match="delta12_rad"):
        episode_metrics("two_area", t, sig, rewards, {"p12_pu": 4.0}, T_ON, T_OFF, True, 1.0)
    with pytest.raises(ValueError, match="p12_pu"):
        episode_metrics("two_area", t, sig, rewards, {**ref, "p12_pu": math.inf}, T_ON, T_OFF, True, 1.0)
    with pytest.raises(ValueError, match="i_rotor_pu has 3 samples"):
        episode_metrics("two_area", t, {**sig, "i_rotor_pu": np.ones(3)}, rewards, ref, T_ON, T_OFF, True, 1.0)
    with pytest.raises(ValueError, match="rewards"):
        episode_metrics("two_area", t, sig, np.r_[rewards, math.nan], ref, T_ON, T_OFF, True, 1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        episode_metrics("two_area", t[::-1], sig, rewards, ref, T_ON, T_OFF, True, 1.0)
    with pytest.raises(ValueError, match="kind"):
        episode_metrics("kundur", t, sig, rewards, ref, T_ON, T_OFF, True, 1.0)
    with pytest.raises(ValueError, match="fault_on_s < fault_clear_s"):
        episode_metrics("two_area", t, sig, rewards, ref, T_OFF, T_ON, True, 1.0)
    zt, zsig, zr, zref = zhangdong_episode()
    with pytest.raises(KeyError, match="i_b15_pu"):
        episode_metrics("zhangdong", zt, {k: v for k, v in zsig.items() if k != "i_b15_pu"}, zr, zref, Z_ON, Z_OFF,
                        True, 1.0)  # fmt: skip
