"""The online adaptation of GrHDP and direct HDP as one allocation-free, fused compiled loop.

The equations and the order of updates are :mod:`agents.adp_kernel`'s docstring (it cites He, Ni & Fu 2012 and
Si & Wang 2001 for every convention); :func:`agents.adp_core.numpy_adapt` states them in numpy with the same
floating-point operations in the same order, and the two return bit-identical weights (tests/test_agents.py).
What this kernel adds is only economy of work:

* no array is allocated: the caller passes a workspace (:func:`workspace_size`);
* a gradient is folded into its weight update (w <- w - step (dz g) without storing dz g), and only the input
  gradients a chain needs are formed (dJ/du and dJ/ds, never dJ/dx);
* a net whose weights and leading inputs have not changed since its last forward pass resumes its hidden
  pre-activations from a stored partial sum instead of recomputing it. The sums run over the inputs in the order
  [x, u, s] (z_i = sum_j w_ij in_j, j ascending, from 0.0), so the partial sum over x (or over x and u) is exactly
  the prefix the full sum computes first: during the action net's cycles the critic and the reference net resume
  after x, during the reference net's cycles the critic resumes after (x, u).

The remaining cost is the bipolar sigmoid: at the caps one adaptation evaluates ~5,200 of them (13 per reference
cycle, 6 per critic cycle, 21 per action cycle), each one libm ``tanh`` call (benchmarks/studies/perf_agents.py prints
the count and the measured time per call).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy")
def _workspace_len(nx, m, nh_a, nh_f, nh_c, n_cin):
    """The workspace's length for these sizes (``n_cin``: the critic's inputs); its layout is in adapt_fused."""
    return nh_a + 3 * nh_f + 3 * nh_c + n_cin + max(nh_a, nh_f, nh_c) + 2 * m


def workspace_size(nx: int, m: int, nh_a: int, nh_f: int, nh_c: int, use_ref: bool) -> int:
    """Length of the float64 workspace :func:`adapt_fused` needs for these net sizes."""
    return int(_workspace_len(nx, m, nh_a, nh_f, nh_c, nx + m + (1 if use_ref else 0)))


@njit(cache=True, error_model="numpy")
def _hidden(w1, inp, start, stop, acc, h):
    """acc_i += sum_{j=start}^{stop-1} w1_ij inp_j (j ascending), then h_i = phi(acc_i) = tanh(acc_i / 2).

    The input loop is outside the unit loop, so the units' sums run side by side (each in its own order)."""
    nh = w1.shape[0]
    for j in range(start, stop):
        v = inp[j]
        for i in range(nh):
            acc[i] += w1[i, j] * v
    for i in range(nh):
        h[i] = math.tanh(0.5 * acc[i])


@njit(cache=True, error_model="numpy")
def _fresh(w1, inp, stop, acc, h):
    """Hidden layer from scratch: acc = 0, then :func:`_hidden` over [0, stop)."""
    for i in range(acc.shape[0]):
        acc[i] = 0.0
    _hidden(w1, inp, 0, stop, acc, h)


@njit(cache=True, error_model="numpy")
def _output(w2, h, k):
    """The k-th output pre-activation sum_j w2_kj h_j (from 0.0, j ascending)."""
    z = 0.0
    for j in range(h.shape[0]):
        z += w2[k, j] * h[j]
    return z


@njit(cache=True, error_model="numpy")
def _resume(w1, inp, start, stop, prefix, acc, h):
    """Hidden layer from a stored partial sum: acc = prefix, then :func:`_hidden` over [start, stop)."""
    for i in range(acc.shape[0]):
        acc[i] = prefix[i]
    _hidden(w1, inp, start, stop, acc, h)


@njit(cache=True, error_model="numpy")
def _action_forward(wa1, wa2, x, ha, u, cin):
    """u = A(x) (the action net's part of a forward pass), copied into the critic's inputs after x.

    Row by row with the sum in a register: its weights change every cycle, so no partial sum is kept (measured
    faster here than :func:`_hidden`'s column order)."""
    nx = x.shape[0]
    for i in range(wa1.shape[0]):
        z = 0.0
        for j in range(nx):
            z += wa1[i, j] * x[j]
        ha[i] = math.tanh(0.5 * z)
    for k in range(u.shape[0]):
        u[k] = math.tanh(0.5 * _output(wa2, ha, k))
        cin[nx + k] = u[k]


@njit(cache=True, error_model="numpy")
def _prefix(w1, inp, stop, out):
    """out_i = sum_{j<stop} w1_ij inp_j (from 0.0, j ascending): the partial sum a later pass resumes from."""
    for i in range(w1.shape[0]):
        z = 0.0
        for j in range(stop):
            z += w1[i, j] * inp[j]
        out[i] = z


@njit(cache=True, error_model="numpy")
def _input_grad(w1, w2, h, dz2, i):
    """dY/d(input i) of a one-output net given dY/d(output pre-activation) = dz2 (reference: net_input_grad)."""
    g = 0.0
    for j in range(h.shape[0]):
        dh = 0.0
        dh += dz2 * w2[0, j]
        dz1 = dh * 0.5 * (1.0 - h[j] * h[j])
        g += dz1 * w1[j, i]
    return g


@njit(cache=True, error_model="numpy")
def _descend_one_output(w1, w2, inp, h, dz2, step, dz1):
    """w <- w - step dE/dw for a one-output net, dE/dw from dz2 = dE/d(output pre-activation), fused."""
    nh = h.shape[0]
    for j in range(nh):
        dh = 0.0
        dh += dz2 * w2[0, j]
        dz1[j] = dh * 0.5 * (1.0 - h[j] * h[j])
    for j in range(nh):
        w2[0, j] -= step * (dz2 * h[j])
    for j in range(nh):
        d = dz1[j]
        for i in range(inp.shape[0]):
            w1[j, i] -= step * (d * inp[i])


@njit(cache=True, error_model="numpy")
def adapt_fused(wa1, wa2, wf1, wf2, wc1, wc2, x, r, j_prev, use_ref, alpha, u_c, lr_a, lr_f, lr_c, n_a, n_f, n_c,
                tol_a, tol_f, tol_c, cooperative, s_path, counts, work, u):  # fmt: skip
    """One online adaptation step at time t: the reference net (GrHDP), the critic, then the action net, each until
    E = e^2 / 2 <= its threshold or its cap (module docstring; :func:`agents.adp_core.numpy_adapt` bit for bit).
    ``j_prev`` = J(t-1), ``r`` = r(t) (at a failure step too); ``counts`` receives the iterations run
    [reference, critic, action].

    ``work``: float64 buffer of :func:`workspace_size`; ``u``: receives u(t) after the updates. Returns J(t)."""
    nx = x.shape[0]
    m = wa2.shape[0]
    nh_a = wa1.shape[0]
    nh_f = wf1.shape[0]
    nh_c = wc1.shape[0]
    n_cin = wc1.shape[1]
    n_fin = nx + m
    if work.shape[0] < _workspace_len(nx, m, nh_a, nh_f, nh_c, n_cin):
        raise ValueError("adapt_fused: work is shorter than workspace_size(...)")
    if u.shape[0] != m or n_cin != nx + m + (1 if use_ref else 0):  # the critic takes [x, u, s] or [x, u]
        raise ValueError("adapt_fused: u must have one entry per action and wc1 one column per critic input")
    o = 0
    ha = work[o : o + nh_a]
    o += nh_a
    hf = work[o : o + nh_f]
    o += nh_f
    zf = work[o : o + nh_f]  # reference net hidden pre-activations
    o += nh_f
    hc = work[o : o + nh_c]
    o += nh_c
    zc = work[o : o + nh_c]
    o += nh_c
    pc = work[o : o + nh_c]  # critic prefix (over x, or over x and u)
    o += nh_c
    cin = work[o : o + n_cin]  # [x, u, s]; the reference net's input is its first nx + m entries
    o += n_cin
    dz1 = work[o : o + max(nh_a, nh_f, nh_c)]
    o += max(nh_a, nh_f, nh_c)
    za = work[o : o + m]  # dE/d(action net output pre-activation)
    o += m
    g_u = work[o : o + m]
    o += m
    pf = work[o : o + nh_f]  # reference net prefix over x, for the action net's cycles

    for i in range(nx):
        cin[i] = x[i]

    # ---- forward pass at x --------------------------------------------------------------------------------------
    _action_forward(wa1, wa2, x, ha, u, cin)
    s = 0.0
    if use_ref:
        _fresh(wf1, cin, n_fin, zf, hf)
        s = math.tanh(0.5 * _output(wf2, hf, 0))
        cin[n_fin] = s
    _fresh(wc1, cin, n_cin, zc, hc)
    jv = _output(wc2, hc, 0)

    # ---- reference net and critic ------------------------------------------------------------------------------
    it_f = 0
    it_c = 0
    # the critic's prefix over (x, u) holds while only the reference net changes (not in cooperative mode)
    crit_xu_ok = False
    if use_ref and not cooperative:
        _prefix(wc1, cin, n_fin, pc)
        crit_xu_ok = True
    n_pass = 1 if cooperative else 2
    for p in range(n_pass):
        while True:
            progressed = False
            if use_ref and (cooperative or p == 0) and it_f < n_f:
                e_f = alpha * jv - (j_prev - r)
                if 0.5 * e_f * e_f > tol_f:
                    g_s = _input_grad(wc1, wc2, hc, 1.0, n_fin)  # dJ/ds
                    dz2 = g_s * (0.5 * (1.0 - s * s))
                    _descend_one_output(wf1, wf2, cin[:n_fin], hf, dz2, lr_f * alpha * e_f, dz1)
                    it_f += 1
                    progressed = True
                    _fresh(wf1, cin, n_fin, zf, hf)
                    s = math.tanh(0.5 * _output(wf2, hf, 0))
                    cin[n_fin] = s
                    if crit_xu_ok:
                        _resume(wc1, cin, n_fin, n_cin, pc, zc, hc)
                    else:
                        _fresh(wc1, cin, n_cin, zc, hc)
                    jv = _output(wc2, hc, 0)
            if (cooperative or p == 1 or not use_ref) and it_c < n_c:
                e_c = alpha * jv - (j_prev - (s if use_ref else r))
                if 0.5 * e_c * e_c > tol_c:
                    _descend_one_output(wc1, wc2, cin, hc, 1.0, lr_c * alpha * e_c, dz1)
                    it_c += 1
                    progressed = True
                    crit_xu_ok = False
                    _fresh(wc1, cin, n_cin, zc, hc)
                    jv = _output(wc2, hc, 0)
            if not progressed:
                break
        if not use_ref:
            break

    # ---- action net: the critic and the reference net are fixed from here, so both resume after x ----------------
    it_a = 0
    if n_a > 0:
        _prefix(wc1, cin, nx, pc)
        if use_ref:
            _prefix(wf1, cin, nx, pf)
    while it_a < n_a:
        e_a = jv - u_c
        if 0.5 * e_a * e_a <= tol_a:
            break
        for k in range(m):
            g_u[k] = _input_grad(wc1, wc2, hc, 1.0, nx + k)
        if use_ref and s_path:
            g_s = _input_grad(wc1, wc2, hc, 1.0, n_fin)
            dz2f = g_s * (0.5 * (1.0 - s * s))
            for k in range(m):
                g_u[k] += _input_grad(wf1, wf2, hf, dz2f, nx + k)
        # action net backward and descent; dh from the old W2
        step = lr_a * e_a
        for k in range(m):
            za[k] = g_u[k] * (0.5 * (1.0 - u[k] * u[k]))
        for j in range(nh_a):
            dh = 0.0
            for k in range(m):
                dh += za[k] * wa2[k, j]
            dz1[j] = dh * 0.5 * (1.0 - ha[j] * ha[j])
        for j in range(nh_a):
            d = dz1[j]
            for i in range(nx):
                wa1[j, i] -= step * (d * x[i])
        for k in range(m):
            for j in range(nh_a):
                wa2[k, j] -= step * (za[k] * ha[j])
        it_a += 1
        # forward pass, the critic and reference net resuming after x
        _action_forward(wa1, wa2, x, ha, u, cin)
        if use_ref:
            _resume(wf1, cin, nx, n_fin, pf, zf, hf)
            s = math.tanh(0.5 * _output(wf2, hf, 0))
            cin[n_fin] = s
        _resume(wc1, cin, nx, n_cin, pc, zc, hc)
        jv = _output(wc2, hc, 0)
    counts[0] = it_f
    counts[1] = it_c
    counts[2] = it_a
    return jv
