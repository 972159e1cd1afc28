"""Exponential time differencing for the fast first-order linear lags, an option.

The wind cases' fastest dynamics include first-order linear lags of a single state: the GSC's choke-current
loop (dI/dt = -(k_p + R_g) w_b / L_g I + ..., about -200 1/s), the STATCOM's voltage measurement (-1/T_m) and
current regulator (-1/T_i), the thyristor exciters' voltage transducers (-1/T_R). Written
x_i' = lambda_i x_i + N_i(x), with lambda_i the lag's rate (from the device's parameters) and N_i the rest, the
step of those states uses the fourth-order exponential time-differencing Runge-Kutta method of Cox and Matthews
(J. Comput. Phys. 176, 2002, eq. (26)-(29)):

    a   = e^{z/2} x_n + Q N(x_n)                      Q = (e^{z/2} - 1) / lambda,  z = lambda h
    b   = e^{z/2} x_n + Q N(a)
    c   = e^{z/2} a   + Q (2 N(b) - N(x_n))
    x_{n+1} = e^{z} x_n + h [f1 N(x_n) + 2 f2 (N(a) + N(b)) + f3 N(c)]

    f1 = phi1 - 3 phi2 + 4 phi3,   f2 = phi2 - 2 phi3,   f3 = 4 phi3 - phi2   (at z),

with phi_k(z) = sum_n z^n / (n + k)! (phi1 = (e^z - 1)/z, ...). The lag's own response is exact at any h; an
equilibrium of the full system stays one (each stage reproduces it); for lambda = 0 the scheme is classical RK4,
which the other states use as they are (same arithmetic as :func:`.kernel.rk4_step` without lags).

Measured (``python benchmarks/studies/step_schedule.py``): it does not let the wind cases take 10 ms steps. With 4 x
2.5 ms outside 0.1 s after events, under random control inputs, Scenario II's worst signal moves by 2.0 % of its
range with RK4 and by 2.0 % with this step (Scenario I 0.48 / 0.87 %); at 2 x 2.5 ms 0.30 / 0.42 %. The worst
signal is the thyristor exciters' field voltage, E_fd = K_A (V_ref - v_m + v_s) with K_A = 200 and no transient
gain reduction, which turns a 1e-4 pu error of the measured voltage after an input step into 0.02 pu of E_fd;
treating the exciters' transducer lag exponentially as well changes nothing measurable. The lags' own error is
not what limits the step, and the rest of the fast dynamics is coupled through the network (PLL, rotor flux, the
STATCOM's voltage loop), not diagonal. The default stays classical RK4 for every state (``stiff_step="rk4"``).
"""

from __future__ import annotations

import math

from ..jit import njit
from ..models.exciters import exciter_lag
from ..models.layout import (
    D_IGD,
    D_IGQ,
    DP_KP_IG,
    DP_LG,
    DP_RG,
    DP_WB,
    F_DFIG,
    F_MACHINE,
    F_STATCOM,
    FT_COUNT,
    MC_EXC,
    SC_ID,
    SC_IQ,
    SC_VM,
    SP_TI,
    SP_TM,
    control_state,
    first_state,
)

#: rows of the coefficient table: e^{z/2}, Q, e^{z}, h f1, h f2, h f3 (then the first stage's state, a)
ETD_E2, ETD_Q, ETD_E, ETD_F1, ETD_F2, ETD_F3, ETD_A = range(7)
ETD_ROWS = 7
#: below this |z| the phi functions come from their series (20 terms: truncation < 1e-18), above from closed forms
_SERIES_Z = 1.0


@njit
def phi123(z):
    """(phi1, phi2, phi3)(z) of exponential integrators, accurate to rounding for every real z <= 0."""
    if abs(z) < _SERIES_Z:
        p1 = 0.0
        p2 = 0.0
        p3 = 0.0
        term = 1.0  # z^n / n!
        for n in range(20):
            p1 += term / (n + 1)
            p2 += term / ((n + 1) * (n + 2))
            p3 += term / ((n + 1) * (n + 2) * (n + 3))
            term *= z / (n + 1)
        return p1, p2, p3
    ez = math.exp(z)
    p1 = (ez - 1.0) / z
    p2 = (ez - 1.0 - z) / (z * z)
    p3 = (ez - 1.0 - z - 0.5 * z * z) / (z * z * z)
    return p1, p2, p3


@njit
def etd_coefficients(lam, dt, cf):
    """Fill ``cf[:6, i]`` for step ``dt`` (s) for every state with a lag rate ``lam[i]`` != 0 (1/s)."""
    for i in range(lam.shape[0]):
        li = lam[i]
        if li == 0.0:
            continue
        z = li * dt
        h1, _, _ = phi123(0.5 * z)
        p1, p2, p3 = phi123(z)
        cf[ETD_E2, i] = math.exp(0.5 * z)
        cf[ETD_Q, i] = 0.5 * dt * h1
        cf[ETD_E, i] = math.exp(z)
        cf[ETD_F1, i] = dt * (p1 - 3.0 * p2 + 4.0 * p3)
        cf[ETD_F2, i] = dt * (p2 - 2.0 * p3)
        cf[ETD_F3, i] = dt * (4.0 * p3 - p2)


@njit
def lag_rates(fam, mctl, etype, ep, dp, sp, lam):
    """The rates of the first-order linear lags, 1/s, into ``lam`` (zero elsewhere); ``fam``, ``mctl``: the family
    table and the machines' control map.

    Exciters: the lag their family names (:func:`..models.exciters.exciter_lag`). DFIG farm: the GSC choke current
    under its PI loop, (L_g / w_b) dI/dt = k_p (I_ref - I) + x_i - R_g I + ..., so lambda = -(k_p + R_g) w_b / L_g
    on both axes. STATCOM: the voltage measurement, -1 / T_m, and the current regulator's lags, -1 / T_i
    (:mod:`.statcom`)."""
    for i in range(lam.shape[0]):
        lam[i] = 0.0
    for k in range(fam[F_MACHINE, FT_COUNT]):
        slot, rate = exciter_lag(etype[k], ep, k)
        if slot >= 0:
            lam[control_state(fam, mctl, k, MC_EXC) + slot] = rate
    for j in range(fam[F_DFIG, FT_COUNT]):
        o = first_state(fam, F_DFIG, j)
        rate = -(dp[j, DP_KP_IG] + dp[j, DP_RG]) * dp[j, DP_WB] / dp[j, DP_LG]
        lam[o + D_IGD] = rate
        lam[o + D_IGQ] = rate
    for j in range(fam[F_STATCOM, FT_COUNT]):
        o = first_state(fam, F_STATCOM, j)
        lam[o + SC_VM] = -1.0 / sp[j, SP_TM]
        lam[o + SC_ID] = -1.0 / sp[j, SP_TI]
        lam[o + SC_IQ] = -1.0 / sp[j, SP_TI]
