"""Compiled engine: machine and control equations, network solution, RK4 stepping of a batch.

Method: partitioned explicit. The network (lines, shunts, constant-impedance loads, fault admittances and every
machine's sub-transient Norton admittance) is linear and pre-factorised for each topology as the impedance matrix
``Zaa`` seen from the "active" buses (machine buses and buses with voltage-dependent loads). At each RK stage the
machines' Norton currents give the active-bus voltages V_a = Zaa @ I_a; voltage-dependent loads are solved by
a small damped Newton iteration on their buses. States advance with the classical 4th-order Runge-Kutta
method on a fixed grid t0 + k*h (with a step schedule, ``n_coarse`` > 1: steps of h within ``window`` s after
each event, otherwise to the next point of the grid t0 + k*n_coarse*h); events split a step at their exact time.

Equations (all on the system base, time in s):

* GENROU, as PSS/E and ANDES 2.0 define it (stator transients neglected, x''d = x''q, quadratic saturation of the
  air-gap flux |psi''|): see :func:`genrou_eval`.
* GENCLS: constant e'q behind ra + j x'd with the swing equation.
* Exciters (:mod:`..models.exciters`): EXDC2 (IEEE 421.5-1992 DC2A as PSS/E/ANDES implement it, the field
  voltage multiplied by speed), IEEEX1 (DC1A), and Kundur's thyristor exciter with transient gain reduction
  ST_TGR (Kundur (1994) Example 12.6 / Fig. 12.13).
* PSSs: Kundur's lead-lag PSS (:mod:`..models.pss`) and IEEEST (:mod:`..models.ieeest`).
* Governors (:mod:`..models.governors`): TGOV1 (PSS/E) and TGOV1N, valve lag with anti-windup limits, then
  lead-lag (T2, T3), with turbine damping Dt.
* POD (:mod:`.pod`): the same gain, washout and two lead-lags on a measured deviation (tie power, a bus voltage,
  a farm's power), its limited output added to a farm's Delta Q_ref or a STATCOM's Delta V_ref. Its states follow
  the STATCOMs' in the state vector; it is evaluated after the network solution and before the converters.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from ..jit import njit, njit_parallel
from ..models.busfreq import busfreq_eval
from ..models.dfig import dfig_clamp, dfig_eval
from ..models.exciters import (
    NS_EXC,
    exciter_clamp,
    exciter_eval,
    field_voltage,
)
from ..models.governors import (
    governor_clamp,
    governor_eval,
    mech_torque,
)
from ..models.ieeest import IA_MACHINE, ieeest_device
from ..models.layout import (
    D_WG,
    F_BUSFREQ,
    F_DFIG,
    F_EXCITER,
    F_GOVERNOR,
    F_IEEEST,
    F_MACHINE,
    F_POD,
    F_PSS,
    F_STATCOM,
    F_WECC,
    FT_COUNT,
    FT_STATE0,
    FT_WIDTH,
    MC_EXC,
    MC_GOV,
    MC_PSS,
    MP_D,
    MP_IM,
    MP_WB,
    MT_GENROU,
    NDS,
    NS_BUSFREQ,
    NS_DFIG,
    NS_IEEEST,
    NS_MACH,
    NS_POD,
    NS_STAT,
    NS_WECC,
    NSS,
    PA_OUT,
    PA_OUT_IDX,
    PD_U0,
    PO_FARM_DQ,
    PO_STATCOM_DV,
    S_DELTA,
    S_E1D,
    S_E1Q,
    S_E2D,
    S_E2Q,
    S_OMEGA,
    ST_LOST_SYNC,
    ST_NETWORK,
    ST_NONFINITE,
    ST_OK,
    ST_WIND,
    DeviceArrays,
    control_state,
    first_state,
)
from ..models.machines import fill_trig, genrou_eval
from ..models.pod import pod_eval, pod_input
from ..models.pss import (
    NS_PSS,
    pss_eval,
    pss_output,
)
from ..models.statcom import statcom_eval
from ..models.wecc import N_ALG, plant_inputs, wecc_algebra, wecc_clamp, wecc_eval, wecc_signal, wecc_update
from ..network.netsolve import n_nonlinear, solve_network
from .arena import (
    B_DFIG_A,
    B_DFIG_PARAMS,
    B_FAM,
    B_GEN_A,
    B_GEN_ON,
    B_MACHINE_PARAMS,
    B_MCTL,
    B_MTYPE,
    B_NL_A,
    B_NLP,
    B_POD_A,
    B_STAT_A,
    B_STATCOM_PARAMS,
    B_WECC_A,
    B_WECC_PARAMS,
    B_ZAA,
    B_ZBA,
    device_arrays,
    in_network,
    machine_arrays,
    plan_views,
    state_views,
    view1,
    view2,
    view3,
)
from .exponential import (
    ETD_A,
    ETD_E,
    ETD_E2,
    ETD_F1,
    ETD_F2,
    ETD_F3,
    ETD_Q,
    ETD_ROWS,
    etd_coefficients,
    lag_rates,
)

#: length of the per-evaluation scratch buffer: the largest of the families' (the WECC chain's algebra)
BUF_LEN = max(16, N_ALG)


@njit
def derivs(x, dx, mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, zaa, nl_a, nlp, va, ia, buf, trig, devs):
    """dx/dt of one system; solves the network first (``va`` is warm start and result). Returns success.

    Then every device, one pass per family, a controller before the devices it feeds: the PSSs (IEEEST, lead-lag),
    the exciters and governors, the machines, the PODs, the converters, the WECC plants, BusFreq (the machines'
    controls map to their devices through ``devs.mctl``, :data:`..models.layout.MC_EXC`). A device's states start
    at its family's first state plus its index times the family's width, the first state from the family table
    ``devs.fam`` (:func:`..models.layout.family_table`), the width the family's constant (the table's width column
    equals it; read from the table it cost 4.5 % per evaluation on Kundur). A new family is one row of that table
    and one pass here. (A single loop over the table with a branch per family measured 15 % slower per evaluation
    on Scenario I, so the passes are written out.)"""
    ng = gen_a.shape[0]
    fill_trig(x, ng, trig)
    ok = solve_network(x, mtype, mp, gen_a, zaa, nl_a, nlp, va, ia, trig, devs)
    dp, sp, dfig_a, stat_a, fam = devs.dfig_params, devs.statcom_params, devs.dfig_a, devs.stat_a, devs.fam
    pod_a, podp, y_pod = devs.pod_a, devs.podp, devs.y_pod
    o_dfig = fam[F_DFIG, FT_STATE0]
    ieeest_a, ieeestp, y_pss, gen_on, mctl = devs.ieeest_a, devs.ieeestp, devs.y_pss, devs.gen_on, devs.mctl
    o0 = fam[F_IEEEST, FT_STATE0]
    busfreq_a, bfp = devs.busfreq_a, devs.busfreq_params
    for j in range(ieeest_a.shape[0]):  # the PSSs first: a PSS's output enters its machine's exciter
        k = ieeest_a[j, IA_MACHINE]
        _, y_pss[k] = ieeest_device(x, o0 + j * NS_IEEEST, j, ieeest_a, ieeestp, mtype, gtype, mp, gp, gen_a, va, trig,
                                    buf, dx, fam, mctl, busfreq_a, bfp)  # fmt: skip
        if gen_on[k] == 0.0:  # frozen with its tripped machine, as the machine's other controls
            for s in range(NS_IEEEST):
                dx[o0 + j * NS_IEEEST + s] = 0.0
    # the machines' controls, each a family whose devices are numbered in machine order (mctl: a machine's
    # device in each); a tripped machine's controls are frozen with it (ANDES u = 0)
    o0 = fam[F_PSS, FT_STATE0]
    for k in range(ng):
        j = mctl[k, MC_PSS]
        if j >= 0:
            op = o0 + j * NS_PSS
            y_pss[k] = pss_eval(x, k * NS_MACH, op, k, pp, dx)
            if gen_on[k] == 0.0:
                for s in range(NS_PSS):
                    dx[op + s] = 0.0
    o0 = fam[F_EXCITER, FT_STATE0]
    for k in range(ng):
        j = mctl[k, MC_EXC]
        if j >= 0:
            oe = o0 + j * NS_EXC
            exciter_eval(x, oe, k * NS_MACH, k, dx, va[gen_a[k]], etype[k], ep, y_pss[k], mtype[k], mp, trig[k],
                         trig[ng + k], buf)  # fmt: skip
            if gen_on[k] == 0.0:
                for s in range(NS_EXC):
                    dx[oe + s] = 0.0
    o0 = fam[F_GOVERNOR, FT_STATE0]
    gw = fam[F_GOVERNOR, FT_WIDTH]  # the system's governor width (its widest model's, governors.MODEL_WIDTH)
    for k in range(ng):
        j = mctl[k, MC_GOV]
        if j >= 0:
            og = o0 + j * gw
            governor_eval(x, k * NS_MACH, og, k, gtype, gp, dx, gw)
            if gen_on[k] == 0.0:
                for s in range(gw):
                    dx[og + s] = 0.0
    for k in range(ng):  # the machines: the table's first family, its first state 0 (layout.family_table)
        o = k * NS_MACH
        if gen_on[k] == 0.0:  # tripped: off the network, its states frozen (ANDES u = 0)
            for s in range(NS_MACH):
                dx[o + s] = 0.0
            continue
        vt = va[gen_a[k]]
        vf = field_voltage(x, o, control_state(fam, mctl, k, MC_EXC), k, mp, etype[k], ep, y_pss[k], vt, mtype[k],
                           trig[k], trig[ng + k], buf)  # fmt: skip
        genrou_eval(x, o, k, mtype[k], mp, vt, vf, trig[k], trig[ng + k], buf)
        tm = mech_torque(x, o, k, mp, gtype, gp, fam, mctl)
        w = x[o + S_OMEGA]
        dx[o + S_DELTA] = mp[k, MP_WB] * (w - 1.0)
        dx[o + S_OMEGA] = (tm - buf[4] - mp[k, MP_D] * (w - 1.0)) * mp[k, MP_IM]
        if mtype[k] == MT_GENROU:
            dx[o + S_E1Q] = buf[5]
            dx[o + S_E1D] = buf[6]
            dx[o + S_E2D] = buf[7]
            dx[o + S_E2Q] = buf[8]
        else:
            for s in range(S_E1Q, NS_MACH):
                dx[o + s] = 0.0
    o0 = fam[F_POD, FT_STATE0]
    for j in range(pod_a.shape[0]):  # before the converters: its output feeds their references
        u = pod_input(x, va, j, pod_a, podp, dp, dfig_a, o_dfig, buf, devs.ws[:0]) - podp[j, PD_U0]
        y_pod[j] = pod_eval(x, o0 + j * NS_POD, j, podp, u, dx)
    o0 = fam[F_DFIG, FT_STATE0]
    for j in range(dfig_a.shape[0]):
        dfig_eval(x, o0 + j * NS_DFIG, j, dp, va[dfig_a[j]], dx, buf, _pod_sum(pod_a, y_pod, PO_FARM_DQ, j))
    o0 = fam[F_STATCOM, FT_STATE0]
    for j in range(stat_a.shape[0]):
        statcom_eval(x, o0 + j * NS_STAT, j, sp, va[stat_a[j]], dx, buf, _pod_sum(pod_a, y_pod, PO_STATCOM_DV, j))
    wp, wecc_a = devs.wecc_params, devs.wecc_a
    o0 = fam[F_WECC, FT_STATE0]
    for j in range(wecc_a.shape[0]):
        vm, vcomp, pline, qline = plant_inputs(va, wecc_a, j, wp[j])
        wecc_eval(x, o0 + j * NS_WECC, wp[j], vm, vcomp, pline, qline, 1.0, dx, buf)
    o0 = fam[F_BUSFREQ, FT_STATE0]
    for j in range(busfreq_a.shape[0]):  # a measurement: it feeds no device
        busfreq_eval(x, o0 + j * NS_BUSFREQ, bfp[j], va[busfreq_a[j]], dx)
    return ok


@njit
def _wecc_post_step(xout, dt, machines, zaa, va, ia, trig, buf, devs):
    """After an accepted step: the WECC plants' non-windup clamps and discrete memory (hold timers, held values,
    :func:`..models.wecc.wecc_update`), from the network solved at the step's end. Returns success."""
    mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, nl_a, nlp = machines
    wp, wecc_a, fam = devs.wecc_params, devs.wecc_a, devs.fam
    o0 = fam[F_WECC, FT_STATE0]
    for j in range(wecc_a.shape[0]):
        wecc_clamp(xout, o0 + j * NS_WECC, wp[j])
    fill_trig(xout, gen_a.shape[0], trig)
    if not solve_network(xout, mtype, mp, gen_a, zaa, nl_a, nlp, va, ia, trig, devs):
        return False
    for j in range(wecc_a.shape[0]):
        o = o0 + j * NS_WECC
        vm, vcomp, pline, qline = plant_inputs(va, wecc_a, j, wp[j])
        wecc_algebra(xout, o, wp[j], vm, vcomp, pline, qline, 1.0, buf)
        wecc_update(xout, o, wp[j], dt, buf)
    return True


@njit
def _pod_sum(pod_a, y_pod, kind, j):
    """Sum of the POD outputs onto target ``j`` of kind ``kind`` (a farm's Delta Q_ref, a STATCOM's Delta V_ref)."""
    acc = 0.0
    for i in range(pod_a.shape[0]):
        if pod_a[i, PA_OUT] == kind and pod_a[i, PA_OUT_IDX] == j:
            acc += y_pod[i]
    return acc


@njit
def _etd_stage(stage, x, k, xt, lam, cf, dt, k1):
    """Turn ``k`` = f(stage state) into N = f - lam x for the lag states and form the next stage's state in
    ``xt`` (stage 0: a, 1: b, 2: c; :mod:`.exponential`); the other states take the classical RK4 stage."""
    for i in range(x.shape[0]):
        if lam[i] == 0.0:
            xt[i] = x[i] + (dt if stage == 2 else 0.5 * dt) * k[i]
        elif stage == 0:
            k[i] -= lam[i] * x[i]  # N(x_n)
            xt[i] = cf[ETD_E2, i] * x[i] + cf[ETD_Q, i] * k[i]
            cf[ETD_A, i] = xt[i]
        elif stage == 1:
            k[i] -= lam[i] * xt[i]  # N(a)
            xt[i] = cf[ETD_E2, i] * x[i] + cf[ETD_Q, i] * k[i]
        else:
            k[i] -= lam[i] * xt[i]  # N(b)
            xt[i] = cf[ETD_E2, i] * cf[ETD_A, i] + cf[ETD_Q, i] * (2.0 * k[i] - k1[i])


@njit
def _etd_final(x, k1, k2, k3, k4, xt, lam, cf, dt, xout):
    """The step's result from the four stages (N(c) from ``k4`` at the state ``xt`` = c)."""
    for i in range(x.shape[0]):
        if lam[i] == 0.0:
            xout[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        else:
            k4[i] -= lam[i] * xt[i]  # N(c)
            xout[i] = (
                cf[ETD_E, i] * x[i]
                + cf[ETD_F1, i] * k1[i]
                + 2.0 * cf[ETD_F2, i] * (k2[i] + k3[i])
                + cf[ETD_F3, i] * k4[i]
            )


@njit
def rk4_step(x, dt, machines, zaa, va, ia, devs, work, stiff, xout):
    """One RK4 step of size ``dt`` from ``x`` into ``xout``; returns False on network failure.

    With ``stiff`` = 1 the states with a lag rate ``lam[i]`` != 0 take the exponential (ETDRK4) form of
    :mod:`.exponential` (its coefficients in ``cf``, recomputed when ``dt`` differs from ``cf_dt[0]``), the others
    the classical RK4 stages; with ``stiff`` = 0 every state is classical RK4, the arithmetic it always had.

    ``machines``: the machines' codes, parameters and index maps (:data:`..models.layout.MachineArrays`),
    ``work``: the work arrays (as :func:`_advance_one` packs them); ``devs``: the device families' arrays with
    the network in force (:data:`..models.layout.DeviceArrays`)."""
    mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, nl_a, nlp = machines
    buf, trig, k1, k2, k3, k4, xt, lam, cf, cf_dt = work
    n = x.shape[0]
    etd = stiff == 1
    if etd and dt != cf_dt[0]:
        etd_coefficients(lam, dt, cf)
        cf_dt[0] = dt
    ok = derivs(x, k1, mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, zaa, nl_a, nlp, va, ia, buf, trig, devs)
    if etd:
        _etd_stage(0, x, k1, xt, lam, cf, dt, k1)
    else:
        for i in range(n):
            xt[i] = x[i] + 0.5 * dt * k1[i]
    ok &= derivs(xt, k2, mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, zaa, nl_a, nlp, va, ia, buf, trig, devs)
    if etd:
        _etd_stage(1, x, k2, xt, lam, cf, dt, k1)
    else:
        for i in range(n):
            xt[i] = x[i] + 0.5 * dt * k2[i]
    ok &= derivs(xt, k3, mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, zaa, nl_a, nlp, va, ia, buf, trig, devs)
    if etd:
        _etd_stage(2, x, k3, xt, lam, cf, dt, k1)
    else:
        for i in range(n):
            xt[i] = x[i] + dt * k3[i]
    ok &= derivs(xt, k4, mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, zaa, nl_a, nlp, va, ia, buf, trig, devs)
    if etd:
        _etd_final(x, k1, k2, k3, k4, xt, lam, cf, dt, xout)
    else:
        for i in range(n):
            xout[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    dp, fam, mctl = devs.dfig_params, devs.fam, devs.mctl
    for k in range(gen_a.shape[0]):  # the anti-windup states of the exciters and governors
        oe = control_state(fam, mctl, k, MC_EXC)
        if oe >= 0:
            exciter_clamp(xout, oe, k, etype[k], ep, abs(va[gen_a[k]]))
        og = control_state(fam, mctl, k, MC_GOV)
        if og >= 0:
            governor_clamp(xout, og, k, gtype, gp)
    for j in range(fam[F_DFIG, FT_COUNT]):
        dfig_clamp(xout, first_state(fam, F_DFIG, j), j, dp)
    if fam[F_WECC, FT_COUNT] > 0:
        ok &= _wecc_post_step(xout, dt, machines, zaa, va, ia, trig, buf, devs)
    return ok


@njit
def _health(x, fam, ang_limit, gen_on):
    """ST_OK, or why the system must stop: a non-finite state, the connected machines' angle spread beyond
    ``ang_limit`` (rad; ``gen_on``: 0.0 for a tripped machine), a farm's generator speed out of [0.3, 2] pu."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return ST_NONFINITE
    lo = 1e300
    hi = -1e300
    ng = 0
    for k in range(fam[F_MACHINE, FT_COUNT]):
        if gen_on[k] != 0.0:
            d = x[first_state(fam, F_MACHINE, k) + S_DELTA]
            lo = min(lo, d)
            hi = max(hi, d)
            ng += 1
    if ng > 1 and hi - lo > ang_limit:
        return ST_LOST_SYNC
    for j in range(fam[F_DFIG, FT_COUNT]):
        w = x[first_state(fam, F_DFIG, j) + D_WG]
        if w < 0.3 or w > 2.0:
            return ST_WIND
    return ST_OK


@njit
def _record(b, r, x, va, ia, topo, rec_x, rec_v, rec_i, rec_topo):
    for i in range(x.shape[0]):
        rec_x[b, r, i] = x[i]
    for i in range(va.shape[0]):
        rec_v[b, r, i] = va[i]
        rec_i[b, r, i] = ia[i]
    rec_topo[b, r] = topo


@njit
def _apply_due_events(b, tc, eps, topo, evp, ev_t, ev_topo, ev_n):
    """Put system ``b``'s network of every event due at ``tc`` in force (in order)."""
    while evp[b] < ev_n[b] and ev_t[b, evp[b]] <= tc + eps:
        topo[b] = ev_topo[b, evp[b]]
        evp[b] += 1


@njit
def _step_end(b, tc, kstep, evp, ev_t, ev_n, t_end, h, t0, n_coarse, window, eps):
    """The next step of system ``b`` from ``tc``: (grid index, grid time, end of the step). The step is h within
    ``window`` s after the last event applied, else n_coarse h, ending on the coarse grid (multiples of n_coarse h
    from t0), so a run outside the windows takes the same steps whatever came before; it is cut at ``t_end`` and
    at the next event."""
    k_next = kstep[b] + 1
    if n_coarse > 1 and not (evp[b] > 0 and tc < ev_t[b, evp[b] - 1] + window - eps):
        k_next = (kstep[b] // n_coarse + 1) * n_coarse
    t_grid = t0 + k_next * h
    tn = min(t_grid, t_end[b])
    if evp[b] < ev_n[b]:
        tn = min(tn, ev_t[b, evp[b]])
    return k_next, t_grid, tn


@njit
def _record_due(b, t_lim, x, va, ia, topo, rec_t, rec_p, rec_x, rec_v, rec_i, rec_topo):
    """Record system ``b``'s state and network solution for every record time up to ``t_lim``."""
    while rec_p[b] < rec_t.shape[0] and rec_t[rec_p[b]] <= t_lim:
        _record(b, rec_p[b], x, va, ia, topo, rec_x, rec_v, rec_i, rec_topo)
        rec_p[b] += 1


@njit
def _record_inside_step(b, tc, t_lim, xb, vab, vtmp, ia, xn, machines, z, devs, work, stiff, topo, rec_t, rec_p, rec_x,
                        rec_v, rec_i, rec_topo):  # fmt: skip
    """Records strictly inside the step from ``tc``, before ``t_lim``: integrate a copy of the state up to each of
    them (``xn``, ``vtmp``), without disturbing the step grid."""
    mtype, _, _, _, mp, _, _, _, gen_a, nl_a, nlp = machines
    trig = work[1]  # (buf, trig, ...), as rk4_step unpacks it
    while rec_p[b] < rec_t.shape[0] and rec_t[rec_p[b]] < t_lim:
        for i in range(vab.shape[0]):
            vtmp[i] = vab[i]
        dt_r = rec_t[rec_p[b]] - tc
        rk4_step(xb, dt_r, machines, z, vtmp, ia, devs, work, stiff, xn)
        fill_trig(xn, gen_a.shape[0], trig)
        solve_network(xn, mtype, mp, gen_a, z, nl_a, nlp, vtmp, ia, trig, devs)
        _record(b, rec_p[b], xn, vtmp, ia, topo, rec_x, rec_v, rec_i, rec_topo)
        rec_p[b] += 1


@njit
def _advance_one(
    b,
    x,
    t,
    kstep,
    topo,
    evp,
    status,
    t_fail,
    va,
    t_end,
    h,
    t0,
    n_coarse,
    window,
    stiff,
    tab,
    fpar,
    cpar,
    ipar,
    ev_t,
    ev_topo,
    ev_n,
    rec_t,
    rec_x,
    rec_v,
    rec_i,
    rec_topo,
    rec_p,
    ang_limit,
):
    machines = machine_arrays(tab, fpar, ipar, b)
    mtype, etype, gen_a, nl_a, mpb, epb, nlpb = (
        machines.mtype,
        machines.etype,
        machines.gen_a,
        machines.nl_a,
        machines.machine_params,
        machines.exciter_params,
        machines.nlp,
    )
    fam, mctl, pod_a = view2(tab, ipar, B_FAM, b), view2(tab, ipar, B_MCTL, b), view2(tab, ipar, B_POD_A, b)
    dpb, spb, wecc_a = (
        view2(tab, fpar, B_DFIG_PARAMS, b),
        view2(tab, fpar, B_STATCOM_PARAMS, b),
        view2(tab, ipar, B_WECC_A, b),
    )
    zaab, gen_onb = view3(tab, cpar, B_ZAA, b), view2(tab, fpar, B_GEN_ON, b)
    n = x.shape[1]
    eps = 1e-9 * h
    xb = x[b]
    vab = va[b]
    ia = np.empty(vab.shape[0], dtype=np.complex128)
    vtmp = np.empty(vab.shape[0], dtype=np.complex128)
    buf = np.empty(BUF_LEN)
    trig = np.empty(2 * gen_a.shape[0])
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    xn = np.empty(n)
    nrec = rec_t.shape[0]
    nnl = n_nonlinear(nl_a, wecc_a)
    ws = np.empty(2 * nnl + 4 * nnl * nnl + 1)
    wsc = np.empty(3 * nnl + 1, dtype=np.complex128)
    y_pod = np.empty(pod_a.shape[0])
    y_pss = np.zeros(gen_a.shape[0])
    devs = device_arrays(tab, fpar, ipar, b, topo[b], ws, wsc, y_pod, y_pss)
    ng = gen_a.shape[0]
    # the fast first-order lags take the exponential step with ``stiff`` = 1 (:mod:`.exponential`)
    lam = np.zeros(n)
    if stiff == 1:
        lag_rates(fam, mctl, etype, epb, dpb, spb, lam)
    cf = np.zeros((ETD_ROWS, n))
    cf_dt = np.full(1, np.nan)
    work = (buf, trig, k1, k2, k3, k4, xt, lam, cf, cf_dt)
    while status[b] == ST_OK:
        tc = t[b]
        # records at the current time see the state before any event at that time (ANDES convention)
        if rec_p[b] < nrec and rec_t[rec_p[b]] <= tc + eps:
            fill_trig(xb, ng, trig)
            if not solve_network(xb, mtype, mpb, gen_a, zaab[topo[b]], nl_a, nlpb, vab, ia, trig, devs):
                status[b] = ST_NETWORK
                t_fail[b] = tc
                break
            _record_due(b, tc + eps, xb, vab, ia, topo[b], rec_t, rec_p, rec_x, rec_v, rec_i, rec_topo)
        _apply_due_events(b, tc, eps, topo, evp, ev_t, ev_topo, ev_n)
        if tc >= t_end[b] - eps:
            break
        k_next, t_grid, tn = _step_end(b, tc, kstep, evp, ev_t, ev_n, t_end, h, t0, n_coarse, window, eps)
        z = zaab[topo[b]]
        devs = in_network(devs, tab, fpar, b, topo[b])  # the network in force
        _record_inside_step(b, tc, tn - eps, xb, vab, vtmp, ia, xn, machines, z, devs, work, stiff, topo[b], rec_t,
                            rec_p, rec_x, rec_v, rec_i, rec_topo)  # fmt: skip
        ok = rk4_step(xb, tn - tc, machines, z, vab, ia, devs, work, stiff, xn)
        for i in range(n):
            xb[i] = xn[i]
        if abs(tn - t_grid) <= eps:
            kstep[b] = k_next
            tn = t_grid
        t[b] = tn
        if not ok:
            status[b] = ST_NETWORK
            t_fail[b] = tn
            break
        st = _health(xb, fam, ang_limit, gen_onb[topo[b]])
        if st != ST_OK:
            status[b] = st
            t_fail[b] = tn
            break


@njit
def advance_serial(tab, fpar, cpar, ipar, rec_t, rec_x, rec_v, rec_i, rec_topo, rec_p):
    """Advance every system of the batch to its target time ``t_end`` (one thread): the arena ``tab``, ``fpar``,
    ``cpar``, ``ipar`` holds its parameters, state and events (:mod:`.arena`); records at ``rec_t`` (s, sorted)
    go into ``rec_x`` (B, n_rec, nx), ``rec_v``, ``rec_i`` (B, n_rec, n_active), ``rec_topo`` (B, n_rec) from each
    system's next record ``rec_p`` (B,) on."""
    (x, t, kstep, topo, evp, status, t_fail, va, t_end, h, t0, n_coarse, window, stiff, ev_t, ev_topo, ev_n,
     ang_limit) = state_views(tab, fpar, cpar, ipar)  # fmt: skip
    for b in range(x.shape[0]):
        _advance_one(
            b,
            x,
            t,
            kstep,
            topo,
            evp,
            status,
            t_fail,
            va,
            t_end,
            h,
            t0,
            n_coarse,
            window,
            stiff,
            tab,
            fpar,
            cpar,
            ipar,
            ev_t,
            ev_topo,
            ev_n,
            rec_t,
            rec_x,
            rec_v,
            rec_i,
            rec_topo,
            rec_p,
            ang_limit,
        )


@njit_parallel
def advance_parallel(tab, fpar, cpar, ipar, rec_t, rec_x, rec_v, rec_i, rec_topo, rec_p):
    """Advance every system of the batch to ``t_end``, systems spread over numba threads.

    Each system runs the same arithmetic as in :func:`advance_serial`, so results are bit-identical.
    """
    (x, t, kstep, topo, evp, status, t_fail, va, t_end, h, t0, n_coarse, window, stiff, ev_t, ev_topo, ev_n,
     ang_limit) = state_views(tab, fpar, cpar, ipar)  # fmt: skip
    for b in prange(x.shape[0]):
        _advance_one(
            b,
            x,
            t,
            kstep,
            topo,
            evp,
            status,
            t_fail,
            va,
            t_end,
            h,
            t0,
            n_coarse,
            window,
            stiff,
            tab,
            fpar,
            cpar,
            ipar,
            ev_t,
            ev_topo,
            ev_n,
            rec_t,
            rec_x,
            rec_v,
            rec_i,
            rec_topo,
            rec_p,
            ang_limit,
        )


@njit
def eval_derivs(x, tab, fpar, cpar, ipar, va):
    """dx/dt of system 0, network 0 of an arena (:func:`.arena.pack_system`) at state ``x``, for initial-condition
    checks and linearisation; ``va`` (active-bus voltages) is the warm start and receives the solution."""
    m = machine_arrays(tab, fpar, ipar, 0)
    zaa = view3(tab, cpar, B_ZAA, 0)[0]
    dx = np.zeros_like(x)
    ia = np.empty(va.shape[0], dtype=np.complex128)
    buf = np.empty(BUF_LEN)
    trig = np.empty(2 * m.gen_a.shape[0])
    nnl = n_nonlinear(m.nl_a, view2(tab, ipar, B_WECC_A, 0))
    ws = np.empty(2 * nnl + 4 * nnl * nnl + 1)
    wsc = np.empty(3 * nnl + 1, dtype=np.complex128)
    devs = device_arrays(tab, fpar, ipar, 0, 0, ws, wsc, np.empty(view2(tab, ipar, B_POD_A, 0).shape[0]),
                         np.zeros(m.gen_a.shape[0]))  # fmt: skip
    ok = derivs(
        x,
        dx,
        m.mtype,
        m.etype,
        m.ptype,
        m.gtype,
        m.machine_params,
        m.exciter_params,
        m.pss_params,
        m.governor_params,
        m.gen_a,
        zaa,
        m.nl_a,
        m.nlp,
        va,
        ia,
        buf,
        trig,
        devs,
    )
    return dx, ok


@njit
def machine_signals(x, mtype, etype, ptype, gtype, mp, ep, pp, gp, gen_a, va, fam, mctl):
    """Per-machine [Pe, Qe, vf, tm, Id, Iq] (system base) at state ``x`` with active-bus voltages ``va``
    (``fam``, ``mctl``: the family table and the machines' control map; vf leaves out an IEEEST's output)."""
    ng = gen_a.shape[0]
    out = np.empty((ng, 6))
    buf = np.empty(10)
    trig = np.empty(2 * ng)
    fill_trig(x, ng, trig)
    for k in range(ng):
        o = k * NS_MACH
        op = control_state(fam, mctl, k, MC_PSS)
        vs = pss_output(x, o, op, k, pp) if op >= 0 else 0.0
        vf = field_voltage(x, o, control_state(fam, mctl, k, MC_EXC), k, mp, etype[k], ep, vs, va[gen_a[k]],
                           mtype[k], trig[k], trig[ng + k], buf)  # fmt: skip
        genrou_eval(x, o, k, mtype[k], mp, va[gen_a[k]], vf, trig[k], trig[ng + k], buf)
        out[k, 0] = buf[2]
        out[k, 1] = buf[3]
        out[k, 2] = vf
        out[k, 3] = mech_torque(x, o, k, mp, gtype, gp, fam, mctl)
        out[k, 4] = buf[0]
        out[k, 5] = buf[1]
    return out


@njit
def pss_busfreq_signals(x, mtype, gtype, mp, gp, gen_a, fam, va, ieeest_a, ieeestp, busfreq_a, bfp, mctl):
    """Each IEEEST's input and output [u, Vs] (n_ieeest, 2) and each BusFreq's frequency f = 1 + df (pu) at state
    ``x`` with active-bus voltages ``va`` (a tripped machine's PSS is not told apart)."""
    ng = gen_a.shape[0]
    out_p = np.empty((ieeest_a.shape[0], 2))
    out_f = np.empty(busfreq_a.shape[0])
    buf = np.empty(BUF_LEN)
    trig = np.empty(2 * ng)
    fill_trig(x, ng, trig)
    nodx = np.empty(0)
    for j in range(ieeest_a.shape[0]):
        out_p[j, 0], out_p[j, 1] = ieeest_device(x, first_state(fam, F_IEEEST, j), j, ieeest_a, ieeestp, mtype, gtype,
                                                 mp, gp, gen_a, va, trig, buf, nodx, fam, mctl, busfreq_a,
                                                 bfp)  # fmt: skip
    for j in range(busfreq_a.shape[0]):
        out_f[j] = 1.0 + busfreq_eval(x, first_state(fam, F_BUSFREQ, j), bfp[j], va[busfreq_a[j]], nodx)
    return out_p, out_f


@njit
def device_signals(x, fam, va, dp, sp, dfig_a, stat_a):
    """Signals of every wind farm (n_dfig, NDS) and STATCOM (n_statcom, NSS) at state ``x`` (farm/device base);
    ``fam``: the family table.

    The STATCOM's V error (SS_VERR) leaves out a POD's output onto its V_ref (no other signal depends on it)."""
    nd = fam[F_DFIG, FT_COUNT]
    ns = fam[F_STATCOM, FT_COUNT]
    out_d = np.empty((nd, NDS))
    out_s = np.empty((ns, NSS))
    nodx = np.empty(0)
    buf = np.empty(BUF_LEN)
    for j in range(nd):
        dfig_eval(x, first_state(fam, F_DFIG, j), j, dp, va[dfig_a[j]], nodx, buf, 0.0)
        for i in range(NDS):
            out_d[j, i] = buf[i]
    for j in range(ns):
        o = first_state(fam, F_STATCOM, j)
        statcom_eval(x, o, j, sp, va[stat_a[j]], nodx, buf, 0.0)
        for i in range(NSS):
            out_s[j, i] = buf[i]
    return out_d, out_s


#: measurement kinds for :func:`measure` (spec rows: kind, a, b, out)
M_VBUS, M_PBRANCH_FROM, M_ANGLE_DIFF, M_FARM, M_STATCOM, M_SPEED, M_PBRANCH_TO, M_WECC = 0, 1, 2, 3, 4, 5, 6, 7


@njit
def _measure_one(bb, x, va, topo, tab, fpar, cpar, ipar,
                 br_f, br_t, br_yff, br_yft, br_ytf, br_ytt, br_on, spec, out):  # fmt: skip
    """The measurements of system ``bb`` (see :func:`measure`)."""
    # the blocks it needs, not device_arrays: the other views cost 0.5 us per call here (measured)
    mtype, gen_a, nl_a = view1(tab, ipar, B_MTYPE, 0), view1(tab, ipar, B_GEN_A, 0), view1(tab, ipar, B_NL_A, 0)
    dfig_a, stat_a, fam = view1(tab, ipar, B_DFIG_A, 0), view1(tab, ipar, B_STAT_A, 0), view2(tab, ipar, B_FAM, 0)
    mpb, nlpb = view2(tab, fpar, B_MACHINE_PARAMS, bb), view2(tab, fpar, B_NLP, bb)
    dpb, spb = view2(tab, fpar, B_DFIG_PARAMS, bb), view2(tab, fpar, B_STATCOM_PARAMS, bb)
    zaab, zbab = view3(tab, cpar, B_ZAA, bb), view3(tab, cpar, B_ZBA, bb)
    wecc_a, wpb = view2(tab, ipar, B_WECC_A, 0), view2(tab, fpar, B_WECC_PARAMS, bb)
    ng = gen_a.shape[0]
    nnl = n_nonlinear(nl_a, wecc_a)
    nodx = np.empty(0)
    buf = np.empty(BUF_LEN)
    trig = np.empty(2 * ng)
    ia = np.empty(va.shape[1], dtype=np.complex128)
    # the device arrays as _advance_one packs them; the PODs', IEEESTs' and BusFreqs' arrays and the control map
    # are placeholders of their types: solve_network reads neither
    tp = topo[bb]
    devs = DeviceArrays(dpb, spb, dfig_a, stat_a, np.empty(2 * nnl + 4 * nnl * nnl + 1),
                        np.empty(3 * nnl + 1, dtype=np.complex128), fam, nl_a, nlpb, nodx, wpb, wecc_a, nl_a, nlpb,
                        nodx, nl_a, nlpb, view2(tab, fpar, B_GEN_ON, bb)[tp], fam)  # fmt: skip
    for c in range(out.shape[1]):
        out[bb, c] = 0.0
    fill_trig(x[bb], ng, trig)
    solve_network(x[bb], mtype, mpb, gen_a, zaab[tp], nl_a, nlpb, va[bb], ia, trig, devs)
    for r in range(spec.shape[0]):
        kind = spec[r, 0]
        a = spec[r, 1]
        col = spec[r, 3]
        if kind == M_VBUS:
            v = 0j
            for j in range(ia.shape[0]):
                v += zbab[tp, a, j] * ia[j]
            out[bb, col] += abs(v)
        elif kind == M_PBRANCH_FROM or kind == M_PBRANCH_TO:
            if br_on[bb, tp, a]:
                vf = 0j
                vt = 0j
                for j in range(ia.shape[0]):
                    vf += zbab[tp, br_f[a], j] * ia[j]
                    vt += zbab[tp, br_t[a], j] * ia[j]
                if kind == M_PBRANCH_FROM:
                    i_f = br_yff[a] * vf + br_yft[a] * vt
                    out[bb, col] += (vf * i_f.conjugate()).real
                else:
                    i_t = br_ytf[a] * vf + br_ytt[a] * vt
                    out[bb, col] += (vt * i_t.conjugate()).real
        elif kind == M_ANGLE_DIFF:
            out[bb, col] += x[bb, a * NS_MACH + S_DELTA] - x[bb, spec[r, 2] * NS_MACH + S_DELTA]
        elif kind == M_SPEED:
            out[bb, col] += x[bb, a * NS_MACH + S_OMEGA]
        elif kind == M_FARM:
            o = first_state(fam, F_DFIG, a)
            dfig_eval(x[bb], o, a, dpb, va[bb, dfig_a[a]], nodx, buf, 0.0)
            out[bb, col] += buf[spec[r, 2]]
        elif kind == M_STATCOM:
            o = first_state(fam, F_STATCOM, a)
            statcom_eval(x[bb], o, a, spb, va[bb, stat_a[a]], nodx, buf, 0.0)
            out[bb, col] += buf[spec[r, 2]]
        elif kind == M_WECC:
            out[bb, col] += wecc_signal(x[bb], first_state(fam, F_WECC, a), wpb[a], va[bb], wecc_a, a, spec[r, 2],
                                        buf)  # fmt: skip


@njit_parallel
def measure(tab, fpar, cpar, ipar):
    """Measurements of every system of the batch at its current state, accumulated into ``out`` (B, n_out).

    ``spec`` rows (kind, a, b, column): bus-voltage magnitude at bus position a (M_VBUS); active power entering
    branch a at its from end (M_PBRANCH_FROM) or its to end (M_PBRANCH_TO) if the branch is on; rotor-angle
    difference of machines a and b (M_ANGLE_DIFF, rad); farm a's signal b (M_FARM, farm base, see dfig_eval);
    STATCOM a's signal b (M_STATCOM); machine a's speed (M_SPEED); WECC plant a's signal b (M_WECC, plant base,
    models/wecc/chain.py WSIG_*). Several rows may add into one column (a tie).
    The network is solved at each system's current state first (``va`` is the warm start and is updated). The
    arena (:mod:`.arena`) holds the plan (``mspec``), the branch table and the output ``meas``.
    """
    x, va, topo, br_f, br_t, br_yff, br_yft, br_ytf, br_ytt, br_on, spec, out = plan_views(tab, fpar, cpar, ipar)
    for bb in prange(x.shape[0]):
        _measure_one(bb, x, va, topo, tab, fpar, cpar, ipar,
                     br_f, br_t, br_yff, br_yft, br_ytf, br_ytt, br_on, spec, out)  # fmt: skip


@njit
def measure_serial(tab, fpar, cpar, ipar):
    """:func:`measure` without threads (the same arithmetic per system)."""
    x, va, topo, br_f, br_t, br_yff, br_yft, br_ytf, br_ytt, br_on, spec, out = plan_views(tab, fpar, cpar, ipar)
    for bb in range(x.shape[0]):
        _measure_one(bb, x, va, topo, tab, fpar, cpar, ipar,
                     br_f, br_t, br_yff, br_yft, br_ytf, br_ytt, br_on, spec, out)  # fmt: skip
