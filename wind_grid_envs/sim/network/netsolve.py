"""Network solution (compiled) at the "active" buses: Norton injections through the pre-factorised impedance
matrix, plus a small damped Newton iteration for voltage-dependent (constant-current / constant-power) loads."""

from __future__ import annotations

import numpy as np

from ..jit import njit
from ..models.dfig import dfig_injection
from ..models.layout import (
    F_DFIG,
    F_STATCOM,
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
    """Work arrays (float, complex) for :func:`solve_loads`."""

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
def solve_loads(zaa, nl_a, nlp, va, ia, ws, wsc):
    """Voltages of the voltage-dependent load buses: V_l = c + Z_ll I(V_l), c = Z_la I_dev, by Newton with the
    analytic Jacobian. ``ws`` (float, >= 2 n + 4 n^2 with n = n_loads) and ``wsc`` (complex, >= 3 n) are work
    arrays. Adds the load currents to ``ia``. Returns False if it does not converge."""
    na = zaa.shape[0]
    nnl = nl_a.shape[0]
    n2 = 2 * nnl
    c = wsc[:nnl]
    vl = wsc[nnl : 2 * nnl]
    il = wsc[2 * nnl : 3 * nnl]
    res = ws[:n2]
    jac = ws[n2 : n2 + n2 * n2].reshape((n2, n2))
    for m in range(nnl):
        acc = 0j
        for j in range(na):
            acc += zaa[nl_a[m], j] * ia[j]
        c[m] = acc
        vl[m] = va[nl_a[m]]
    for _it in range(NET_MAXIT):
        for m in range(nnl):
            i_m, d_a, d_b = load_current_jac(vl[m], m, nlp)
            il[m] = i_m
            # column blocks of the Jacobian for this bus: dr/dRe(V_m), dr/dIm(V_m)
            for q in range(nnl):
                z = zaa[nl_a[q], nl_a[m]]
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
            acc = c[q]
            for m in range(nnl):
                acc += zaa[nl_a[q], nl_a[m]] * il[m]
            d = vl[q] - acc
            res[q] = d.real
            res[nnl + q] = d.imag
            err = max(err, abs(d))
        if err < NET_TOL:
            for m in range(nnl):
                ia[nl_a[m]] += il[m]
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
def solve_network(x, mtype, mp, gen_a, zaa, nl_a, nlp, va, ia, trig, conv):
    """Active-bus voltages ``va`` (in: warm start, out: solution) and injected currents ``ia`` of one system.

    Machines inject Norton currents; their admittances and the impedance loads are inside ``zaa``. With
    voltage-dependent loads, their bus voltages V_l solve V_l = Z_la I_dev + Z_ll I_load(V_l) by damped Newton
    (:func:`solve_loads`). Returns False if that does not converge. ``trig`` holds sin/cos of the rotor angles
    (:func:`fill_trig`); ``conv`` = (dfig params, STATCOM params, their active-bus indices, float and complex
    work arrays, the family table): converters are current sources given their states (PLL-oriented).
    """
    na = zaa.shape[0]
    ng = gen_a.shape[0]
    for i in range(na):
        ia[i] = 0j
    for k in range(ng):
        o = k * NS_MACH
        ia[gen_a[k]] += machine_norton(x, o, k, mtype[k], mp, trig[k], trig[ng + k])
    dp, sp, dfig_a, stat_a, ws, wsc, fam = conv[0], conv[1], conv[2], conv[3], conv[4], conv[5], conv[6]
    for j in range(fam[F_DFIG, FT_COUNT]):
        ia[dfig_a[j]] += dfig_injection(x, first_state(fam, F_DFIG, j), j, dp)
    for j in range(fam[F_STATCOM, FT_COUNT]):
        ia[stat_a[j]] += statcom_injection(x, first_state(fam, F_STATCOM, j), j, sp)
    if nl_a.shape[0] > 0:
        if not solve_loads(zaa, nl_a, nlp, va, ia, ws, wsc):
            return False
    for i in range(na):
        acc = 0j
        for j in range(na):
            acc += zaa[i, j] * ia[j]
        va[i] = acc
    return True
