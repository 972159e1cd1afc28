"""Compiled forward passes, gradients and the per-step online adaptation of GrHDP and direct HDP.

Networks (He, Ni & Fu 2012, "A three-network architecture for on-line learning and optimization based on adaptive
dynamic programming", Neurocomputing 78; Si & Wang 2001, IEEE Trans. Neural Netw. 12(2)): one hidden layer of
bipolar sigmoids phi(z) = (1 - e^-z) / (1 + e^-z) = tanh(z / 2), phi'(z) = (1 - phi^2) / 2, every layer with a bias
(the last column of each weight matrix).

* action net   x -> u                     (bipolar-sigmoid outputs)
* reference net (x, u) -> s               (bipolar-sigmoid output; GrHDP only)
* critic       (x, u, s) -> J  or (x, u) -> J for HDP   (linear output)

Errors, paper eq. (6) with U_c = 0: e_a = J(t) - U_c; e_f = alpha J(t) - [J(t-1) - r(t)] (reference net);
e_c = alpha J(t) - [J(t-1) - s(t)] (critic; HDP: r(t) in place of s(t)). Gradients eq. (7) by the chain rule:
dE_c/dw_c = e_c alpha dJ/dw_c; dE_f/dw_f = e_f alpha (dJ/ds)(ds/dw_f); dE_a/dw_a = e_a (dJ/du)(du/dw_a), where
dJ/du is the total derivative, including the path u -> s -> J through the reference net. Updates are plain gradient
steps w <- w - lr dE/dw, and every weight is clipped to [-max_weight, max_weight] afterwards (weight
normalisation, Si & Wang).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def _phi(z):
    """Bipolar sigmoid (1 - e^-z) / (1 + e^-z), evaluated as tanh(z / 2) (one transcendental call)."""
    return math.tanh(0.5 * z)


@njit(cache=True, error_model="numpy")
def layer_forward(w, inp, n_in, out, bipolar):
    """out = phi(W [inp, 1]) (or linear): W is (n_out, n_in + 1)."""
    for i in range(w.shape[0]):
        z = w[i, n_in]
        for j in range(n_in):
            z += w[i, j] * inp[j]
        out[i] = _phi(z) if bipolar else z


@njit(cache=True, error_model="numpy")
def net_forward(w1, w2, inp, hid, out, bipolar_out):
    layer_forward(w1, inp, inp.shape[0], hid, True)
    layer_forward(w2, hid, hid.shape[0], out, bipolar_out)


@njit(cache=True, error_model="numpy")
def net_backward(w1, w2, inp, hid, out, bipolar_out, g_out, g1, g2, g_in):
    """Given dY/d(out) = g_out (for one scalar Y), fill dY/dW1 (g1), dY/dW2 (g2) and dY/d(inp) (g_in).

    dz2 = dY/d(output pre-activation) is kept in the last column of ``g2`` (the bias gradient), so no buffer."""
    nh = hid.shape[0]
    n_in = inp.shape[0]
    for k in range(out.shape[0]):
        dz2 = g_out[k] * (0.5 * (1.0 - out[k] * out[k]) if bipolar_out else 1.0)
        for j in range(nh):
            g2[k, j] = dz2 * hid[j]
        g2[k, nh] = dz2
    for i in range(n_in):
        g_in[i] = 0.0
    for j in range(nh):
        dh = 0.0
        for k in range(out.shape[0]):
            dh += g2[k, nh] * w2[k, j]
        dz1 = dh * 0.5 * (1.0 - hid[j] * hid[j])
        for i in range(n_in):
            g1[j, i] = dz1 * inp[i]
            g_in[i] += dz1 * w1[j, i]
        g1[j, n_in] = dz1


@njit(cache=True, error_model="numpy")
def net_input_grad(w1, w2, inp, hid, out, bipolar_out, g_out, dz2, g_in):
    """dY/d(inp) only (the part of :func:`net_backward` a chain through this net needs); ``dz2`` is a buffer of
    the output size."""
    nh = hid.shape[0]
    n_in = inp.shape[0]
    for k in range(out.shape[0]):
        dz2[k] = g_out[k] * (0.5 * (1.0 - out[k] * out[k]) if bipolar_out else 1.0)
    for i in range(n_in):
        g_in[i] = 0.0
    for j in range(nh):
        dh = 0.0
        for k in range(out.shape[0]):
            dh += dz2[k] * w2[k, j]
        dz1 = dh * 0.5 * (1.0 - hid[j] * hid[j])
        for i in range(n_in):
            g_in[i] += dz1 * w1[j, i]


@njit(cache=True, error_model="numpy")
def _clip_weights(w, wmax):
    for i in range(w.shape[0]):
        for j in range(w.shape[1]):
            if w[i, j] > wmax:
                w[i, j] = wmax
            elif w[i, j] < -wmax:
                w[i, j] = -wmax


@njit(cache=True, error_model="numpy")
def _descend(w1, w2, g1, g2, step, wmax):
    """w <- clip(w - step * g, -wmax, wmax) for both layers of a net."""
    for a in range(w1.shape[0]):
        for b in range(w1.shape[1]):
            w1[a, b] -= step * g1[a, b]
    for a in range(w2.shape[0]):
        for b in range(w2.shape[1]):
            w2[a, b] -= step * g2[a, b]
    _clip_weights(w1, wmax)
    _clip_weights(w2, wmax)


@njit(cache=True, error_model="numpy")
def forward_all(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref, ha, u, fin, hf, s, cin, hc, j):
    """u = A(x); s = R(x, u) (GrHDP); J = C(x, u[, s]). Buffers are filled in place."""
    nx = x.shape[0]
    m = u.shape[0]
    net_forward(wa1, wa2, x, ha, u, True)
    for i in range(nx):
        cin[i] = x[i]
    for i in range(m):
        cin[nx + i] = u[i]
    if use_ref:
        for i in range(nx + m):
            fin[i] = cin[i]
        net_forward(wf1, wf2, fin, hf, s, True)
        cin[nx + m] = s[0]
    net_forward(wc1, wc2, cin, hc, j, False)


@njit(cache=True, error_model="numpy")
def forward_downstream(wf1, wf2, wc1, wc2, x, u, use_ref, from_critic, fin, hf, s, cin, hc, j):
    """Recompute the nets downstream of an update: the reference net and the critic, or the critic alone."""
    if use_ref and not from_critic:
        net_forward(wf1, wf2, fin, hf, s, True)
        cin[x.shape[0] + u.shape[0]] = s[0]
    net_forward(wc1, wc2, cin, hc, j, False)


@njit(cache=True, error_model="numpy")
def forward_new(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref):
    """:func:`forward_all` into freshly allocated buffers: returns (ha, u, fin, hf, s, cin, hc, j)."""
    nx = x.shape[0]
    m = wa2.shape[0]
    ha = np.empty(wa1.shape[0])
    u = np.empty(m)
    fin = np.empty(nx + m)
    hf = np.empty(wf1.shape[0])
    s = np.zeros(1)
    cin = np.empty(wc1.shape[1] - 1)
    hc = np.empty(wc1.shape[0])
    jv = np.empty(1)
    forward_all(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref, ha, u, fin, hf, s, cin, hc, jv)
    return ha, u, fin, hf, s, cin, hc, jv


@njit(cache=True, error_model="numpy")
def adapt(wa1, wa2, wf1, wf2, wc1, wc2, x, r, j_prev, terminal, use_ref, alpha, u_c, lr_a, lr_f, lr_c, n_a, n_f,
          n_c, tol_a, tol_f, tol_c, wmax, counts):  # fmt: skip
    """One online adaptation step at time t: cooperative reference/critic learning, then action learning.

    ``j_prev`` = J(t-1); ``terminal``: no future (alpha J(t) taken as 0 in the errors). Returns (J(t), u(t)) after
    the updates; ``counts`` receives the iterations run [reference, critic, action].
    """
    nx = x.shape[0]
    m = wa2.shape[0]
    ha, u, fin, hf, s, cin, hc, jv = forward_new(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref)
    g_c1 = np.empty_like(wc1)
    g_c2 = np.empty_like(wc2)
    g_cin = np.empty(cin.shape[0])
    g_f1 = np.empty_like(wf1)
    g_f2 = np.empty_like(wf2)
    g_fin = np.empty(fin.shape[0])
    g_a1 = np.empty_like(wa1)
    g_a2 = np.empty_like(wa2)
    g_x = np.empty(nx)
    one = np.ones(1)
    g_s = np.empty(1)
    g_u = np.empty(m)
    dz2 = np.empty(max(m, 1))
    a_fac = 0.0 if terminal else alpha
    # --- cooperative learning of the reference net and the critic (HDP: the critic alone) ---
    it_f = 0
    it_c = 0
    n_coop = max(n_f, n_c) if use_ref else n_c
    for it in range(n_coop):
        done_f = True
        if use_ref and it < n_f:
            e_f = a_fac * jv[0] - (j_prev - r)
            if abs(e_f) > tol_f:
                done_f = False
                # dJ/ds through the critic, then ds/dw_f through the reference net
                net_input_grad(wc1, wc2, cin, hc, jv, False, one, dz2, g_cin)
                g_s[0] = g_cin[nx + m]
                net_backward(wf1, wf2, fin, hf, s, True, g_s, g_f1, g_f2, g_fin)
                _descend(wf1, wf2, g_f1, g_f2, lr_f * e_f * a_fac, wmax)
                it_f += 1
                forward_downstream(wf1, wf2, wc1, wc2, x, u, use_ref, False, fin, hf, s, cin, hc, jv)
        done_c = True
        if it < n_c:
            target_sig = s[0] if use_ref else r
            e_c = a_fac * jv[0] - (j_prev - target_sig)
            if abs(e_c) > tol_c:
                done_c = False
                net_backward(wc1, wc2, cin, hc, jv, False, one, g_c1, g_c2, g_cin)
                _descend(wc1, wc2, g_c1, g_c2, lr_c * e_c * a_fac, wmax)
                it_c += 1
                forward_downstream(wf1, wf2, wc1, wc2, x, u, use_ref, True, fin, hf, s, cin, hc, jv)
        if done_f and done_c:
            break
    # --- action learning: drive J(t) towards U_c through dJ/du (total derivative) ---
    it_a = 0
    for _ in range(n_a):
        e_a = jv[0] - u_c
        if abs(e_a) <= tol_a:
            break
        net_input_grad(wc1, wc2, cin, hc, jv, False, one, dz2, g_cin)
        for k in range(m):
            g_u[k] = g_cin[nx + k]
        if use_ref:
            g_s[0] = g_cin[nx + m]
            net_input_grad(wf1, wf2, fin, hf, s, True, g_s, dz2, g_fin)
            for k in range(m):
                g_u[k] += g_fin[nx + k]
        net_backward(wa1, wa2, x, ha, u, True, g_u, g_a1, g_a2, g_x)
        _descend(wa1, wa2, g_a1, g_a2, lr_a * e_a, wmax)
        it_a += 1
        forward_all(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref, ha, u, fin, hf, s, cin, hc, jv)
    counts[0] = it_f
    counts[1] = it_c
    counts[2] = it_a
    return jv[0], u


@njit(cache=True, error_model="numpy")
def act(wa1, wa2, x):
    """u = A(x) without learning."""
    ha = np.empty(wa1.shape[0])
    u = np.empty(wa2.shape[0])
    net_forward(wa1, wa2, x, ha, u, True)
    return u


@njit(cache=True, error_model="numpy")
def evaluate(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref):
    """(u, s, J) at x without learning."""
    _, u, _, _, s, _, _, jv = forward_new(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref)
    return u, s[0], jv[0]


@njit(cache=True, error_model="numpy")
def grad_j(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref):
    """dJ/dW of every net at x, by the chain rule of eq. (7): (critic W1, W2, reference W1, W2, action W1, W2).
    The action gradient is the total derivative through u -> J and u -> s -> J."""
    nx = x.shape[0]
    m = wa2.shape[0]
    ha, u, fin, hf, s, cin, hc, jv = forward_new(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref)
    g_c1 = np.zeros_like(wc1)
    g_c2 = np.zeros_like(wc2)
    g_cin = np.empty(cin.shape[0])
    net_backward(wc1, wc2, cin, hc, jv, False, np.ones(1), g_c1, g_c2, g_cin)
    g_f1 = np.zeros_like(wf1)
    g_f2 = np.zeros_like(wf2)
    g_fin = np.zeros(fin.shape[0])
    g_u = np.empty(m)
    for k in range(m):
        g_u[k] = g_cin[nx + k]
    if use_ref:
        g_s = np.array([g_cin[nx + m]])
        net_backward(wf1, wf2, fin, hf, s, True, g_s, g_f1, g_f2, g_fin)
        for k in range(m):
            g_u[k] += g_fin[nx + k]
    g_a1 = np.zeros_like(wa1)
    g_a2 = np.zeros_like(wa2)
    g_x = np.empty(nx)
    net_backward(wa1, wa2, x, ha, u, True, g_u, g_a1, g_a2, g_x)
    return g_c1, g_c2, g_f1, g_f2, g_a1, g_a2
