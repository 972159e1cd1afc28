"""Compiled env step of the env core: actions in, one control interval of the engine, measurements,
deviations, lag history, observation and reward out, for the whole batch in one call.

Kept out of ``sim`` (it is env logic) but compiled, because numpy on arrays of a few elements costs more than the
simulation step. Each slot is processed in a fixed order, so results are bit-identical for any batch size.
"""

from __future__ import annotations

import math

import numpy as np

from ..sim.engine import kernel
from ..sim.engine.arena import view2
from ..sim.engine.simulation import KERNEL_ARG_NAMES
from ..sim.jit import njit

#: ``envf`` entries of :func:`env_step` (float64): then from ``EF_ACT_SCALE`` the physical value of +1 of each action
#: element (pu: a farm's Delta Q_ref limit, a STATCOM's Delta V_ref limit)
EF_T_START, EF_DT, EF_ANGLE_W, EF_OBS_LIMIT, EF_ACT_SCALE = range(5)
#: ``envi`` entries (int64). ``EI_ANGLE_COL``: the measurement column of the reward's angle term (-1: the task has
#: none). From ``EI_ACT``, three per action element: the arena block, row and column it drives (the engine's named
#: input port, ``Simulation.input_port``, of the task's ``action_inputs``): a farm's Delta Q_ref, a STATCOM's
#: Delta V_ref
EI_DELAY, EI_N_ACT, EI_N_STEPS, EI_ANGLE_COL, EI_ACT = range(5)
#: positions in the advance kernel's arguments (``Simulation.kernel_args``, in ``KERNEL_ARG_NAMES``' order)
ADV_STATUS, ADV_T_END, ADV_TAB, ADV_FPAR = (KERNEL_ARG_NAMES.index(n) for n in ("status", "t_end", "tab", "fpar"))


@njit
def check_actions(actions, clipped):
    """-1 if every element of ``actions`` (B, n_act) is finite, else the flat index of the first that is not;
    ``clipped[b]``: how many of row b's elements lie outside [-1, 1]."""
    for b in range(actions.shape[0]):
        clipped[b] = 0
        for a in range(actions.shape[1]):
            v = actions[b, a]
            if not math.isfinite(v):
                return b * actions.shape[1] + a
            if v > 1.0 or v < -1.0:
                clipped[b] += 1
    return -1


@njit
def apply_actions(actions, queue, applied, envf, envi, k, t_end, tab, fpar):
    """Push ``actions`` (B, n_act, finite), clipped to [-1, 1], through the delay queue, write the applied ones
    into their targets (``envi``'s blocks and columns of the engine's arena ``tab``, ``fpar``: the farm's or plant's
    Delta Q_ref, the STATCOM's Delta V_ref, pu), count the step and set each slot's target time ``t_end``."""
    delay = envi[EI_DELAY]
    n_act = envi[EI_N_ACT]
    for b in range(actions.shape[0]):
        for a in range(n_act):
            v = min(max(actions[b, a], -1.0), 1.0)
            if delay > 0:
                for j in range(queue.shape[1] - 1):
                    queue[b, j, a] = queue[b, j + 1, a]
                queue[b, queue.shape[1] - 1, a] = v
                applied[b, a] = queue[b, 0, a]
            else:
                applied[b, a] = v
        for a in range(n_act):
            i = EI_ACT + 3 * a
            view2(tab, fpar, envi[i], b)[envi[i + 1], envi[i + 2]] = applied[b, a] * envf[EF_ACT_SCALE + a]
        k[b] += 1
        t_end[b] = envf[EF_T_START] + k[b] * envf[EF_DT]


@njit
def begin_step(actions, clipped, queue, applied, envf, envi, k, t_end, tab, fpar):
    """:func:`check_actions` (a non-finite element: nothing changes and its flat index is returned), then
    :func:`apply_actions`; -1."""
    bad = check_actions(actions, clipped)
    if bad >= 0:
        return bad
    apply_actions(actions, queue, applied, envf, envi, k, t_end, tab, fpar)
    return -1


@njit
def end_step(meas, status, envf, envi, k, ref, hist, hist_obs, noise, scale, sig_unit, lag_w, last_obs, obs, reward,
             terminated, truncated):  # fmt: skip
    """After the engine and the measurements: :func:`post_step` and the episode flags, terminated when the engine
    stopped or a measurement is not finite, truncated at the last step otherwise."""
    finite = np.empty(obs.shape[0], np.bool_)
    post_step(meas, ref, hist, hist_obs, noise, scale, sig_unit, envi[EI_ANGLE_COL], lag_w, envf[EF_ANGLE_W],
              envf[EF_OBS_LIMIT], last_obs, obs, reward, finite)  # fmt: skip
    for b in range(obs.shape[0]):
        terminated[b] = status[b] != 0 or not finite[b]
        truncated[b] = k[b] >= envi[EI_N_STEPS] and not terminated[b]
        for i in range(obs.shape[1]):
            last_obs[b, i] = obs[b, i]


@njit
def env_step(actions, clipped, queue, applied, envf, envi, k, ref, hist, hist_obs, noise, scale, sig_unit, lag_w,
             last_obs, obs, reward, terminated, truncated, adv, meas_args):  # fmt: skip
    """One control interval of every slot in one call: :func:`begin_step` (returns the flat index of a
    non-finite action element, nothing changed), the engine to each slot's ``t_end`` (``adv``: the arguments of
    :func:`..sim.engine.kernel.advance_serial`, ``Simulation.kernel_args``), the planned measurements
    (``meas_args``, ``Simulation.measure_args``; the last is the output) and :func:`end_step`; -1.

    Serial kernels only: a cached function that calls numba's threaded (``parallel=True``) kernels segfaults
    when it is loaded from the on-disk cache (measured with numba 0.68; tests/test_compiled_step.py loads it in
    fresh processes), so a threaded batch takes :func:`begin_step`, the threaded kernels and :func:`end_step`
    as three calls (``EnvCore.step``)."""
    bad = begin_step(actions, clipped, queue, applied, envf, envi, k, adv[ADV_T_END], adv[ADV_TAB], adv[ADV_FPAR])
    if bad >= 0:
        return bad
    kernel.advance_serial(*adv)
    kernel.measure_serial(*meas_args)
    end_step(meas_args[-1], adv[ADV_STATUS], envf, envi, k, ref, hist, hist_obs, noise, scale, sig_unit, lag_w,
             last_obs, obs, reward, terminated, truncated)  # fmt: skip
    return -1


@njit
def post_step(meas, ref, hist, hist_obs, noise, scale, sig_unit, angle_col, lag_w, angle_w, obs_limit,
              last_obs, obs_out, rew_out, finite_out):  # fmt: skip
    """Update ``hist``/``hist_obs`` (B, 3, n_sig) with this step's deviations and fill ``obs_out`` (B, 3 n_sig),
    ``rew_out`` (B,) and ``finite_out`` (B,). Signal s is (meas[:, s] - ref[:, s]) * sig_unit[s], the task's
    (two-area [V_wind, P_wind, P12 in pu of a unit's rating], Zhangdong [V_B15, P_B15], IEEE 39-bus [each farm's
    V and P, the tie powers]); the reward's angle term,
    if ``angle_col`` >= 0, is the deviation of that measurement column (the two-area rotor-angle difference)."""
    nb, _, ns = hist.shape
    sig = np.zeros(ns)
    for b in range(nb):
        ok = True
        for c in range(meas.shape[1]):
            if not math.isfinite(meas[b, c]):
                ok = False
        for s in range(ns):
            d = (meas[b, s] - ref[b, s]) * sig_unit[s]
            sig[s] = d if ok else 0.0
        d12 = (meas[b, angle_col] - ref[b, angle_col]) if (angle_col >= 0 and ok) else 0.0
        finite_out[b] = ok
        for s in range(ns):
            hist[b, 2, s] = hist[b, 1, s]
            hist[b, 1, s] = hist[b, 0, s]
            hist[b, 0, s] = sig[s]
            hist_obs[b, 2, s] = hist_obs[b, 1, s]
            hist_obs[b, 1, s] = hist_obs[b, 0, s]
            hist_obs[b, 0, s] = sig[s] + noise[b, s]
        r = 0.0
        for s in range(ns):
            for lag in range(3):
                r -= lag_w[lag] * hist[b, lag, s] ** 2
        if angle_col >= 0:
            r -= angle_w * d12 * d12
        rew_out[b] = r
        for s in range(ns):
            for lag in range(3):
                z = hist_obs[b, lag, s] / scale[s]
                z = min(max(z, -obs_limit), obs_limit)
                obs_out[b, s * 3 + lag] = z if ok else last_obs[b, s * 3 + lag]
