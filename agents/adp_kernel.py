"""Compiled forward passes and gradients of GrHDP's and direct HDP's networks, and the equations of their online
adaptation (this docstring), which :func:`agents.adp_fused.adapt_fused` computes and :mod:`agents.adp_core` states
in numpy (its test oracle).

Sources: He, Ni & Fu 2012, "A three-network architecture for on-line learning and optimization based on adaptive
dynamic programming", Neurocomputing 78, 3-13 (GrHDP; the paper's [27]); Si & Wang 2001, "On-line learning
control by association and reinforcement", IEEE Trans. Neural Netw. 12(2), 264-276 (direct HDP; He 2012's [24]).

Networks (He 2012 Sec. 2.3, eqs. (9)-(12) and (17)-(19)): three layers, one hidden layer of bipolar sigmoids
phi(z) = (1 - e^-z) / (1 + e^-z) = tanh(z / 2), phi'(z) = (1 - phi^2) / 2, and **no bias terms**: every
pre-activation is a plain weighted sum of the layer's inputs (k = sum_i w_fi y_i, z_i = sum_j w_fij x_j, ...). A
weight matrix is (n_out, n_in).

* action net     x -> u                   bipolar-sigmoid outputs (Si & Wang eq. (9))
* reference net  (x, u) -> s              bipolar-sigmoid output (He eq. (9)); GrHDP only
* critic         (x, u, s) -> J           linear output (He eq. (17)); HDP: (x, u) -> J

Errors (He eqs. (3)-(5); the paper's eq. (6)) with U_c = 0:
e_a = J(t) - U_c;  e_f = alpha J(t) - [J(t-1) - r(t)];  e_c = alpha J(t) - [J(t-1) - s(t)]  (HDP: r(t) for s(t)),
each with E = e^2 / 2. Gradients by the chain rule (He eqs. (6)-(8), (13)-(16), (20)-(23); the paper's eq. (7)):
dE_f/dw_f = alpha e_f (dJ/ds)(ds/dw_f);  dE_c/dw_c = alpha e_c dJ/dw_c;  dE_a/dw_a = e_a (dJ/du)(du/dw_a), where
dJ/du is the total derivative of J(x, u, s(x, u)): the direct path u -> J and the path u -> s -> J (the chain
rule on the critic as a function of u; He 2012 does not write the action gradient out and refers to Si & Wang,
whose critic has no s). Updates are plain gradient steps w <- w - l dE/dw, with no clipping.

Order within one time step (He 2012 Sec. 2.3: the reference net provides s(t), "once the reference network
provides the secondary reinforcement signal s(t) to the critic network, one can adapt the parameters in the critic
network"; He & Zhong 2018, "Learning without external reward", IEEE Comput. Intell. Mag., Aug. 2018,
Algorithm 1, writes the same order out; the action net as in Si & Wang): the reference net, then the critic,
then the action net. Each net repeats its update until its E falls below its threshold T or its internal-cycle
cap N is reached (He Table 1: Nc, Na, Nr "internal cycle", Tc, Ta, Tr "internal training error threshold"),
recomputing the forward pass after every update. ``cooperative=True`` interleaves the reference net's and the
critic's cycles instead (one of each per cycle until both errors are below their thresholds): Tang et al.'s
"cooperative learning strategy" (Sec. III-B, workflow step 4: "above two steps are performed alternately until the
stop criterion is satisfied"; how many critic updates make one of its cycles it leaves open: here one), which He
2012 does not describe; the power-system settings use it (agents.settings), the cart-pole default is He's
sequential order (both measured: benchmarks/studies/adp_cartpole.py). J(t-1) is the critic's output
at the previous step, after that step's updates. ``s_path=False`` drops the u -> s -> J path from the action
gradient (an ablation).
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
def layer_forward(w, inp, out, bipolar):
    """out = phi(W inp) (or W inp when not bipolar); W is (n_out, n_in), no bias (He 2012 eqs. (10), (12))."""
    n_in = inp.shape[0]
    for i in range(w.shape[0]):
        z = 0.0
        for j in range(n_in):
            z += w[i, j] * inp[j]
        out[i] = _phi(z) if bipolar else z


@njit(cache=True, error_model="numpy")
def net_forward(w1, w2, inp, hid, out, bipolar_out):
    layer_forward(w1, inp, hid, True)
    layer_forward(w2, hid, out, bipolar_out)


@njit(cache=True, error_model="numpy")
def net_backward(w1, w2, inp, hid, out, bipolar_out, g_out, g1, g2, g_in, dz2):
    """Given dY/d(out) = g_out (one scalar Y), fill dY/dW1 (g1), dY/dW2 (g2) and dY/d(inp) (g_in).

    ``dz2`` is a buffer of the output size (dY/d(output pre-activation))."""
    nh = hid.shape[0]
    n_in = inp.shape[0]
    for k in range(out.shape[0]):
        dz2[k] = g_out[k] * (0.5 * (1.0 - out[k] * out[k]) if bipolar_out else 1.0)
        for j in range(nh):
            g2[k, j] = dz2[k] * hid[j]
    for i in range(n_in):
        g_in[i] = 0.0
    for j in range(nh):
        dh = 0.0
        for k in range(out.shape[0]):
            dh += dz2[k] * w2[k, j]
        dz1 = dh * 0.5 * (1.0 - hid[j] * hid[j])
        for i in range(n_in):
            g1[j, i] = dz1 * inp[i]
            g_in[i] += dz1 * w1[j, i]


@njit(cache=True, error_model="numpy")
def net_input_grad(w1, w2, inp, hid, out, bipolar_out, g_out, dz2, g_in):
    """dY/d(inp) only (the part of :func:`net_backward` a chain through this net needs)."""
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
def forward_new(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref):
    """:func:`forward_all` into freshly allocated buffers: returns (ha, u, fin, hf, s, cin, hc, j)."""
    nx = x.shape[0]
    m = wa2.shape[0]
    ha = np.empty(wa1.shape[0])
    u = np.empty(m)
    fin = np.empty(nx + m)
    hf = np.empty(wf1.shape[0])
    s = np.zeros(1)
    cin = np.empty(wc1.shape[1])
    hc = np.empty(wc1.shape[0])
    jv = np.empty(1)
    forward_all(wa1, wa2, wf1, wf2, wc1, wc2, x, use_ref, ha, u, fin, hf, s, cin, hc, jv)
    return ha, u, fin, hf, s, cin, hc, jv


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
    dz2 = np.empty(max(m, 1))
    g_c1 = np.zeros_like(wc1)
    g_c2 = np.zeros_like(wc2)
    g_cin = np.empty(cin.shape[0])
    net_backward(wc1, wc2, cin, hc, jv, False, np.ones(1), g_c1, g_c2, g_cin, dz2)
    g_f1 = np.zeros_like(wf1)
    g_f2 = np.zeros_like(wf2)
    g_fin = np.zeros(fin.shape[0])
    g_u = np.empty(m)
    for k in range(m):
        g_u[k] = g_cin[nx + k]
    if use_ref:
        g_s = np.array([g_cin[nx + m]])
        net_backward(wf1, wf2, fin, hf, s, True, g_s, g_f1, g_f2, g_fin, dz2)
        for k in range(m):
            g_u[k] += g_fin[nx + k]
    g_a1 = np.zeros_like(wa1)
    g_a2 = np.zeros_like(wa2)
    g_x = np.empty(nx)
    net_backward(wa1, wa2, x, ha, u, True, g_u, g_a1, g_a2, g_x, dz2)
    return g_c1, g_c2, g_f1, g_f2, g_a1, g_a2
