"""Linear control design on an env's linearised plant: the POD's transfer function and its residue-method tuning,
zero-order-hold and Tustin discretisation, closed-loop eigenvalues, and the discrete LQR.

Pure numpy/scipy on the (A, B, C, D) of ``env.unwrapped.linear_model()`` (a
:class:`wind_grid_envs.sim.studies.modal.LinearModel`: states the deviations of ``info["oracle_state"]``, inputs the
action elements, outputs the reward's signals); nothing here reaches into the simulator.

* POD (power-oscillation damper), the lead-lag stabiliser structure of Kundur (1994) section 12.5 / Example 12.6:
  H(s) = K * sTw/(1 + sTw) * (1 + sT1)/(1 + sT2) * (1 + sT3)/(1 + sT4), output limited.
* Residue method (Pagola, Perez-Arriaga & Verghese 1989; Rogers 2000, "Power System Oscillations", section
  10.3; Kundur 1994 section 12.5): with u = H(s) y fed back, mode i moves by d(lambda_i) = R_i H(lambda_i) to first
  order, R_i = c v_i w_i b the residue of the open loop y/u at lambda_i. The lead-lag stages turn R_i H(lambda_i)
  to 180 degrees (the mode moves straight left), the gain sets how far; the gain is then refined on the exact
  closed loop.
* ZOH: A_d = e^{A dt}, B_d = int_0^dt e^{A s} ds B (Franklin, Powell & Workman 1998, "Digital Control of
  Dynamic Systems", section 4.3), the env's held action. Tustin: s = (2/dt)(z - 1)/(z + 1) (ibid. section 6.3.1).
* Discrete LQR: u_k = -K x_k minimising sum_k x_k' Q x_k + u_k' R u_k, K from the discrete algebraic Riccati
  equation (ibid. section 9.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla


@dataclass(frozen=True)
class PODParams:
    """One POD channel: H(s) = gain * sTw/(1+sTw) * (1+sT1)/(1+sT2) * (1+sT3)/(1+sT4), output clipped to
    +-limit.

    :param gain: K, output units per input unit (action units per pu of the input signal in :class:`agents.POD`).
    :param tw_s: washout time constant Tw, s.
    :param t1_s: first lead-lag numerator time constant, s.
    :param t2_s: first lead-lag denominator time constant, s.
    :param t3_s: second lead-lag numerator time constant, s.
    :param t4_s: second lead-lag denominator time constant, s.
    :param limit: output limit, output units.
    """

    gain: float
    tw_s: float
    t1_s: float
    t2_s: float
    t3_s: float
    t4_s: float
    limit: float

    def response(self, s: complex | np.ndarray) -> complex | np.ndarray:
        """H(s), unlimited."""
        return (self.gain * (s * self.tw_s) / (1 + s * self.tw_s) * (1 + s * self.t1_s) / (1 + s * self.t2_s)
                * (1 + s * self.t3_s) / (1 + s * self.t4_s))  # fmt: skip

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(Ak, Bk, Ck, Dk) of H(s), unlimited: first-order stages in series (the washout, then each lead-lag
        whose time constants are not both zero; a stage with T_num = T_den = 0 is bypassed), one state each, the
        stage's low-pass state."""
        stages = [(-1.0 / self.tw_s, 1.0 / self.tw_s, -1.0, 1.0)]  # y = u - x, x' = (u - x)/Tw
        for tn, td in ((self.t1_s, self.t2_s), (self.t3_s, self.t4_s)):
            if tn == 0 and td == 0:
                continue
            r = tn / td  # y = r u + (1 - r) x, x' = (u - x)/Td
            stages.append((-1.0 / td, 1.0 / td, 1.0 - r, r))
        n = len(stages)
        a, b = np.zeros((n, n)), np.zeros((n, 1))
        in_c, in_d = np.zeros(n), 1.0  # the current stage's input: row over the states, feed-through of u
        for j, (aj, bj, cj, dj) in enumerate(stages):
            a[j] += bj * in_c
            a[j, j] += aj
            b[j, 0] = bj * in_d
            out_c = dj * in_c
            out_c[j] += cj
            in_c, in_d = out_c, dj * in_d
        return a, b, (in_c * self.gain)[None, :], np.array([[in_d * self.gain]])

    @classmethod
    def check(cls, **kw) -> PODParams:
        """A PODParams from keyword values, refusing non-finite or non-positive time constants (a lead-lag stage
        may be bypassed with both of its time constants 0) and a negative limit, by name."""
        p = cls(**{k: float(v) for k, v in kw.items()})
        for name in ("gain", "tw_s", "t1_s", "t2_s", "t3_s", "t4_s", "limit"):
            if not np.isfinite(getattr(p, name)):
                raise ValueError(f"{name} must be finite, got {getattr(p, name)!r}")
        if p.tw_s <= 0 or p.limit < 0:
            raise ValueError(f"tw_s must be > 0 and limit >= 0, got {p.tw_s}, {p.limit}")
        for tn, td, names in ((p.t1_s, p.t2_s, "t1_s/t2_s"), (p.t3_s, p.t4_s, "t3_s/t4_s")):
            if not ((tn == 0 and td == 0) or (tn >= 0 and td > 0)):
                raise ValueError(f"{names} must be a lead-lag (T_num >= 0, T_den > 0) or both 0, got {tn}, {td}")
        return p


def zoh(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation (A_d, B_d) of x' = A x + B u at interval ``dt`` (s), by the matrix
    exponential of [[A, B], [0, 0]] dt (Van Loan 1978)."""
    n, m = b.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n] = a * dt
    big[:n, n:] = b * dt
    e = sla.expm(big)
    return e[:n, :n], e[:n, n:]


def tustin(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, dt: float) -> tuple:
    """Tustin (bilinear) discretisation of (A, B, C, D) at interval ``dt``: x_{k+1} = Ad x_k + Bd u_k,
    y_k = Cd x_k + Dd u_k (the standard realisation, Franklin, Powell & Workman 1998, section 6.3.1)."""
    n = a.shape[0]
    i = np.eye(n)
    m = np.linalg.inv(i - a * dt / 2)
    ad = m @ (i + a * dt / 2)
    bd = m @ b * dt
    cd = c @ m
    dd = d + c @ m @ b * dt / 2
    return ad, bd, cd, dd


def _loop(a, b, c, blocks, channels) -> np.ndarray:
    """[[A + sum B_j s Dk C_i, B_j s Ck], [Bk C_i, Ak]] of the plant (A, B, C) and the channels' blocks."""
    n = a.shape[0]
    sizes = [blk[0].shape[0] for blk in blocks]
    big = np.zeros((n + sum(sizes), n + sum(sizes)))
    big[:n, :n] = a
    o = n
    for (ak, bk, ck, dk), (_, j, i, scale), nk in zip(blocks, channels, sizes, strict=True):
        big[o : o + nk, o : o + nk] = ak
        big[o : o + nk, :n] = bk @ c[i : i + 1]
        big[:n, o : o + nk] += scale * b[:, j : j + 1] @ ck
        big[:n, :n] += scale * dk[0, 0] * b[:, j : j + 1] @ c[i : i + 1]
        o += nk
    return big


def continuous_closed_loop(lm, channels) -> np.ndarray:
    """State matrix of the plant ``lm`` with POD channels in feedback, continuous time, unlimited.

    :param channels: sequence of (PODParams, input index j, output index i, input scale): u_j += scale * H(s) y_i.
    :returns: the closed-loop A (plant states first, then each channel's states).
    """
    if np.any(lm.d != 0):
        raise ValueError("continuous_closed_loop assumes D = 0 (the envs' plants have no feed-through)")
    return _loop(lm.a, lm.b, lm.c, [p.state_space() for p, *_ in channels], channels)


def discrete_closed_loop(lm, channels, dt: float) -> np.ndarray:
    """Transition matrix of the sampled loop, as the env runs it: the plant under a zero-order hold at ``dt``,
    y_k = C x_k sampled at the end of each interval, each POD channel discretised by Tustin, its output held
    over the next interval (u_k = Cd xi_k + Dd y_k, xi_{k+1} = Ad xi_k + Bd y_k), unlimited."""
    if np.any(lm.d != 0):
        raise ValueError("discrete_closed_loop assumes D = 0 (the envs' plants have no feed-through)")
    ad, bd = zoh(lm.a, lm.b, dt)
    return _loop(ad, bd, lm.c, [tustin(*p.state_space(), dt) for p, *_ in channels], channels)


def s_plane(z: np.ndarray, dt: float) -> np.ndarray:
    """Continuous-time equivalents s = ln(z) / dt of discrete eigenvalues ``z``."""
    return np.log(np.asarray(z, dtype=complex)) / dt


def damping(lam) -> np.ndarray:
    """Damping ratio -Re(lambda)/|lambda| (1 for lambda = 0)."""
    lam = np.asarray(lam, dtype=complex)
    mag = np.abs(lam)
    return np.where(mag > 0, -lam.real / np.where(mag > 0, mag, 1.0), 1.0)


def track(eigs: np.ndarray, near: complex) -> complex:
    """The eigenvalue of ``eigs`` (upper half plane) closest to ``near``."""
    up = eigs[eigs.imag > 0]
    return complex(up[np.argmin(np.abs(up - near))])


def closed_loop_mode(lm, channels, lam0: complex, dt: float | None = None, steps: int = 40) -> complex:
    """The closed-loop eigenvalue the open-loop mode ``lam0`` becomes with ``channels`` in place (sampled loop at
    ``dt``, mapped to s = ln(z)/dt; continuous if ``dt`` is None), followed by continuation: every channel's gain
    scaled from 0 to 1 in ``steps`` steps, the nearest eigenvalue taken at each."""
    from dataclasses import replace

    lam = complex(lam0)
    for f in np.linspace(0.0, 1.0, steps + 1):
        ch = [(replace(p, gain=p.gain * f), j, i, sc) for p, j, i, sc in channels]
        if dt is None:
            eigs = np.linalg.eigvals(continuous_closed_loop(lm, ch))
        else:
            eigs = s_plane(np.linalg.eigvals(discrete_closed_loop(lm, ch, dt)), dt)
        lam = track(eigs, lam)
    return lam


def lead_lag_for_angle(phi_rad: float, lam: complex, n_stages: int = 2) -> list[tuple[float, float]]:
    """(T_num, T_den) of ``n_stages`` equal lead-lag stages whose phase at the eigenvalue ``lam`` (1/s) is
    ``phi_rad`` in total. Each stage is placed as in Kundur (1994) section 12.5 / Ogata (2010) 7.11 around
    omega = Im(lam): T_den = 1/(omega sqrt(alpha)), T_num = alpha T_den, and alpha is solved for so that the phase
    at ``lam`` itself (not at j omega) is exact, the residue condition being stated at the eigenvalue (Pagola,
    Perez-Arriaga & Verghese 1989)."""
    from scipy.optimize import brentq

    w = abs(lam.imag)
    target = phi_rad / n_stages

    def phase(log_alpha):
        alpha = np.exp(log_alpha)
        td = 1.0 / (w * np.sqrt(alpha))
        return np.angle((1 + lam * alpha * td) / (1 + lam * td)) - target

    lo, hi = (0.0, 6.0) if target > 0 else (-6.0, 0.0)
    if target == 0:
        return [(0.0, 0.0)] * n_stages
    if phase(lo) * phase(hi) > 0:
        raise ValueError(f"{np.degrees(target):.1f} degrees per stage is out of reach of a lead-lag stage")
    alpha = np.exp(brentq(phase, lo, hi, xtol=1e-12))
    td = 1.0 / (w * np.sqrt(alpha))
    return [(alpha * td, td)] * n_stages


@dataclass
class ResidueDesign:
    """The result of :func:`residue_design`."""

    params: PODParams
    mode_open: complex  # the target mode's eigenvalue, open loop (continuous), 1/s
    mode_closed: complex  # ... closed loop, sampled loop mapped to s = ln(z)/dt, 1/s
    mode_closed_continuous: complex  # ... closed loop, continuous POD and plant, 1/s
    residue: complex  # R_i of the output/input pair at the mode
    compensation_deg: float  # phase the lead-lags supply at the mode (after the sign of the gain)
    min_damping_closed: float  # the least-damped closed-loop oscillatory mode's damping ratio (sampled loop)


#: a sampled closed loop counts as stable when no eigenvalue has a real part above this, 1/s: the decoupled
#: integrators of a WECC plant whose limit is engaged at the operating point (a zero column of A) sit at
#: +-2e-9 from round-off; a time constant of 1e6 s is no instability
STABLE_TOL = 1e-6


def residue_design(lm, mode: complex, j: int, i: int, zeta_target: float, dt: float, tw_s: float = 10.0,
                   limit: float = 1.0, other_channels=(), n_stages: int = 2, gain_max: float = 1e4,
                   best_effort: bool = False) -> ResidueDesign:  # fmt: skip
    """Tune one POD channel u_j = H(s) y_i on the plant ``lm`` for the mode nearest ``mode`` by the residue method.

    Phase: at the mode's eigenvalue lambda the lead-lags supply 180 deg - arg(R_i) - arg(washout(lambda)) -
    arg(e^{-lambda dt/2}) (the half-interval lag of the sample and hold, Franklin, Powell & Workman 1998, section
    6.2), so that d(lambda) = R_i H(lambda) points straight left; the gain's sign absorbs 180 degrees when that
    leaves less to compensate. Gain: the smallest one at which the target mode of the sampled closed loop
    (:func:`discrete_closed_loop`, with ``other_channels`` in place) reaches ``zeta_target``, by bisection from the
    first-order estimate |d(lambda)| / |R_i H_1(lambda)|, every mode staying stable on the way.

    :param best_effort: if the target is out of reach, return the design at the gain of the best damping met on
        the way instead of raising (a start for :func:`refine_design`).
    :raises ValueError: if no gain up to ``gain_max`` reaches the target with a stable loop.
    """
    lam_all, res = lm.residues()
    k = int(np.argmin(np.abs(lam_all - mode)))
    if lam_all[k].imag < 0:
        k = int(np.argmin(np.abs(lam_all - np.conj(lam_all[k]))))
    lam = complex(lam_all[k])
    r = complex(res[k, i, j])
    washout = (lam * tw_s) / (1 + lam * tw_s)
    phi = np.pi - np.angle(r) - np.angle(washout) + lam.imag * dt / 2
    phi = (phi + np.pi) % (2 * np.pi) - np.pi  # (-pi, pi]
    sign = 1.0
    if abs(phi) > np.pi / 2:
        sign = -1.0
        phi = phi - np.pi if phi > 0 else phi + np.pi
    stages = lead_lag_for_angle(phi, lam, n_stages) + [(0.0, 0.0)] * (2 - n_stages)
    (t1, t2), (t3, t4) = stages[0], stages[1]
    base = [tuple(c) for c in other_channels]

    def params(g):
        return PODParams(sign * g, tw_s, t1, t2, t3, t4, limit)

    def loop(g):
        return s_plane(np.linalg.eigvals(discrete_closed_loop(lm, base + [(params(g), j, i, 1.0)], dt)), dt)

    lam_ref = track(loop(0.0), lam)  # the mode with the other channels in place

    def mode_at(g, near):
        z = loop(g)
        return None if z.real.max() > STABLE_TOL else track(z, near)

    zeta0 = float(damping(lam_ref))
    if zeta0 >= zeta_target:
        raise ValueError(f"the mode {lam_ref:.3f} has zeta = {zeta0:.3f} >= {zeta_target} already")
    h1 = abs(r * params(1.0).response(lam) * np.exp(-lam * dt / 2))
    g_est = abs(-zeta_target * abs(lam_ref) - lam_ref.real) / max(h1, 1e-300)
    # scan up in 10 % steps from a tenth of the first-order estimate (which may lie beyond a stability limit),
    # following the mode from step to step, then bisect the last step
    lo, hi, m_lo, best = 0.0, 0.1 * g_est, lam_ref, (zeta0, 0.0)
    while True:
        m_hi = mode_at(hi, m_lo)
        if m_hi is not None and damping(m_hi) >= zeta_target:
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                m_mid = mode_at(mid, m_lo)
                if m_mid is None or damping(m_mid) < zeta_target:
                    lo = mid
                else:
                    hi = mid
            break
        if m_hi is None or hi > gain_max:
            if best_effort:
                hi = best[1]
                break
            raise ValueError(f"no gain up to {min(hi, gain_max):.4g} brings the mode {lam_ref:.3f} to zeta = "
                             f"{zeta_target} with a stable loop (best {best[0]:.3f} at {best[1]:.4g})")  # fmt: skip
        best = max(best, (float(damping(m_hi)), hi))
        lo, hi, m_lo = hi, hi * 1.1, m_hi
    p = params(hi)
    chans = base + [(p, j, i, 1.0)]
    zd = loop(hi)
    osc = zd[np.abs(zd.imag) > 1e-3]
    return ResidueDesign(p, lam, closed_loop_mode(lm, chans, lam, dt), closed_loop_mode(lm, chans, lam), r,
                         float(np.degrees(phi)), float(damping(osc).min()) if len(osc) else 1.0)  # fmt: skip


def refine_design(lm, design: ResidueDesign, j: int, i: int, zeta_target: float, dt: float,
                  zeta_floor: float = 0.1, other_channels=(), max_iter: int = 3000) -> ResidueDesign:  # fmt: skip
    """Refine a :func:`residue_design` whose target the first-order phase condition cannot reach: at the gain the
    target asks for, the loop moves other modes too (here a mode the damper itself creates coalesces with the
    target). Nelder-Mead over log(|K|, T1, T2, T3, T4) from the residue design maximises the target mode's damping
    in the sampled closed loop, subject to a stable loop and every other oscillatory mode (below the Nyquist
    frequency) keeping a damping ratio of at least ``zeta_floor`` (as eigenvalue-based PSS tuning does, e.g.
    Abdel-Magid et al. 1999, IEEE Trans. Power Syst. 14(4)); then the gain is bisected, time constants fixed, to
    the smallest gain that meets ``zeta_target``.

    :raises ValueError: if the optimum misses ``zeta_target``.
    """
    from scipy.optimize import minimize

    p0 = design.params
    sign = float(np.sign(p0.gain))
    base = [tuple(c) for c in other_channels]
    lam_ref = track(s_plane(np.linalg.eigvals(discrete_closed_loop(lm, base, dt)), dt), design.mode_open)
    nyq = np.pi / dt

    def unpack(th):
        g, t1, t2, t3, t4 = np.exp(th)
        return PODParams(sign * g, p0.tw_s, t1, t2, t3, t4, p0.limit)

    def evaluate(p):
        z = s_plane(np.linalg.eigvals(discrete_closed_loop(lm, base + [(p, j, i, 1.0)], dt)), dt)
        osc = z[(z.imag > 1e-3) & (z.imag < 0.8 * nyq)]
        k = int(np.argmin(np.abs(osc - lam_ref)))
        others = np.delete(osc, k)
        return z, osc[k], (float(damping(others).min()) if len(others) else 1.0)

    def cost(th):
        z, mode, others = evaluate(unpack(th))
        if z.real.max() > 1e-9:
            return 1.0 + float(z.real.max())
        return -float(damping(mode)) + 10.0 * max(0.0, zeta_floor - others)

    th0 = np.log([max(abs(p0.gain), 1e-6), p0.t1_s, p0.t2_s, p0.t3_s, p0.t4_s])
    best = minimize(cost, th0, method="Nelder-Mead", options={"maxiter": max_iter, "xatol": 1e-5, "fatol": 1e-8})
    p_best = unpack(best.x)
    z, mode, others = evaluate(p_best)
    if damping(mode) < zeta_target or others < zeta_floor or z.real.max() > 1e-9:
        raise ValueError(f"refinement reaches zeta = {damping(mode):.3f} (others >= {others:.3f}); target "
                         f"{zeta_target}, floor {zeta_floor}")  # fmt: skip
    lo, hi = 0.0, abs(p_best.gain)

    def ok(g):
        zz, mm, oo = evaluate(PODParams(sign * g, *[getattr(p_best, f) for f in ("tw_s", "t1_s", "t2_s", "t3_s",
                                                                                   "t4_s", "limit")]))  # fmt: skip
        return zz.real.max() <= 1e-9 and damping(mm) >= zeta_target and oo >= zeta_floor

    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    p = PODParams(sign * hi, p_best.tw_s, p_best.t1_s, p_best.t2_s, p_best.t3_s, p_best.t4_s, p_best.limit)
    chans = base + [(p, j, i, 1.0)]
    zd = s_plane(np.linalg.eigvals(discrete_closed_loop(lm, chans, dt)), dt)
    osc = zd[np.abs(zd.imag) > 1e-3]
    lead = np.angle(p.response(design.mode_open) / p.gain * (1 + design.mode_open * p.tw_s)
                    / (design.mode_open * p.tw_s))  # fmt: skip
    return ResidueDesign(p, design.mode_open, closed_loop_mode(lm, chans, design.mode_open, dt),
                         closed_loop_mode(lm, chans, design.mode_open), design.residue, float(np.degrees(lead)),
                         float(damping(osc).min()))  # fmt: skip


def dlqr(ad: np.ndarray, bd: np.ndarray, q: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Discrete LQR: (K, P) with u_k = -K x_k minimising sum x'Qx + u'Ru, P the stabilising solution of the
    discrete algebraic Riccati equation P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q."""
    p = sla.solve_discrete_are(ad, bd, q, r)
    k = np.linalg.solve(r + bd.T @ p @ bd, bd.T @ p @ ad)
    return k, p


@dataclass
class LQRDesign:
    """A discrete LQR on one network's linearisation, in coordinates without the plant's marginal modes.

    u_k = u_s - K (T x_k - xi_s): ``T`` maps the full state deviation onto the reduced coordinates, ``xi_s``,
    ``u_s`` are the optimal steady state and input of that network (zero in the pre-fault one).
    """

    k: np.ndarray  # (m, r)
    t: np.ndarray  # (r, n)
    xi_s: np.ndarray  # (r,)
    u_s: np.ndarray  # (m,)
    closed_loop: np.ndarray  # eigenvalues of A_d - B_d K (reduced), discrete

    def action(self, dx: np.ndarray) -> np.ndarray:
        return self.u_s - self.k @ (self.t @ dx - self.xi_s)


def without_marginal_modes(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Q, P): an orthonormal basis Q of the A-invariant subspace ker(W0) that the zero eigenvalues leave (W0 the
    left null space of A: the common rotor-angle drift of a system without an infinite bus, an integrator at
    rest such as the pitch controller's below rated wind) and the projector P = I - V0 (W0 V0)^-1 W0 onto it
    along V0 = ker(A). A maps every state into ker(W0) and A V0 = 0, so xi = Q' P x obeys xi' = Q'AQ xi +
    Q'PB u (+ Q'P f0) exactly; the LQR needs this, the Riccati equation having no stabilising solution with
    a marginal mode the cost does not see."""
    v0 = sla.null_space(a, rcond=1e-9)
    w0 = sla.null_space(a.T, rcond=1e-9).T
    if v0.shape[1] != w0.shape[0]:
        raise ValueError("A's zero eigenvalue is not semisimple")
    if v0.shape[1] == 0:
        return np.eye(a.shape[0]), np.eye(a.shape[0])
    p = np.eye(a.shape[0]) - v0 @ np.linalg.solve(w0 @ v0, w0)
    return sla.null_space(w0), p


#: |eigenvalue| below which a mode of the projected plant counts as marginal (1/s)
MARGINAL_TOL = 1e-6


def lqr_design(lm, weights: np.ndarray, rho: float, dt: float, y_ref: np.ndarray | None = None) -> LQRDesign:
    """The discrete LQR of one network's linear model ``lm`` at interval ``dt`` (ZOH): stage cost
    (y_k - y_ref)' W (y_k - y_ref) + rho |u_k|^2 with W = diag(``weights``), the collapsed eq. (9)/(11) weights.

    After a disturbance (``lm.f0`` != 0) the network's equilibrium moves: the steady state and input minimising
    the stage cost among its equilibria (``xi_s``, ``u_s``; the target calculation of Muske & Rawlings 1993, AIChE
    J. 39(2)) are the regulation point, u_k = u_s - K (xi_k - xi_s); the cost's y_ref defaults to ``lm.y0``
    (the pre-fault outputs when ``lm`` is the pre-fault network)."""
    q_basis, proj = without_marginal_modes(lm.a)
    t = q_basis.T @ proj
    ar, br, cr = t @ lm.a @ q_basis, t @ lm.b, lm.c @ q_basis
    if np.any(np.abs(np.linalg.eigvals(ar)) < MARGINAL_TOL):  # a zero eigenvalue that is not semisimple
        # inert states (zero rows of A and B: a WECC plant's PI at rest inside its deadband, whose output still
        # moves the others) chain into the rotor-angle drift, a Jordan block the projection cannot remove: they
        # stay at their operating point in the linear model, so they are dropped and get no feedback
        keep = np.flatnonzero((np.abs(lm.a).sum(axis=1) > 0) | (np.abs(lm.b).sum(axis=1) > 0))
        sel = np.eye(lm.a.shape[0])[keep]
        q_basis, proj = without_marginal_modes(lm.a[np.ix_(keep, keep)])
        t = q_basis.T @ proj @ sel
        ar, br, cr = t @ lm.a @ sel.T @ q_basis, t @ lm.b, lm.c @ sel.T @ q_basis
    w = np.diag(np.asarray(weights, dtype=float))
    r = rho * np.eye(lm.b.shape[1])
    ad, bd = zoh(ar, br, dt)
    k, _ = dlqr(ad, bd, cr.T @ w @ cr, r)
    f0 = np.zeros(lm.a.shape[0]) if lm.f0 is None else lm.f0
    y_ref = lm.y0 if y_ref is None else np.asarray(y_ref, dtype=float)
    if np.any(f0 != 0) or np.any(lm.y0 != y_ref):
        ainv_b, ainv_f = np.linalg.solve(ar, br), np.linalg.solve(ar, t @ f0)
        g = -cr @ ainv_b  # steady output per steady input
        h = lm.y0 - y_ref - cr @ ainv_f  # steady output offset at zero input
        u_s = -np.linalg.solve(g.T @ w @ g + r, g.T @ w @ h)
        xi_s = -(ainv_b @ u_s + ainv_f)
    else:
        u_s, xi_s = np.zeros(lm.b.shape[1]), np.zeros(ar.shape[0])
    return LQRDesign(k, t, xi_s, u_s, np.linalg.eigvals(ad - bd @ k))
