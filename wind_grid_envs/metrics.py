"""Per-episode performance metrics of the benchmark: cost, deviations, settling, damping, voltage recovery.

Pure numpy (no Gymnasium, no torch). Every function takes plain sampled signals, so it works on the ``info``
records of the envs (:func:`wind_grid_envs.envs.grid_env.info_from_measurements`) as well as on simulator
output. Times are in s, signals in the units of the env ``info`` keys (pu, MW, Mvar, rad).

Conventions shared by all functions:

* ``t`` is strictly increasing and every signal has one sample per ``t``; non-finite samples raise
  ``ValueError`` naming the signal.
* A time window ``t >= t_start`` includes samples within ``T_TOL_S`` (1 ns) before ``t_start``, so a sample time
  computed as ``t0 + k * dt`` that lands a rounding error before an event time still counts as being at it.
* At an event instant (fault on or off) the envs' sample shows the network *after* the event, so the fault-on
  window is ``t_on <= t < t_off`` and everything from ``t_off`` on is post-fault.

:func:`episode_metrics` combines them into the flat dict the benchmark CLI reports per episode.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .analysis import pencil_fit
from .envs.tasks import TASKS, one_farm_key

__all__ = [
    "MODE_FIT_DELAY_S",
    "REQUIRED_REFS",
    "REQUIRED_SIGNALS",
    "T_TOL_S",
    "ModeFit",
    "cumulative_cost",
    "deviation_integral",
    "dominant_mode_fit",
    "episode_metrics",
    "max_angle_swing_rad",
    "min_voltage_during",
    "peak_abs_deviation",
    "settling_time_s",
    "voltage_recovery_time_s",
]

#: tolerance on sample times at window edges, s
T_TOL_S = 1e-9
#: the mode fit of :func:`episode_metrics` starts this long after clearing (s), once the fast converter and
#: network transients have decayed (they alias at a 50 Hz control rate) and the electromechanical swing dominates
MODE_FIT_DELAY_S = 0.3
#: the matrix-pencil fit needs at least this many samples (see :func:`wind_grid_envs.analysis.fit_modes`)
_MIN_FIT_SAMPLES = 20


class ModeFit(NamedTuple):
    """Result of :func:`dominant_mode_fit`."""

    frequency_hz: float  # damped frequency f = Im(lambda) / (2 pi), Hz; nan if no mode in the band
    damping_ratio: float  # zeta = -Re(lambda) / |lambda|, dimensionless; nan if no mode in the band
    residual: float  # ||y - y_fit|| / ||y - y_eq|| on the fitted window (see dominant_mode_fit); nan if failed


# -- input checks ---------------------------------------------------------------------------------------------------
def _signal(name: str, y, n: int | None = None) -> np.ndarray:
    """``y`` as a 1-D float array, finite, of length ``n`` (if given); errors name the signal."""
    try:
        a = np.asarray(y, dtype=float)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name} must be numeric: {e}") from None
    if a.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {a.shape}")
    if n is not None and len(a) != n:
        raise ValueError(f"{name} has {len(a)} samples but t has {n}")
    bad = np.flatnonzero(~np.isfinite(a))
    if len(bad):
        raise ValueError(f"{name} has {len(bad)} non-finite sample(s), the first at index {bad[0]} ({a[bad[0]]})")
    return a


def _time(t) -> np.ndarray:
    a = _signal("t", t)
    if len(a) == 0:
        raise ValueError("t is empty")
    if len(a) > 1 and not np.all(np.diff(a) > 0):
        raise ValueError("t must be strictly increasing")
    return a


def _scalar(name: str, x) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a real number, got {x!r}")
    x = float(x)
    if not np.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x}")
    return x


def _band(band) -> float:
    b = _scalar("band", band)
    if not 0 < b < 1:
        raise ValueError(f"band must be in (0, 1), got {b}")
    return b


def _from(t: np.ndarray, t_start: float, what: str) -> np.ndarray:
    """Boolean mask of the samples with t >= t_start (within T_TOL_S); at least one, else ValueError."""
    sel = t >= t_start - T_TOL_S
    if not np.any(sel):
        raise ValueError(f"{what}: no samples at or after t = {t_start} s (t ends at {t[-1]} s)")
    return sel


def _last_exit(t: np.ndarray, x: np.ndarray, level: float, above: bool) -> float:
    """Time at which ``x`` last crosses ``level`` into its good side and stays there (linear interpolation).

    Bad side: ``x > level`` if ``above`` else ``x < level``. Returns t[0] if no sample is on the bad side and
    inf if the last sample is.
    """
    bad = x > level if above else x < level
    idx = np.flatnonzero(bad)
    if len(idx) == 0:
        return float(t[0])
    j = int(idx[-1])
    if j == len(x) - 1:
        return np.inf
    # x[j] is on the bad side, x[j + 1] on the good one (or exactly at the level): the crossing is in between
    frac = (x[j] - level) / (x[j] - x[j + 1])
    return float(t[j] + frac * (t[j + 1] - t[j]))


# -- metrics --------------------------------------------------------------------------------------------------------
def cumulative_cost(rewards: ArrayLike, t: ArrayLike | None = None, window: ArrayLike | None = None) -> float:
    """Cumulative cost ``sum_k -r_k`` of a reward sequence (dimensionless, the rewards' units).

    :param rewards: the per-step rewards r_k (eq. (9)/(11): r <= 0, so the cost is >= 0).
    :param t: the time of each reward (s; the end of its control interval), needed for a time window.
    :param window: ``None`` (all rewards), a boolean mask with one entry per reward, or a pair
        ``(t_lo, t_hi)`` selecting ``t_lo <= t <= t_hi`` (within ``T_TOL_S``; ``t_hi`` may be ``inf``).
    """
    r = _signal("rewards", rewards)
    if window is None:
        return float(-np.sum(r))
    w = np.asarray(window)
    if w.dtype == bool:
        if w.shape != r.shape:
            raise ValueError(f"window mask has shape {w.shape} but rewards has {r.shape}")
        return float(-np.sum(r[w]))
    if w.shape != (2,):
        raise ValueError(f"window must be None, a boolean mask or a (t_lo, t_hi) pair, got {window!r}")
    if t is None:
        raise ValueError("a (t_lo, t_hi) window needs the reward times t")
    tt = _time(t)
    if len(tt) != len(r):
        raise ValueError(f"rewards has {len(r)} samples but t has {len(tt)}")
    lo, hi = float(w[0]), float(w[1])
    if np.isnan(lo) or np.isnan(hi) or hi < lo:
        raise ValueError(f"window must be (t_lo, t_hi) with t_lo <= t_hi, got {window!r}")
    sel = (tt >= lo - T_TOL_S) & (tt <= hi + T_TOL_S)
    return float(-np.sum(r[sel]))


def peak_abs_deviation(y: ArrayLike, y0: float) -> float:
    """Peak absolute deviation ``max_k |y_k - y0|`` from the reference ``y0`` (units of ``y``)."""
    a = _signal("y", y)
    if len(a) == 0:
        raise ValueError("y is empty")
    return float(np.max(np.abs(a - _scalar("y0", y0))))


def max_angle_swing_rad(delta: ArrayLike, delta0: float) -> float:
    """Largest rotor-angle swing ``max_k |delta_k - delta0|`` (rad) from the pre-fault angle difference ``delta0``.

    The angles are used as given (no wrapping): the engine reports loss of synchronism once the rotor-angle
    spread exceeds pi, so a stable record never needs it.
    """
    d = _signal("delta", delta)
    if len(d) == 0:
        raise ValueError("delta is empty")
    return float(np.max(np.abs(d - _scalar("delta0", delta0))))


def settling_time_s(
    t: ArrayLike, y: ArrayLike, y0: float | None = None, band: float = 0.05, t_start: float | None = None
) -> float:
    """Settling time (s after ``t_start``) into a band relative to the peak deviation.

    Definition (the one of :func:`wind_grid_envs.analysis.settling_time`): on the samples with t >= t_start,
    d(t) = |y(t) - y0| and D = max d; the settling time is the last time d crosses down through ``band * D``
    (after which d <= band * D up to the end of the record), minus ``t_start``. The crossing is located by
    linear interpolation between the last sample outside the band and the next one (``analysis.settling_time``
    takes that next sample instead, so it is at most one sample later).

    :param y0: reference the signal settles to; ``None``: its final sample (as ``analysis.settling_time``; use
        this when the disturbance changes the equilibrium, e.g. a line trip).
    :param band: relative band, 0 < band < 1 (0.05: a 5 % band).
    :param t_start: start of the window, s (default: the first sample), usually the fault clearing time.
    :returns: 0.0 if D = 0 (no deviation at all; otherwise the result is at least the time of the peak);
        ``inf`` if the last sample is still outside the band (not settled within the record; impossible with
        ``y0=None``).
    """
    tt = _time(t)
    a = _signal("y", y, len(tt))
    b = _band(band)
    t0 = float(tt[0]) if t_start is None else _scalar("t_start", t_start)
    sel = _from(tt, t0, "settling_time_s")
    ts, ys = tt[sel], a[sel]
    ref = float(ys[-1]) if y0 is None else _scalar("y0", y0)
    d = np.abs(ys - ref)
    peak = float(np.max(d))
    if peak == 0:
        return 0.0
    t_exit = _last_exit(ts, d, b * peak, above=True)
    return max(0.0, t_exit - t0) if np.isfinite(t_exit) else np.inf


def dominant_mode_fit(
    t: ArrayLike, y: ArrayLike, t_start: float, fmin_hz: float = 0.1, fmax_hz: float = 3.0, **fit_kw: Any
) -> ModeFit:
    """Dominant oscillation mode of ``y`` after ``t_start`` by the matrix-pencil method, with the fit quality.

    The window t >= t_start (uniformly sampled, >= 20 samples) is fitted by
    :func:`wind_grid_envs.analysis.pencil_fit` (the fit of :func:`~wind_grid_envs.analysis.fit_modes`):
    y(t) ~ y_eq + Re sum_k c_k exp(lambda_k t) with y_eq the mean of the window's last 10 %. The dominant mode is
    the largest-amplitude oscillatory mode with fmin_hz <= f <= fmax_hz (``analysis.dominant_mode``).

    * frequency_hz: its damped frequency Im(lambda) / (2 pi), Hz.
    * damping_ratio: -Re(lambda) / |lambda| (negative: a growing oscillation).
    * residual: ||y - y_fit||_2 / ||y - y_eq||_2 over the window, y_fit the reconstruction from *all* fitted
      exponentials (oscillatory and aperiodic) plus y_eq. Relative to the deviation from the equilibrium, not to
      ``y`` itself, so an operating-point offset (a tie flow of several pu) does not make any fit look good. 0 for
      a signal the model reproduces exactly; for additive white noise of a well-sized model it is about the
      noise-to-signal RMS ratio. 0 if y is constant on the window.

    :param fit_kw: ``order`` / ``rel_sv`` for the model order (default: singular values above 1e-3 of the
        largest, right for noise-free simulated signals; give a small ``order`` for noisy measurements).
    :returns: ``ModeFit``; frequency and damping are nan if no oscillatory mode lies in the band, all three nan if
        the least-squares fit fails (an ill-sized model on noisy data).
    """
    tt = _time(t)
    a = _signal("y", y, len(tt))
    t0 = _scalar("t_start", t_start)
    lo, hi = _scalar("fmin_hz", fmin_hz), _scalar("fmax_hz", fmax_hz)
    if not 0 <= lo <= hi:
        raise ValueError(f"need 0 <= fmin_hz <= fmax_hz, got {lo}, {hi}")
    sel = _from(tt, t0, "dominant_mode_fit")
    if np.count_nonzero(sel) < _MIN_FIT_SAMPLES:
        raise ValueError(f"dominant_mode_fit: {np.count_nonzero(sel)} samples after t = {t0} s, need >= 20")
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            fit = pencil_fit(tt[sel], a[sel], **fit_kw)
    except np.linalg.LinAlgError:
        return ModeFit(np.nan, np.nan, np.nan)
    if not np.isfinite(fit.residual):
        return ModeFit(np.nan, np.nan, np.nan)
    for md in fit.modes():
        if lo <= md.freq_hz <= hi:
            return ModeFit(float(md.freq_hz), float(md.damping_ratio), fit.residual)
    return ModeFit(np.nan, np.nan, fit.residual)


def min_voltage_during(t: ArrayLike, v: ArrayLike, t_on: float, t_off: float) -> float:
    """Lowest voltage (units of ``v``, pu) during the fault: the samples with ``t_on <= t < t_off``.

    The sample at ``t_off`` is excluded: it shows the network after clearing. Raises ``ValueError`` if no sample
    falls in the fault window (a control interval longer than the fault).
    """
    tt = _time(t)
    a = _signal("v", v, len(tt))
    on, off = _scalar("t_on", t_on), _scalar("t_off", t_off)
    if off <= on:
        raise ValueError(f"need t_on < t_off, got {on}, {off}")
    sel = (tt >= on - T_TOL_S) & (tt < off - T_TOL_S)
    if not np.any(sel):
        raise ValueError(f"min_voltage_during: no samples in the fault window [{on}, {off}) s")
    return float(np.min(a[sel]))


def voltage_recovery_time_s(t: ArrayLike, v: ArrayLike, t_clear: float, level: float = 0.9) -> float:
    """Voltage recovery time: s from ``t_clear`` until ``v`` stays at or above ``level`` (absolute, units of v).

    On the samples with t >= t_clear: the last time v crosses up through ``level`` (linear interpolation between
    the last sample below it and the next one), minus t_clear. 0.0 if v is never below ``level`` after clearing;
    ``inf`` if the last sample is still below (not recovered within the record).
    """
    tt = _time(t)
    a = _signal("v", v, len(tt))
    tc = _scalar("t_clear", t_clear)
    lvl = _scalar("level", level)
    sel = _from(tt, tc, "voltage_recovery_time_s")
    ts, vs = tt[sel], a[sel]
    if not np.any(vs < lvl):
        return 0.0
    t_rec = _last_exit(ts, vs, lvl, above=False)
    return max(0.0, t_rec - tc) if np.isfinite(t_rec) else np.inf


def deviation_integral(t: ArrayLike, y: ArrayLike, y0: float, t_start: float) -> float:
    """Integral of the absolute deviation ``int_{t_start}^{t_end} |y(t) - y0| dt`` (units of y times s).

    Trapezoidal rule on the samples with t >= t_start (t_end: the last sample); 0.0 for a single sample.
    """
    tt = _time(t)
    a = _signal("y", y, len(tt))
    sel = _from(tt, _scalar("t_start", t_start), "deviation_integral")
    d = np.abs(a[sel] - _scalar("y0", y0))
    ts = tt[sel]
    return float(np.sum(0.5 * (d[1:] + d[:-1]) * np.diff(ts)))


# -- one episode ----------------------------------------------------------------------------------------------------
#: signals episode_metrics needs, per kind: each task's published ``metric_signals`` (wind_grid_envs/envs/tasks.py)
REQUIRED_SIGNALS = {name: task.metric_signals for name, task in TASKS.items()}
#: pre-fault references episode_metrics needs, per kind: each task's ``metric_refs`` (i_b15_pu is optional: see
#: episode_metrics)
REQUIRED_REFS = {name: task.metric_refs for name, task in TASKS.items()}


def _mode_keys(prefix: str, t, y, t_fit: float) -> dict:
    n = np.count_nonzero(t >= t_fit - T_TOL_S)
    fit = dominant_mode_fit(t, y, t_fit) if n >= _MIN_FIT_SAMPLES else ModeFit(np.nan, np.nan, np.nan)
    return {
        f"{prefix}_mode_freq_hz": fit.frequency_hz,
        f"{prefix}_mode_damping": fit.damping_ratio,
        f"{prefix}_mode_fit_residual": fit.residual,
    }


def _after(t, t0) -> bool:
    return bool(np.any(t >= t0 - T_TOL_S))


def episode_metrics(
    kind: str,
    t: ArrayLike,
    signals: Mapping[str, np.ndarray],
    rewards: ArrayLike,
    ref: Mapping[str, float],
    fault_on_s: float,
    fault_clear_s: float,
    stable: bool,
    wall_time_s: float,
) -> dict[str, float | bool]:
    """The benchmark's metrics of one episode as a flat dict (floats and the bool ``stable``).

    :param kind: ``"two_area"``, ``"two_area_wecc"``, ``"zhangdong"``, ``"ieee39_wind"`` or ``"one_farm"`` (the
        Zhangdong keys, ``b15`` named ``farm_bus`` in the voltage's keys and ``farm`` in the current's and power's).
    :param t: sample times, s (the env ``info["t"]`` of every step, optionally with the reset sample first).
    :param signals: the env ``info`` signals by key, one sample per ``t`` (see ``REQUIRED_SIGNALS``).
    :param rewards: the episode's rewards; ``cost`` is their whole sum (select a window before calling, or use
        :func:`cumulative_cost` directly).
    :param ref: the pre-fault references, env ``info["ref"]`` (see ``REQUIRED_REFS``).
    :param fault_on_s, fault_clear_s: fault application and clearing times, s.
    :param stable: the episode ended without loss of stability.
    :param wall_time_s: wall-clock time of the episode, s.

    Keys, two-area (P12 = tie power area 1 -> 2 in pu of one unit's rating, delta12 = G1-G3 angle):

    * ``cost``: sum of -r.
    * ``p12_peak_dev_pu``: max |P12 - P12_ref| from the fault on.
    * ``p12_settling_s``: :func:`settling_time_s` of P12 from clearing, 5 % band, about its final value (the
      post-fault equilibrium, which a line trip moves away from the pre-fault one).
    * ``p12_mode_freq_hz``, ``p12_mode_damping``, ``p12_mode_fit_residual``: :func:`dominant_mode_fit` of P12
      from ``MODE_FIT_DELAY_S`` after clearing, 0.1-3 Hz.
    * ``delta12_max_swing_rad``: max |delta12 - delta12_ref| from the fault on.
    * ``v_pcc_min_fault_pu``: :func:`min_voltage_during` the fault of the PCC voltage ``v_pcc_pu``.
    * ``v_pcc_recovery_s``: :func:`voltage_recovery_time_s` of it to 0.9 pu from clearing.
    * ``i_rotor_peak_pu``: max |DFIG rotor current| over the record.
    * ``q_statcom_peak_mvar``: max |STATCOM reactive power| over the record, Mvar.
    * ``stable``, ``wall_time_s``.

    Keys, Zhangdong (bus 15 = the farm's 35 kV bus; its active power P_B15 plays the role of the tie power):

    * ``cost``.
    * ``v_b15_dev_integral_pu_s``, ``i_b15_dev_integral_pu_s``: :func:`deviation_integral` of the bus-15 voltage
      and current from the fault on, pu s.
    * ``v_b15_peak_dev_pu``, ``i_b15_peak_dev_pu``, ``p_b15_peak_dev_pu``: peak |deviation| from the fault on.
    * ``v_b15_min_fault_pu``, ``v_b15_recovery_s``: as the two-area PCC voltage keys.
    * ``p_b15_settling_s``, ``p_b15_mode_freq_hz``, ``p_b15_mode_damping``, ``p_b15_mode_fit_residual``: as P12.
    * ``i_rotor_peak_pu``, ``stable``, ``wall_time_s``.

    Keys, IEEE 39-bus with three farms (``ieee39_wind``; P_tie area 1 -> 2 and P_G10, G10's export, in pu of one
    unit's rating; delta = G5 - G10):

    * ``cost``; ``p_tie_peak_dev_pu``, ``p_tie_settling_s`` and ``p_tie_mode_*`` as P12; ``p_g10_peak_dev_pu`` and
      ``p_g10_mode_*`` (the 0.64 Hz inter-area mode's path); ``delta_max_swing_rad``;
    * ``v_farm_min_fault_pu``: the lowest farm terminal voltage during the fault; ``v_farm_recovery_s``: the
      latest of the farms' recovery to 0.9 pu; ``i_rotor_peak_pu``: the largest farm rotor current;
    * ``stable``, ``wall_time_s``.

    The env reports no pre-fault bus-15 current: ``ref["i_b15_pu"]`` is used if present, else the last sample
    before the fault (the episode starts in the pre-fault steady state).

    A metric whose window has no samples (an episode that ended before clearing, a control interval longer than
    the fault) or too few for the mode fit is nan. Raises ``KeyError`` naming a missing signal or reference and
    ``ValueError`` naming a non-finite or mis-sized one.
    """
    if kind not in REQUIRED_SIGNALS:
        raise ValueError(f"kind must be one of {sorted(REQUIRED_SIGNALS)}, got {kind!r}")
    tt = _time(t)
    n = len(tt)
    for key in REQUIRED_SIGNALS[kind]:
        if key not in signals:
            raise KeyError(f"episode_metrics({kind!r}) needs signal {key!r}; got {sorted(signals)}")
    for key in REQUIRED_REFS[kind]:
        if key not in ref:
            raise KeyError(f"episode_metrics({kind!r}) needs reference ref[{key!r}]; got {sorted(ref)}")
    if kind == "one_farm":  # the Zhangdong task's metrics under the one-farm task's names (envs/tasks.py)
        back = {one_farm_key(k): k for k in REQUIRED_SIGNALS["zhangdong"]}  # the refs are among the signals
        out = episode_metrics("zhangdong", t, {back.get(k, k): v for k, v in signals.items()}, rewards,
                              {back.get(k, k): v for k, v in ref.items()}, fault_on_s, fault_clear_s, stable,
                              wall_time_s)  # fmt: skip
        return {one_farm_key(k): v for k, v in out.items()}
    sig = {key: _signal(key, signals[key], n) for key in REQUIRED_SIGNALS[kind]}
    r0 = {key: _scalar(f"ref[{key!r}]", ref[key]) for key in REQUIRED_REFS[kind]}
    t_on = _scalar("fault_on_s", fault_on_s)
    t_off = _scalar("fault_clear_s", fault_clear_s)
    if t_off <= t_on:
        raise ValueError(f"need fault_on_s < fault_clear_s, got {t_on}, {t_off}")
    if not isinstance(stable, (bool, np.bool_)):
        raise ValueError(f"stable must be a bool, got {stable!r}")
    wall = _scalar("wall_time_s", wall_time_s)
    if wall < 0:
        raise ValueError(f"wall_time_s must be >= 0, got {wall}")
    nan = float("nan")
    faulted = tt >= t_on - T_TOL_S
    in_fault = faulted & (tt < t_off - T_TOL_S)
    cleared = _after(tt, t_off)

    def peak_from_fault(key: str, y0: float) -> float:
        return peak_abs_deviation(sig[key][faulted], y0) if np.any(faulted) else nan

    def voltage_keys(prefix: str, key: str) -> dict:
        return {
            f"{prefix}_min_fault_pu": float(np.min(sig[key][in_fault])) if np.any(in_fault) else nan,
            f"{prefix}_recovery_s": voltage_recovery_time_s(tt, sig[key], t_off) if cleared else nan,
        }

    def power_keys(prefix: str, key: str) -> dict:
        out = {f"{prefix}_settling_s": settling_time_s(tt, sig[key], None, 0.05, t_off) if cleared else nan}
        out.update(_mode_keys(prefix, tt, sig[key], t_off + MODE_FIT_DELAY_S))
        return out

    out: dict[str, float | bool] = {"cost": cumulative_cost(rewards)}
    if kind in ("two_area", "two_area_wecc"):
        out["p12_peak_dev_pu"] = peak_from_fault("p12_pu", r0["p12_pu"])
        out.update(power_keys("p12", "p12_pu"))
        swing = max_angle_swing_rad(sig["delta12_rad"][faulted], r0["delta12_rad"]) if np.any(faulted) else nan
        out["delta12_max_swing_rad"] = swing
        out.update(voltage_keys("v_pcc", "v_pcc_pu"))
        if kind == "two_area":
            out["i_rotor_peak_pu"] = float(np.max(np.abs(sig["i_rotor_pu"])))
        else:  # the WECC plant's converter current
            out["i_conv_peak_pu"] = float(np.max(np.abs(sig["i_conv_pu"])))
        out["q_statcom_peak_mvar"] = float(np.max(np.abs(sig["q_statcom_mvar"])))
    elif kind == "ieee39_wind":
        for name in ("p_tie", "p_g10"):
            out[f"{name}_peak_dev_pu"] = peak_from_fault(f"{name}_pu", r0[f"{name}_pu"])
        out.update(power_keys("p_tie", "p_tie_pu"))
        out.update(_mode_keys("p_g10", tt, sig["p_g10_pu"], t_off + MODE_FIT_DELAY_S))
        swing = max_angle_swing_rad(sig["delta_5_10_rad"][faulted], r0["delta_5_10_rad"]) if np.any(faulted) else nan
        out["delta_max_swing_rad"] = swing
        farms = [voltage_keys("v", f"v_w{j}_pu") for j in (1, 2, 3)]
        out["v_farm_min_fault_pu"] = float(np.min([f["v_min_fault_pu"] for f in farms]))
        out["v_farm_recovery_s"] = float(np.max([f["v_recovery_s"] for f in farms]))
        out["i_rotor_peak_pu"] = float(max(np.max(np.abs(sig[f"i_rotor_w{j}_pu"])) for j in (1, 2, 3)))
    else:
        if "i_b15_pu" in ref:
            i0 = _scalar("ref['i_b15_pu']", ref["i_b15_pu"])
        else:
            pre = np.flatnonzero(tt < t_on - T_TOL_S)
            if len(pre) == 0:
                raise ValueError("i_b15_pu: no pre-fault sample and no ref['i_b15_pu'] to take the reference from")
            i0 = float(sig["i_b15_pu"][pre[-1]])
        v0 = r0["v_b15_pu"]
        has = np.any(faulted)
        out["v_b15_dev_integral_pu_s"] = deviation_integral(tt, sig["v_b15_pu"], v0, t_on) if has else nan
        out["i_b15_dev_integral_pu_s"] = deviation_integral(tt, sig["i_b15_pu"], i0, t_on) if has else nan
        out["v_b15_peak_dev_pu"] = peak_from_fault("v_b15_pu", v0)
        out["i_b15_peak_dev_pu"] = peak_from_fault("i_b15_pu", i0)
        out["p_b15_peak_dev_pu"] = peak_from_fault("p_b15_pu", r0["p_b15_pu"])
        out.update(voltage_keys("v_b15", "v_b15_pu"))
        out.update(power_keys("p_b15", "p_b15_pu"))
        out["i_rotor_peak_pu"] = float(np.max(np.abs(sig["i_rotor_pu"])))
    out["stable"] = bool(stable)
    out["wall_time_s"] = wall
    return out
