"""The numerical core of the least-squares ADP agents (:mod:`agents.model_hdp`, :mod:`agents.ls_hdp`): recursive
least squares, quadratic features, the discounted Riccati sweep and its gain, written once in numpy.

Every function works on plain float64 arrays and returns new ones or updates its arguments in place, so that the
compiled batched version (:mod:`agents.lq_batched`) states the same arithmetic and is checked against this one.
"""

from __future__ import annotations

import numpy as np


def rls_update(theta: np.ndarray, p: np.ndarray, phi: np.ndarray, err: np.ndarray, forget: float = 1.0) -> None:
    """One recursive-least-squares step in place (Ljung & Söderström 1983, eq. (2.19); Åström & Wittenmark,
    *Adaptive Control*, 2nd ed., sec. 2.2): k = P phi / (lambda + phi' P phi), theta += k err',
    P = (P - k phi' P) / lambda.

    :param theta: (n_features, n_outputs) parameters; the prediction is ``theta.T @ phi``.
    :param p: (n_features, n_features) covariance, symmetric.
    :param phi: (n_features,) regressor.
    :param err: (n_outputs,) prediction error ``y - theta.T @ phi`` (possibly clipped by the caller).
    :param forget: forgetting factor lambda in (0, 1] (1: none).
    """
    pphi = p @ phi
    k = pphi / (forget + phi @ pphi)
    theta += np.outer(k, err)
    p -= np.outer(k, pphi)
    p /= forget
    p += p.T  # keep P symmetric against rounding
    p *= 0.5


def quad_features(z: np.ndarray) -> np.ndarray:
    """Features of a quadratic form plus linear and constant terms: z_i z_j (i <= j, row-major), z, 1.

    A fitted ``theta`` maps back to the symmetric matrix with :func:`quad_matrix`."""
    n = z.shape[0]
    iu = np.triu_indices(n)
    return np.concatenate([np.outer(z, z)[iu], z, [1.0]])


def n_quad_features(n: int) -> int:
    """The length of :func:`quad_features` of an n-vector."""
    return n * (n + 1) // 2 + n + 1


def quad_matrix(theta: np.ndarray, n: int) -> np.ndarray:
    """The symmetric M with z' M z equal to the quadratic part of ``theta @ quad_features(z)``."""
    m = np.zeros((n, n))
    m[np.triu_indices(n)] = theta[: n * (n + 1) // 2]
    return (m + m.T) / 2.0


def psd_part(m: np.ndarray) -> np.ndarray:
    """The nearest positive semi-definite matrix to a symmetric ``m`` in the Frobenius norm (Higham 1988): its
    negative eigenvalues set to zero."""
    w, v = np.linalg.eigh((m + m.T) / 2.0)
    return (v * np.maximum(w, 0.0)) @ v.T


def riccati_sweeps(p: np.ndarray, a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray, gamma: float,
                   sweeps: int) -> np.ndarray:  # fmt: skip
    """``sweeps`` value-iteration steps of the discounted discrete Riccati equation from ``p`` (Bertsekas,
    *Dynamic Programming and Optimal Control* I, sec. 4.1; Lewis & Vrabie 2009, eq. (22) with gamma):
    P <- Q + gamma A'PA - gamma^2 A'PB (R + gamma B'PB)^-1 B'PA. Returns the new P."""
    for _ in range(sweeps):
        bp = b.T @ p
        g = r + gamma * bp @ b
        k = np.linalg.solve(g, gamma * bp @ a)
        p = q + gamma * a.T @ p @ a - gamma * (a.T @ p @ b) @ k
        p = (p + p.T) / 2.0
    return p


def lq_gain(p: np.ndarray, a: np.ndarray, b: np.ndarray, r: np.ndarray, gamma: float) -> np.ndarray:
    """The greedy gain of the critic V = x'Px: K = (R + gamma B'PB)^-1 gamma B'PA, the action u = -K x minimising
    u'Ru + gamma V(Ax + Bu) (Bradtke, Ydstie & Barto 1994; Lewis & Vrabie 2009, eq. (21))."""
    bp = b.T @ p
    return np.linalg.solve(r + gamma * bp @ b, gamma * bp @ a)


# -- Model-HDP's learning and decision steps, the numpy statement of agents/lq_kernel.py (its test oracle) --------
def model_hdp_learn(st: dict, i: int, x0, u0, r_sum: float, x1, gate: float, obs_skip: float,
                    reject: bool = True, max_run: int = 5) -> None:  # fmt: skip
    """Learner ``i`` of state ``st`` (:func:`agents.lq_kernel.new_state`) learns from one held transition.

    * Skipped if any |observation| reaches ``obs_skip`` (the env clips at 10: a clipped sample is no measurement).
    * Model network x' = A x + B u + c, by RLS on phi = (x, u, 1). The innovation gate (the Kalman filter's
      validation gate, Bar-Shalom & Fortmann 1988, sec. 2.3, on RLS as a Kalman filter for constant parameters,
      Ljung & Söderström 1983, sec. 2.6): a transition whose prediction error e_j exceeds ``gate`` standard
      deviations of its predicted distribution, sqrt(sigma_j^2 (1 + phi'P phi)), is rejected: a fault applied or
      cleared within the interval is another system, which the linear model must not average in. The error
      variances sigma_j^2 are running means of the accepted errors, each clipped at ``gate`` sigma_j. After
      ``max_run`` rejections in a row the next transition is learnt (clipped) whatever its error: an outlier is
      isolated, a run of them is the model being wrong, which a gate must not lock in (measured: with 10 trials
      one Zhangdong seed's gate rejected 275 of 1,050 transitions and the learner locked up at 18 x PI). With
      ``reject`` False the errors are only clipped (the ablation's "clip only" row).
    * Reward network: -r_sum / mean|r_sum| (running mean) by RLS on the quadratic features of (x, u)
      (:func:`quad_features`).
    """
    n, m = x0.shape[0], u0.shape[0]
    cnt = st["counts"][i]
    if max(np.max(np.abs(x0)), np.max(np.abs(x1))) >= obs_skip:
        cnt[2] += 1
        return
    phi = np.concatenate([x0, u0, [1.0]])
    theta, pm, ms = st["theta_m"][i], st["p_m"][i], st["err_ms"][i]
    e = x1 - theta.T @ phi
    s_pred = 1.0 + phi @ (pm @ phi)
    if reject and st["gate_run"][i] < max_run and np.any(np.abs(e) > gate * np.sqrt(ms * s_pred)):
        cnt[1] += 1
        st["gate_run"][i] += 1
        return
    st["gate_run"][i] = 0
    e = np.clip(e, -gate * np.sqrt(ms), gate * np.sqrt(ms))
    st["n_err"][i] += 1.0
    ms += (e * e - ms) / st["n_err"][i]
    rls_update(theta, pm, phi, e)
    cnt[0] += 1
    st["n_r"][i] += 1.0
    st["mean_abs_r"][i] += (abs(r_sum) - st["mean_abs_r"][i]) / st["n_r"][i]
    if st["mean_abs_r"][i] <= 0.0:
        return
    fr = quad_features(phi[: n + m])
    th = st["theta_r"][i]
    er = -r_sum / st["mean_abs_r"][i] - th @ fr
    rls_update(th.reshape(-1, 1), st["p_r"][i], fr, np.array([er]))


def model_hdp_decide(st: dict, i: int, x, noise, gamma: float, r_ratio: float, sweeps: int,
                     supervise: bool) -> np.ndarray:  # fmt: skip
    """Learner ``i``'s action at x in [-1, 1] (the exploration ``noise`` added, then clipped).

    * Critic V = x'Px: the reward network's state block as Q, made positive semi-definite (:func:`psd_part`),
      R = r_ratio tr(Q)/n I; ``sweeps`` discounted Riccati sweeps (:func:`riccati_sweeps`) warm-started from the
      last decision's P, on the model network's (A, B).
    * Actor: u = -K x, K = (R + gamma B'PB)^-1 gamma B'PA (:func:`lq_gain`).
    * Supervisor (``supervise``): a gain whose closed loop A - BK the model predicts to be unstable and less stable
      than its open loop (spectral radius above max(rho(A), 1)) is not applied: the learner does not act (u = 0,
      the PI loops alone) and counts a fallback. (A test on rho(A) >= 1 alone was measured too strict: the
      fitted 100 ms map has slow modes within rounding of 1, and half the Zhangdong seeds then never acted.)
    """
    n, m = x.shape[0], noise.shape[0]
    theta, cnt = st["theta_m"][i], st["counts"][i]
    a, b = theta[:n].T, theta[n : n + m].T
    qx = quad_matrix(st["theta_r"][i], n + m)[:n, :n]
    u = np.zeros(m)
    if np.all(np.isfinite(qx)):
        q = psd_part(qx)
        r = np.eye(m) * (r_ratio * max(np.trace(q), 1e-12) / n)
        p = riccati_sweeps(st["p"][i], a, b, q, r, gamma, sweeps)
        k = lq_gain(p, a, b, r, gamma)
        if np.all(np.isfinite(p)) and np.all(np.isfinite(k)):
            st["p"][i], st["k"][i] = p, k
        u = -(st["k"][i] @ x)
        rho_open = np.abs(np.linalg.eigvals(a)).max()
        rho_closed = np.abs(np.linalg.eigvals(a - b @ st["k"][i])).max()
        if supervise and rho_closed > max(rho_open, 1.0):
            cnt[3] += 1
            u = np.zeros(m)
    return np.clip(u + noise, -1.0, 1.0)


__all__ = [
    "lq_gain",
    "model_hdp_decide",
    "model_hdp_learn",
    "n_quad_features",
    "psd_part",
    "quad_features",
    "quad_matrix",
    "riccati_sweeps",
    "rls_update",
]
