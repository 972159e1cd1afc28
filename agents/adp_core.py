"""The numpy statement of the online ADP update of GrHDP and direct HDP: the test oracle of the compiled kernel
(:func:`agents.adp_fused.adapt_fused`), and its timing reference (benchmarks/studies/perf_agents.py).

The equations, the order of the three nets' updates and the papers they come from are :mod:`agents.adp_kernel`'s
docstring; this module writes the same update with numpy arrays, one statement per equation, summed in the
kernel's order (so the two agree bit for bit: tests/test_agents.py). It allocates freely and is two orders of
magnitude slower (benchmarks/studies/perf_agents.py prints the ratio).
"""

from __future__ import annotations

import math

import numpy as np


def phi(z):
    """tanh(z / 2) = (1 - e^-z) / (1 + e^-z), one libm call per element as the kernel makes it (numpy's own
    vectorised np.tanh rounds differently from libm's in ~28 % of arguments on AVX-512 machines)."""
    return np.array([math.tanh(v) for v in 0.5 * z])


def matvec(w, v):
    """W v summed over the inputs in index order from 0.0, as the kernel sums (a BLAS dot product reorders the
    sum, which moves the result by rounding)."""
    z = np.zeros(w.shape[0])
    for j in range(w.shape[1]):
        z = z + w[:, j] * v[j]
    return z


def fwd(w1, w2, inp, bipolar):
    """One net without bias terms: (hidden, output)."""
    h = phi(matvec(w1, inp))
    z = matvec(w2, h)
    return h, (phi(z) if bipolar else z)


def back(w1, w2, inp, h, out, bipolar, g_out):
    dz2 = g_out * (0.5 * (1.0 - out * out) if bipolar else 1.0)
    dz1 = matvec(w2.T, dz2) * 0.5 * (1.0 - h * h)
    return np.outer(dz1, inp), np.outer(dz2, h), matvec(w1.T, dz1)


def numpy_adapt(w, x, r, j_prev, use_ref, alpha, lr, caps, tols, cooperative=False, s_path=True, u_c=0.0, counts=None):
    """One online adaptation step (:mod:`agents.adp_kernel`'s equations and order) on the weights ``w`` (a dict
    ``wa1 ... wc2``, replaced in place): ``lr`` = (action, reference, critic) rates, ``caps`` = (N_a, N_r, N_c),
    ``tols`` = (T_a, T_r, T_c). Returns (J(t), u(t)); ``counts`` (if given) receives the iterations run
    [reference, critic, action]."""
    nx = len(x)

    def forward():
        ha, u = fwd(w["wa1"], w["wa2"], x, True)
        fin = np.concatenate([x, u])
        hf, s = fwd(w["wf1"], w["wf2"], fin, True) if use_ref else (None, np.zeros(1))
        cin = np.concatenate([x, u, s]) if use_ref else fin
        hc, j = fwd(w["wc1"], w["wc2"], cin, False)
        return ha, u, fin, hf, s, cin, hc, j

    ha, u, fin, hf, s, cin, hc, j = forward()
    m = len(u)
    n_a, n_f, n_c = caps
    it_f = it_c = 0

    def ref_update():
        nonlocal it_f, ha, u, fin, hf, s, cin, hc, j
        e_f = alpha * j[0] - (j_prev - r)
        if not (use_ref and it_f < n_f and 0.5 * e_f**2 > tols[1]):
            return False
        _, _, g_cin = back(w["wc1"], w["wc2"], cin, hc, j, False, np.ones(1))
        g1, g2, _ = back(w["wf1"], w["wf2"], fin, hf, s, True, g_cin[nx + m : nx + m + 1])
        w["wf1"] = w["wf1"] - lr[1] * alpha * e_f * g1
        w["wf2"] = w["wf2"] - lr[1] * alpha * e_f * g2
        it_f += 1
        ha, u, fin, hf, s, cin, hc, j = forward()
        return True

    def critic_update():
        nonlocal it_c, ha, u, fin, hf, s, cin, hc, j
        e_c = alpha * j[0] - (j_prev - (s[0] if use_ref else r))
        if not (it_c < n_c and 0.5 * e_c**2 > tols[2]):
            return False
        g1, g2, _ = back(w["wc1"], w["wc2"], cin, hc, j, False, np.ones(1))
        w["wc1"] = w["wc1"] - lr[2] * alpha * e_c * g1
        w["wc2"] = w["wc2"] - lr[2] * alpha * e_c * g2
        it_c += 1
        ha, u, fin, hf, s, cin, hc, j = forward()
        return True

    if cooperative:
        while True:
            a, b = ref_update(), critic_update()
            if not (a or b):
                break
    else:
        while ref_update():
            pass
        while critic_update():
            pass
    it_a = 0
    for _ in range(n_a):
        e_a = j[0] - u_c
        if 0.5 * e_a**2 <= tols[0]:
            break
        it_a += 1
        _, _, g_cin = back(w["wc1"], w["wc2"], cin, hc, j, False, np.ones(1))
        g_u = g_cin[nx : nx + m].copy()
        if use_ref and s_path:
            _, _, g_fin = back(w["wf1"], w["wf2"], fin, hf, s, True, g_cin[nx + m : nx + m + 1])
            g_u += g_fin[nx : nx + m]
        g1, g2, _ = back(w["wa1"], w["wa2"], x, ha, u, True, g_u)
        w["wa1"] = w["wa1"] - lr[0] * e_a * g1
        w["wa2"] = w["wa2"] - lr[0] * e_a * g2
        ha, u, fin, hf, s, cin, hc, j = forward()
    if counts is not None:
        counts[:] = (it_f, it_c, it_a)
    return j[0], u
