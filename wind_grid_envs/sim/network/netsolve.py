"""Network solution (compiled) at the "active" buses: Norton injections through the pre-factorised impedance
matrix, plus a small damped Newton iteration for voltage-dependent (constant-current / constant-power) loads."""

from __future__ import annotations

import numpy as np

from ..jit import njit
from ..models.dfig import dfig_injection
from ..models.layout import (
    F_DFIG,
    F_STATCOM,
    F_WECC,
    FT_COUNT,
    LP_PI,
    LP_PP,
    LP_QI,
    LP_QP,
    LP_V0,
    LP_VBRK,
    NS_MACH,
    first_state,
)
from ..models.machines import machine_norton
from ..models.statcom import statcom_injection
from ..models.wecc import wecc_current_jac

NET_TOL = 1e-11  # residual tolerance on voltage-dependent load buses, pu
NET_MAXIT = 30


@njit
def _solve_small(a, r, n):
    """Solve a[:n, :n] z = r[:n] in place (Gaussian elimination, partial pivoting); z returned in r."""
    for c in range(n):
        p = c
        for i in range(c + 1, n):
            if abs(a[i, c]) > abs(a[p, c]):
                p = i
        if a[p, c] == 0.0:
            return False
        if p != c:
            for j in range(n):
                a[c, j], a[p, j] = a[p, j], a[c, j]
            r[c], r[p] = r[p], r[c]
        for i in range(c + 1, n):
            f = a[i, c] / a[c, c]
            for j in range(c, n):
                a[i, j] -= f * a[c, j]
            r[i] -= f * r[c]
    for c in range(n - 1, -1, -1):
        acc = r[c]
        for j in range(c + 1, n):
            acc -= a[c, j] * r[j]
        r[c] = acc / a[c, c]
    return True


def work_arrays(n_loads: int):
    """Work arrays (float, complex) for :func:`solve_loads`; ``n_loads``: its voltage-dependent injections
    (loads and WECC plants, :func:`n_nonlinear`)."""

    return np.empty(2 * n_loads + 4 * n_loads * n_loads + 1), np.empty(3 * n_loads + 1, dtype=np.complex128)


@njit
def load_current_jac(v, m, nlp):
    """Injected current I(V) of the constant-current and constant-power parts of a load (ZIP), pu, and its
    derivatives dI/dRe(V), dI/dIm(V).

    Above ``v_brk`` the constant-current part draws S_I |V|/V0 and the constant-power part S_P; below it both
    continue as constant impedance, so that a faulted bus draws no current from them at zero voltage.
    """
    vm = abs(v)
    vb = nlp[m, LP_VBRK]
    si = complex(nlp[m, LP_PI], nlp[m, LP_QI])
    sp = complex(nlp[m, LP_PP], nlp[m, LP_QP])
    if vm >= vb and vm > 0.0:
        ka = si.conjugate() / nlp[m, LP_V0]  # constant current: I = -ka V/|V|
        kb = sp.conjugate()  # constant power: I = -kb V/|V|^2
        inv = 1.0 / vm
        u = v * inv
        fa = inv - v.real * u * inv * inv
        fb = 1j * inv - v.imag * u * inv * inv
        inv2 = inv * inv
        ga = inv2 - 2.0 * v.real * v * inv2 * inv2
        gb = 1j * inv2 - 2.0 * v.imag * v * inv2 * inv2
        return -ka * u - kb * v * inv2, -ka * fa - kb * ga, -ka * fb - kb * gb
    y = (si * (vb / nlp[m, LP_V0]) + sp).conjugate() / (vb * vb)
    return -y * v, -y, -1j * y


@njit
def n_nonlinear(nl_a, wecc_a):
    """Voltage-dependent injections the network solution iterates on: the loads, then the WECC plants."""
    return nl_a.shape[0] + wecc_a.shape[0]


@njit
def _nonlinear_current(m, v, nl_a, nlp, x, fam, wp, wecc_a):
    """Injected current of voltage-dependent injection ``m`` (a load for m < n_loads, else a WECC plant) and its
    derivatives dI/dRe(V), dI/dIm(V)."""
    nnl = nl_a.shape[0]
    if m < nnl:
        return load_current_jac(v, m, nlp)
    j = m - nnl
    return wecc_current_jac(v, x, first_state(fam, F_WECC, j), wp[j])


@njit
def _nonlinear_bus(m, nl_a, wecc_a):
    nnl = nl_a.shape[0]
    return nl_a[m] if m < nnl else wecc_a[m - nnl, 0]


@njit
def solve_loads(zaa, nl_a, nlp, va, ia, ws, wsc, x, fam, wp, wecc_a):
    """Voltages of the buses with a voltage-dependent injection (the loads' constant-current and -power parts,
    the WECC plants' current sources): V_l = c + Z_ll I(V_l), c = Z_la I_dev, by Newton with the analytic
    Jacobian. ``ws`` (float, >= 2 n + 4 n^2 with n = :func:`n_nonlinear`) and ``wsc`` (complex, >= 3 n) are work
    arrays. Adds the injections' currents to ``ia``. Returns False if it does not converge."""
    na = zaa.shape[0]
    nnl = n_nonlinear(nl_a, wecc_a)
    n2 = 2 * nnl
    c = wsc[:nnl]
    vl = wsc[nnl : 2 * nnl]
    il = wsc[2 * nnl : 3 * nnl]
    res = ws[:n2]
    jac = ws[n2 : n2 + n2 * n2].reshape((n2, n2))
    for m in range(nnl):
        bm = _nonlinear_bus(m, nl_a, wecc_a)
        acc = 0j
        for j in range(na):
            acc += zaa[bm, j] * ia[j]
        c[m] = acc
        vl[m] = va[bm]
    for _it in range(NET_MAXIT):
        for m in range(nnl):
            i_m, d_a, d_b = _nonlinear_current(m, vl[m], nl_a, nlp, x, fam, wp, wecc_a)
            il[m] = i_m
            bm = _nonlinear_bus(m, nl_a, wecc_a)
            # column blocks of the Jacobian for this bus: dr/dRe(V_m), dr/dIm(V_m)
            for q in range(nnl):
                z = zaa[_nonlinear_bus(q, nl_a, wecc_a), bm]
                ja = -z * d_a
                jb = -z * d_b
                if q == m:
                    ja += 1.0
                    jb += 1j
                jac[q, m] = ja.real
                jac[nnl + q, m] = ja.imag
                jac[q, nnl + m] = jb.real
                jac[nnl + q, nnl + m] = jb.imag
        err = 0.0
        for q in range(nnl):
            bq = _nonlinear_bus(q, nl_a, wecc_a)
            acc = c[q]
            for m in range(nnl):
                acc += zaa[bq, _nonlinear_bus(m, nl_a, wecc_a)] * il[m]
            d = vl[q] - acc
            res[q] = d.real
            res[nnl + q] = d.imag
            err = max(err, abs(d))
        if err < NET_TOL:
            for m in range(nnl):
                ia[_nonlinear_bus(m, nl_a, wecc_a)] += il[m]
            return True
        if not _solve_small(jac, res, n2):
            return False
        big = 0.0
        for i in range(n2):
            big = max(big, abs(res[i]))
        lam = 1.0 if big < 0.2 else 0.2 / big  # damped: at most 0.2 pu per iteration
        for m in range(nnl):
            vl[m] -= lam * complex(res[m], res[nnl + m])
    return False


@njit
def solve_network(x, mtype, mp, gen_a, zaa, nl_a, nlp, va, ia, trig, devs):
    """Active-bus voltages ``va`` (in: warm start, out: solution) and injected currents ``ia`` of one system.

    Machines inject Norton currents; their admittances and the impedance loads are inside ``zaa``. With
    voltage-dependent loads, their bus voltages V_l solve V_l = Z_la I_dev + Z_ll I_load(V_l) by damped Newton
    (:func:`solve_loads`). Returns False if that does not converge. ``trig`` holds sin/cos of the rotor angles
    (:func:`fill_trig`); ``devs``: the device families' arrays (:data:`..models.layout.DeviceArrays`; read here:
    the converters', the WECC plants', the work arrays, the family table, the machines' connection, 1.0 or 0.0 when
    tripped): converters are current sources
    given their states (PLL-oriented); a WECC plant's current source is oriented on its terminal voltage and
    depends on its magnitude, so it joins the loads' Newton iteration.
    """
    na = zaa.shape[0]
    ng = gen_a.shape[0]
    for i in range(na):
        ia[i] = 0j
    gen_on = devs.gen_on
    for k in range(ng):
        if gen_on[k] != 0.0:  # a tripped machine injects nothing (its admittance is out of zaa too)
            ia[gen_a[k]] += machine_norton(x, k * NS_MACH, k, mtype[k], mp, trig[k], trig[ng + k])
    dp, sp, dfig_a, stat_a, ws, wsc, fam = (
        devs.dfig_params,
        devs.statcom_params,
        devs.dfig_a,
        devs.stat_a,
        devs.ws,
        devs.wsc,
        devs.fam,
    )
    for j in range(fam[F_DFIG, FT_COUNT]):
        ia[dfig_a[j]] += dfig_injection(x, first_state(fam, F_DFIG, j), j, dp)
    for j in range(fam[F_STATCOM, FT_COUNT]):
        ia[stat_a[j]] += statcom_injection(x, first_state(fam, F_STATCOM, j), j, sp)
    wp, wecc_a = devs.wecc_params, devs.wecc_a
    if n_nonlinear(nl_a, wecc_a) > 0:
        if not solve_loads(zaa, nl_a, nlp, va, ia, ws, wsc, x, fam, wp, wecc_a):
            return False
    for i in range(na):
        acc = 0j
        for j in range(na):
            acc += zaa[i, j] * ia[j]
        va[i] = acc
    return True
