"""Compiled env step of the env core: actions in, one control interval of the engine, measurements,
deviations, lag history, observation and reward out, for the whole batch in one call.

Kept out of ``sim`` (it is env logic) but compiled, because numpy on arrays of a few elements costs more than the
simulation step. Each slot is processed in a fixed order, so results are bit-identical for any batch size.
"""

from __future__ import annotations

import math

import numpy as np

from ..sim.engine import kernel
from ..sim.engine.arena import B_MEAS, B_STATUS, B_T_END, B_VA, B_X, batch0, batch1, batch2, view1, view2
from ..sim.jit import njit

#: ``envf`` entries of :func:`env_step` (float64): then from ``EF_ACT_SCALE`` the physical value of +1 of each action
#: element (pu: a farm's Delta Q_ref limit, a STATCOM's Delta V_ref limit)
EF_T_START, EF_DT, EF_ANGLE_W, EF_OBS_LIMIT, EF_ACT_SCALE = range(5)
#: ``envi`` entries (int64). ``EI_ANGLE_COL``: the measurement column of the reward's angle term (-1: the task has
#: none). From ``EI_ACT``, three per action element: the arena block, row and column it drives (the engine's named
#: input port, ``Simulation.input_port``, of the task's ``action_inputs``): a farm's Delta Q_ref, a STATCOM's
#: Delta V_ref
EI_DELAY, EI_N_ACT, EI_N_STEPS, EI_ANGLE_COL, EI_ACT = range(5)

#: the env core's arrays, packed into an arena of their own (:func:`..sim.engine.arena.pack`) so the compiled step
#: takes them as three arrays: (name, array, source, dimensions per slot) as in the engine's ``arena.BLOCKS``;
#: "const" one copy for the batch, "state" and "input" one per slot, kept across steps or written before each,
#: "output" one per slot, written by each step. The observation is kept in float64 and returned as float32 (the
#: same rounding as a float32 store)
ENV_BLOCKS = (
    ("envf", "f", "const", 1),  # EF_*
    ("envi", "i", "const", 1),  # EI_*
    ("scale", "f", "const", 1),  # each signal's observation scale (n_sig,)
    ("sig_unit", "f", "const", 1),  # each signal's unit factor (n_sig,)
    ("lag_w", "f", "const", 1),  # the reward's weights of the signals at t, t-1, t-2 (3,)
    ("queue", "f", "state", 2),  # the delay queue of actions (delay + 1, n_act)
    ("applied", "f", "state", 1),  # the actions in force (n_act,)
    ("k", "i", "state", 0),  # control steps taken in the episode
    ("ref", "f", "state", 1),  # the pre-fault measurements (n_meas,)
    ("hist", "f", "state", 2),  # the deviations at t, t-1, t-2 (3, n_sig), noise-free
    ("hist_obs", "f", "state", 2),  # as observed, with noise
    ("last_obs", "f", "state", 1),  # the last observation (obs_dim,)
    ("noise", "f", "input", 1),  # this step's measurement noise (n_sig,)
    ("obs", "f", "output", 1),  # the observation (obs_dim,)
    ("reward", "f", "output", 0),
    ("terminated", "i", "output", 0),  # 1 terminated (the engine stopped, or a measurement is not finite)
    ("truncated", "i", "output", 0),  # 1 at the episode's last step, not terminated
    ("clipped", "i", "output", 0),  # how many of the slot's action elements lay outside [-1, 1]
)
(E_ENVF, E_ENVI, E_SCALE, E_SIG_UNIT, E_LAG_W, E_QUEUE, E_APPLIED, E_K, E_REF, E_HIST, E_HIST_OBS, E_LAST_OBS,
 E_NOISE, E_OBS, E_REWARD, E_TERMINATED, E_TRUNCATED, E_CLIPPED) = range(len(ENV_BLOCKS))  # fmt: skip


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
        terminated[b] = 1 if status[b] != 0 or not finite[b] else 0
        truncated[b] = 1 if k[b] >= envi[EI_N_STEPS] and terminated[b] == 0 else 0
        for i in range(obs.shape[1]):
            last_obs[b, i] = obs[b, i]


@njit
def env_step(actions, etab, ef, ei, tab, fpar, cpar, ipar):
    """One control interval of every slot in one call: :func:`begin_step` (returns the flat index of a
    non-finite action element, nothing changed), the engine to each slot's ``t_end`` (the advance kernel
    :func:`..sim.engine.kernel.advance_serial`, no records), the planned measurements
    (:func:`..sim.engine.kernel.measure_serial`) and :func:`end_step`; -1. ``etab``, ``ef``, ``ei``: the env
    core's arena (:data:`ENV_BLOCKS`); ``tab``, ``fpar``, ``cpar``, ``ipar``: the engine's (``Simulation.arena``).

    Serial kernels only: a cached function that calls numba's threaded (``parallel=True``) kernels segfaults
    when it is loaded from the on-disk cache (measured with numba 0.68; tests/test_compiled_step.py loads it in
    fresh processes), so a threaded batch takes :func:`begin_step`, the threaded kernels and :func:`end_step`
    as three calls (``EnvCore.step``)."""
    envf, envi = view1(etab, ef, E_ENVF, 0), view1(etab, ei, E_ENVI, 0)
    k, t_end = batch0(etab, ei, E_K), batch0(tab, fpar, B_T_END)
    bad = begin_step(actions, batch0(etab, ei, E_CLIPPED), batch2(etab, ef, E_QUEUE), batch1(etab, ef, E_APPLIED),
                     envf, envi, k, t_end, tab, fpar)  # fmt: skip
    if bad >= 0:
        return bad
    nb, nx = batch1(tab, fpar, B_X).shape
    na = batch1(tab, cpar, B_VA).shape[1]
    kernel.advance_serial(tab, fpar, cpar, ipar, np.empty(0), np.empty((nb, 0, nx)),
                          np.empty((nb, 0, na), np.complex128), np.empty((nb, 0, na), np.complex128),
                          np.empty((nb, 0), np.int64), np.zeros(nb, np.int64))  # fmt: skip
    kernel.measure_serial(tab, fpar, cpar, ipar)
    end_step(batch1(tab, fpar, B_MEAS), batch0(tab, ipar, B_STATUS), envf, envi, k,
             batch1(etab, ef, E_REF), batch2(etab, ef, E_HIST), batch2(etab, ef, E_HIST_OBS),
             batch1(etab, ef, E_NOISE), view1(etab, ef, E_SCALE, 0), view1(etab, ef, E_SIG_UNIT, 0),
             view1(etab, ef, E_LAG_W, 0), batch1(etab, ef, E_LAST_OBS), batch1(etab, ef, E_OBS),
             batch0(etab, ef, E_REWARD), batch0(etab, ei, E_TERMINATED), batch0(etab, ei, E_TRUNCATED))  # fmt: skip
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
