"""The compiled, batched decision step of :class:`agents.model_hdp.ModelHDP`: N independent learners in one call.

:func:`decide_batch` runs, for every learner i of a batch, the learning step on its last held transition (the
model network's and the reward network's recursive least squares) and then its next decision (the critic's
Riccati sweeps, the greedy actor, the supervisor), exactly as :func:`agents.lq_core.model_hdp_learn` and
:func:`agents.lq_core.model_hdp_decide` state them in numpy (the test oracle; the two agree to rounding, see
tests/test_model_hdp.py). A learner's result does not depend on the others in its batch: row i of a batch is
bit-identical to the same learner run alone.

The learners' state is a set of arrays with the learners along axis 0 (:func:`new_state`); the exploration noise
comes from each learner's own generator outside the kernel, so a learner draws the same numbers alone or batched.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: the learners' state arrays and their shapes, for n observations and m actions (nf = n + m + 1 model features,
#: nq = quadratic features of (x, u)); scalars per learner are shape (N,)
STATE_FIELDS = (
    "theta_m",
    "p_m",
    "err_ms",
    "n_err",
    "theta_r",
    "p_r",
    "mean_abs_r",
    "n_r",
    "p",
    "k",
    "counts",
    "gate_run",
)
#: ``counts`` columns: transitions learnt, rejected by the innovation gate, skipped (|obs| too large), fallbacks
COUNT_NAMES = ("learnt", "gated", "skipped", "fallback")


def new_state(n_learners: int, n: int, m: int, p0: float, err_rms0: float) -> dict:
    """Fresh learners: zero model and reward parameters, covariances p0 I, the error prior err_rms0^2."""
    nf, nq = n + m + 1, (n + m) * (n + m + 1) // 2 + n + m + 1
    nl = n_learners
    return {
        "theta_m": np.zeros((nl, nf, n)),
        "p_m": np.repeat((np.eye(nf) * p0)[None], nl, axis=0),
        "err_ms": np.full((nl, n), err_rms0**2),
        "n_err": np.ones(nl),
        "theta_r": np.zeros((nl, nq)),
        "p_r": np.repeat((np.eye(nq) * p0)[None], nl, axis=0),
        "mean_abs_r": np.zeros(nl),
        "n_r": np.zeros(nl),
        "p": np.zeros((nl, n, n)),
        "k": np.zeros((nl, m, n)),
        "counts": np.zeros((nl, len(COUNT_NAMES)), np.int64),
        "gate_run": np.zeros(nl, np.int64),
    }


@njit(cache=True)
def _rls(theta, p, phi, err):
    """RLS step in place (lq_core.rls_update without forgetting): theta (nf, no), p (nf, nf), phi, err (no,)."""
    nf = phi.shape[0]
    pphi = p @ phi
    den = 1.0 + phi @ pphi
    for a in range(nf):
        ka = pphi[a] / den
        for j in range(err.shape[0]):
            theta[a, j] += ka * err[j]
    for a in range(nf):
        ka = pphi[a] / den
        for b in range(nf):
            p[a, b] -= ka * pphi[b]
    for a in range(nf):
        for b in range(a + 1, nf):
            s = 0.5 * (p[a, b] + p[b, a])
            p[a, b] = s
            p[b, a] = s


@njit(cache=True)
def _learn(i, st_theta_m, st_p_m, st_err_ms, st_n_err, st_theta_r, st_p_r, st_mean_abs_r, st_n_r, counts, gate_run,
           x0, u0, r_sum, x1, gate, reject, max_run, obs_skip):  # fmt: skip
    n, m = x0.shape[0], u0.shape[0]
    big = 0.0
    for j in range(n):
        big = max(big, abs(x0[j]), abs(x1[j]))
    if big >= obs_skip:
        counts[i, 2] += 1
        return
    nf = n + m + 1
    phi = np.empty(nf)
    phi[:n] = x0
    phi[n : n + m] = u0
    phi[nf - 1] = 1.0
    theta = st_theta_m[i]
    pm = st_p_m[i]
    e = x1 - theta.T @ phi
    s_pred = 1.0 + phi @ (pm @ phi)
    ms = st_err_ms[i]
    if reject and gate_run[i] < max_run:
        for j in range(n):  # the innovation gate: a transition the model cannot have produced is not learnt
            if abs(e[j]) > gate * np.sqrt(ms[j] * s_pred):
                counts[i, 1] += 1
                gate_run[i] += 1
                return
    gate_run[i] = 0
    for j in range(n):
        lim = gate * np.sqrt(ms[j])
        e[j] = min(max(e[j], -lim), lim)
    st_n_err[i] += 1.0
    for j in range(n):
        ms[j] += (e[j] * e[j] - ms[j]) / st_n_err[i]
    _rls(theta, pm, phi, e)
    counts[i, 0] += 1
    st_n_r[i] += 1.0
    st_mean_abs_r[i] += (abs(r_sum) - st_mean_abs_r[i]) / st_n_r[i]
    if st_mean_abs_r[i] <= 0.0:
        return
    z = phi[: n + m]
    nz = n + m
    nq = st_theta_r.shape[1]
    fr = np.empty(nq)
    c = 0
    for a in range(nz):
        for b in range(a, nz):
            fr[c] = z[a] * z[b]
            c += 1
    fr[c : c + nz] = z
    fr[nq - 1] = 1.0
    th = st_theta_r[i]
    er = np.empty(1)
    er[0] = -r_sum / st_mean_abs_r[i] - th @ fr
    _rls(th.reshape(nq, 1), st_p_r[i], fr, er)


@njit(cache=True)
def _spectral_radius(a):
    return np.max(np.abs(np.linalg.eigvals(a.astype(np.complex128))))


@njit(cache=True)
def _decide(i, st_theta_m, st_theta_r, st_p, st_k, counts, x, noise, gamma, r_ratio, sweeps, supervise):
    n, m = x.shape[0], noise.shape[0]
    nz = n + m
    theta = st_theta_m[i]
    a = np.ascontiguousarray(theta[:n].T)
    b = np.ascontiguousarray(theta[n : n + m].T)
    th = st_theta_r[i]
    mq = np.zeros((nz, nz))
    c = 0
    for r in range(nz):
        for s in range(r, nz):
            mq[r, s] = th[c]
            c += 1
    qx = np.empty((n, n))
    for r in range(n):
        for s in range(n):
            qx[r, s] = 0.5 * (mq[r, s] + mq[s, r])
    ok = True
    for r in range(n):
        for s in range(n):
            if not np.isfinite(qx[r, s]):
                ok = False
    u = np.zeros(m)
    if ok:
        w, v = np.linalg.eigh(qx)
        q = (v * np.maximum(w, 0.0)) @ v.T
        tr = 0.0
        for r in range(n):
            tr += q[r, r]
        rr = np.eye(m) * (r_ratio * max(tr, 1e-12) / n)
        p = st_p[i].copy()
        for _ in range(sweeps):
            bp = b.T @ p
            g = rr + gamma * (bp @ b)
            kk = np.linalg.solve(g, gamma * (bp @ a))
            p = q + gamma * (a.T @ p @ a) - gamma * ((a.T @ p @ b) @ kk)
            p = 0.5 * (p + p.T)
        bp = b.T @ p
        kk = np.linalg.solve(rr + gamma * (bp @ b), gamma * (bp @ a))
        if np.all(np.isfinite(p)) and np.all(np.isfinite(kk)):
            st_p[i] = p
            st_k[i] = kk
        u = -(st_k[i] @ x)
        if supervise and _spectral_radius(a - b @ st_k[i]) > max(_spectral_radius(a), 1.0):
            counts[i, 3] += 1  # the supervisor: feedback the model predicts to destabilise is not applied
            u[:] = 0.0
    for j in range(m):
        u[j] = min(max(u[j] + noise[j], -1.0), 1.0)
    return u


@njit(cache=True)
def decide_batch(due, learn, x0, u0, r_sum, x1, x, noise, theta_m, p_m, err_ms, n_err, theta_r, p_r, mean_abs_r, n_r,
                 p, k, counts, gate_run, gamma, r_ratio, sweeps, gate, reject, max_run, obs_skip, supervise,
                 out_u):  # fmt: skip
    """For each learner i with ``due[i]``: if ``learn[i]``, learn from its held transition (x0[i], u0[i], r_sum[i],
    x1[i]) (``reject``: the innovation gate rejects, at most ``max_run`` transitions in a row; else it only clips
    the errors at ``gate`` sigma); then decide
    its next action at x[i] with exploration ``noise[i]``, into ``out_u[i]`` (in [-1, 1]).
    The other learners are not touched."""
    for i in range(x.shape[0]):
        if not due[i]:
            continue
        if learn[i]:
            _learn(i, theta_m, p_m, err_ms, n_err, theta_r, p_r, mean_abs_r, n_r, counts, gate_run, x0[i], u0[i],
                   r_sum[i], x1[i], gate, reject, max_run, obs_skip)  # fmt: skip
        out_u[i] = _decide(i, theta_m, theta_r, p, k, counts, x[i], noise[i], gamma, r_ratio, sweeps, supervise)


__all__ = ["COUNT_NAMES", "STATE_FIELDS", "decide_batch", "new_state"]
