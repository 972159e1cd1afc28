"""Aggregated DFIG wind farm: N identical 1.5 MW doubly-fed induction generator turbines. The family's module: its
compiled equations, its case table ([dfig], [dfig_types]), its parameter assembly and its steady state.

Per unit on the farm's own base (S = N x rating, rated stator voltage), time in s, angles in rad, pitch in deg.
Currents follow the generator convention at the stator and the GSC (out of the machine into the grid) and the
motor convention in the rotor (into the rotor from the RSC).

Induction generator, stator transients neglected (voltage behind transient reactance; Ekanayake, Holdsworth, Wu
and Jenkins, IEEE Trans. Power Syst. 18(2), 2003, eqs. (7)-(12), in complex synchronous-frame form):

    V = E' - (Rs + j X') I_s,            X' = Ls - Lm^2 / Lr,  Ls = Lls + Lm,  Lr = Llr + Lm
    dE'/dt = w_b [ -(Rr/Lr) (E' + j (Ls - X') I_s) - j s E' + j (Lm/Lr) V_r ],   s = 1 - w_r
    I_r = -j E' / Lm + (Lm / Lr) I_s,    T_em = Re(E' conj(I_s))

The stator is a Norton source E' / (Rs + j X') into the network; the admittance sits in the factorised network.

Converters: a synchronous-reference-frame PLL gives the angle theta of the terminal voltage. The RSC works in
the stator-flux frame (theta - pi/2), where P_s ~ V Lm i_qr / Ls and Q_s ~ V (Lm i_dr - V) / Ls (paper Sec. II-B-2:
active power through v_qr, voltage/reactive power through v_dr): outer PI loops P -> i_qr_ref and Q -> i_dr_ref
(Q_ref = Qs0 + dQref), a rotor-current magnitude limit with reactive priority (10 % of the limit kept for i_qr),
back-calculation anti-windup (20 ms), inner PI loops with the
cross-coupling compensation v_r,ff = j s (sigma Lr I_r + (Lm/Ls) |psi_s|). The GSC works in the voltage frame:
a dc-voltage PI gives i_dg_ref (i_qg_ref = 0), current PI loops with decoupling drive the choke
(Lg / w_b) dI_g/dt = V_conv - V - (Rg + j Lg) I_g. The dc link: 2 H_dc V_dc dV_dc/dt = -P_rotor - P_gsc.

Drive train, paper eqs. (1)-(4) in speed form: 2 Ht dw_t/dt = T_m - T_sh, 2 Hg dw_r/dt = T_sh - T_em,
d theta_tw/dt = w_b,sh (w_t - w_r) with w_b,sh = w_b / p (shaft angle in generator mechanical rad),
T_sh = K_sh theta_tw + D_sh (w_t - w_r).

Aerodynamics: P_m = 1/2 rho pi R^2 C_p(lambda, beta) v^3 with the Heier C_p curve (Heier, Grid Integration of
Wind Energy Conversion Systems, 1998; the MATLAB/Simulink wind-turbine block):
1/lambda_i = 1/(lambda + 0.08 beta) - 0.035/(beta^3 + 1),
C_p = c1 (c2/lambda_i - c3 beta - c4) exp(-c5/lambda_i) + c6 lambda.
MPPT: P_ref = min(k_opt w_r^3, P_max); pitch: PI on (w_r - w_max) through a servo lag with a rate limit.

Wind-turbine normalisation (MATLAB/Simulink wind-turbine block, see the case files): the power at the base wind
speed v_base with the rotor at w_rated is k_p of the nominal mechanical power, at lambda_nom = lambda_opt of the
Heier curve. Written out physically, 1/2 rho A = k_p P_mech / (C_p,max v_base^3) and the tip-speed ratio is
lambda = (w_t / w_rated) lambda_opt v_base / v.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..jit import njit
from .converter_control import T_AW, DeviceInitError, srf_pll
from .family import REF_BUS, ArraySpec, Family, SystemField, TableSpec
from .layout import (
    D_BETA,
    D_EIM,
    D_ERE,
    D_IGD,
    D_IGQ,
    D_PLL,
    D_PLLI,
    D_TW,
    D_VDC,
    D_WG,
    D_WT,
    D_XBETA,
    D_XIGD,
    D_XIGQ,
    D_XIRD,
    D_XIRQ,
    D_XP,
    D_XQ,
    D_XVDC,
    DFIG_STATE_NAMES,
    DP_BMAX,
    DP_BRATE,
    DP_C1,
    DP_C2,
    DP_C3,
    DP_C4,
    DP_C5,
    DP_C6,
    DP_DQREF,
    DP_DSH,
    DP_HDC,
    DP_HG,
    DP_HT,
    DP_IGMAX,
    DP_IRMAX,
    DP_KI_B,
    DP_KI_DC,
    DP_KI_IG,
    DP_KI_IR,
    DP_KI_P,
    DP_KI_PLL,
    DP_KI_Q,
    DP_KOPT,
    DP_KP_B,
    DP_KP_DC,
    DP_KP_IG,
    DP_KP_IR,
    DP_KP_P,
    DP_KP_PLL,
    DP_KP_Q,
    DP_KSH,
    DP_LG,
    DP_LM,
    DP_LR,
    DP_LS,
    DP_OMB_R,
    DP_PAERO_K,
    DP_PMAX,
    DP_QREF,
    DP_RG,
    DP_RR,
    DP_RS,
    DP_SRATIO,
    DP_TB,
    DP_VDCREF,
    DP_VRMAX,
    DP_VW,
    DP_WB,
    DP_WBSH,
    DP_WMAX,
    DP_XP,
    DP_YIM,
    DP_YRE,
    DS_IRD,
    DS_IRQ,
    NDP,
    NDS,
    NS_DFIG,
)
from .schema import FLOAT, INT, REQUIRED, STR, CaseError

if TYPE_CHECKING:
    from ..case import ParamSet

#: i_dr limit as a fraction of the rotor-current limit, sqrt(1 - 0.1^2): 10 % stays for i_qr (reactive priority)
D_PRIORITY = 0.99498743710662


@njit
def cp_heier(lam, beta, c1, c2, c3, c4, c5, c6):
    """Power coefficient C_p(lambda, beta) of the Heier curve (beta in degrees); 0 for lambda <= 0."""
    if lam <= 0.0:
        return 0.0
    inv_li = 1.0 / (lam + 0.08 * beta) - 0.035 / (beta * beta * beta + 1.0)
    cp = c1 * (c2 * inv_li - c3 * beta - c4) * math.exp(-c5 * inv_li) + c6 * lam
    return max(cp, 0.0)


@njit
def aero_power(wt, beta, j, dp):
    """Aerodynamic power of one turbine in pu of its rating: P_m = 1/2 rho pi R^2 C_p v^3 / S_rating."""
    v = dp[j, DP_VW]
    lam = wt * dp[j, DP_OMB_R] / v  # tip-speed ratio: w_t * Omega_base * R / v
    cp = cp_heier(lam, beta, dp[j, DP_C1], dp[j, DP_C2], dp[j, DP_C3], dp[j, DP_C4], dp[j, DP_C5], dp[j, DP_C6])
    return dp[j, DP_PAERO_K] * cp * v * v * v


@njit
def dfig_injection(x, o, j, dp):
    """Current injected by the farm into the network, system base: stator Norton source plus GSC current."""
    e = complex(x[o + D_ERE], x[o + D_EIM])
    th = x[o + D_PLL]
    ig = complex(x[o + D_IGD], x[o + D_IGQ]) * complex(math.cos(th), math.sin(th))
    return (e * complex(dp[j, DP_YRE], dp[j, DP_YIM]) + ig) * dp[j, DP_SRATIO]


@njit
def _clip(v, lo, hi):
    return min(max(v, lo), hi)


@njit
def _aw_rate(dxi, u, lo, hi, err):
    """Conditional integration: stop integrating while the output is saturated in the error's direction."""
    if (u >= hi and err > 0.0) or (u <= lo and err < 0.0):
        return 0.0
    return dxi


@njit
def dfig_eval(x, o, j, dp, v, dx, sig, dq_pod):
    """Derivatives of one farm's states into ``dx`` (if ``dx`` has entries) and its signals into ``sig``.

    ``v``: terminal voltage (complex, pu). ``dq_pod``: the POD devices' output onto this farm's Delta Q_ref, pu of
    the farm rating (see :mod:`.pod`), added to Qs0 + dQref; no signal depends on it algebraically. ``sig``
    (length NDS): [P_e, Q_e, P_s, Q_s, P_g, |I_r|, T_em, T_m, P_ref, i_dr, i_qr, |V|, P_rotor, w_r, beta, V_dc] on
    the farm base.
    """
    wb = dp[j, DP_WB]
    lm = dp[j, DP_LM]
    lr = dp[j, DP_LR]
    ls = dp[j, DP_LS]
    xp = dp[j, DP_XP]
    rr = dp[j, DP_RR]
    e = complex(x[o + D_ERE], x[o + D_EIM])
    wt = x[o + D_WT]
    wr = x[o + D_WG]
    slip = 1.0 - wr
    th = x[o + D_PLL]
    ejt = complex(math.cos(th), math.sin(th))
    ejf = ejt * complex(0.0, -1.0)  # stator-flux frame: theta - pi/2
    vm = abs(v)
    vp = v * ejt.conjugate()  # voltage in the PLL frame
    # PLL (normalised phase detector)
    dw_pll, dxi_pll = srf_pll(vp.imag, vm, x[o + D_PLLI], dp[j, DP_KP_PLL], dp[j, DP_KI_PLL])
    # stator, rotor and GSC currents
    i_s = (e - v) * complex(dp[j, DP_YRE], dp[j, DP_YIM])
    i_r = complex(0.0, -1.0) * e / lm + (lm / lr) * i_s
    irf = i_r * ejf.conjugate()
    ird = irf.real
    irq = irf.imag
    igp = complex(x[o + D_IGD], x[o + D_IGQ])
    ss = v * i_s.conjugate()
    sg = vp * igp.conjugate()
    p_e = ss.real + sg.real
    q_e = ss.imag + sg.imag
    # MPPT power reference and outer loops
    p_ref = _clip(dp[j, DP_KOPT] * wr * wr * wr, 0.0, dp[j, DP_PMAX])
    err_p = p_ref - p_e
    err_q = dp[j, DP_QREF] + dp[j, DP_DQREF] + dq_pod - ss.imag
    irmax = dp[j, DP_IRMAX]
    ird_u = dp[j, DP_KP_Q] * err_q + x[o + D_XQ]
    ird_ref = _clip(ird_u, -irmax * D_PRIORITY, irmax * D_PRIORITY)
    irq_lim = math.sqrt(max(irmax * irmax - ird_ref * ird_ref, 0.0))
    irq_u = dp[j, DP_KP_P] * err_p + x[o + D_XP]
    irq_ref = _clip(irq_u, -irq_lim, irq_lim)
    # inner rotor-current loops with cross-coupling compensation, rotor-voltage limit
    sig_lr = lr - lm * lm / ls
    psi = vm  # |psi_s| = |V| / w_s, w_s = 1 pu
    ed = ird_ref - ird
    eq = irq_ref - irq
    vrd_pi = dp[j, DP_KP_IR] * ed + x[o + D_XIRD]
    vrq_pi = dp[j, DP_KP_IR] * eq + x[o + D_XIRQ]
    vrd = vrd_pi - slip * sig_lr * irq
    vrq = vrq_pi + slip * (sig_lr * ird + lm / ls * psi)
    vr_mag = math.sqrt(vrd * vrd + vrq * vrq)
    aw_d = 0.0
    aw_q = 0.0
    if vr_mag > dp[j, DP_VRMAX]:
        scale = dp[j, DP_VRMAX] / vr_mag
        aw_d = (scale - 1.0) * vrd
        aw_q = (scale - 1.0) * vrq
        vrd *= scale
        vrq *= scale
    v_r = complex(vrd, vrq) * ejf
    p_rotor = (v_r * i_r.conjugate()).real  # power from the dc link into the rotor
    # GSC: dc-voltage loop and choke current loops (PLL frame)
    vdc = x[o + D_VDC]
    err_dc = vdc - dp[j, DP_VDCREF]
    igmax = dp[j, DP_IGMAX]
    igd_u = dp[j, DP_KP_DC] * err_dc + x[o + D_XVDC]
    igd_ref = _clip(igd_u, -igmax, igmax)
    eg_d = igd_ref - igp.real
    eg_q = 0.0 - igp.imag
    lg = dp[j, DP_LG]
    rg = dp[j, DP_RG]
    ud = dp[j, DP_KP_IG] * eg_d + x[o + D_XIGD]
    uq = dp[j, DP_KP_IG] * eg_q + x[o + D_XIGQ]
    v_conv = vp + complex(ud, uq) + complex(0.0, lg) * igp
    p_gsc = (v_conv * igp.conjugate()).real
    # mechanics
    t_em = (e * i_s.conjugate()).real
    beta = x[o + D_BETA]
    p_m = aero_power(wt, beta, j, dp)
    t_m = p_m / max(wt, 0.05)
    dwtr = wt - wr
    t_sh = dp[j, DP_KSH] * x[o + D_TW] + dp[j, DP_DSH] * dwtr
    if dx.shape[0] > 0:
        de = wb * (
            -(rr / lr) * (e + complex(0.0, ls - xp) * i_s) - complex(0.0, slip) * e + complex(0.0, lm / lr) * v_r
        )
        dx[o + D_ERE] = de.real
        dx[o + D_EIM] = de.imag
        dx[o + D_WT] = (t_m - t_sh) / (2.0 * dp[j, DP_HT])
        dx[o + D_WG] = (t_sh - t_em) / (2.0 * dp[j, DP_HG])
        dx[o + D_TW] = dp[j, DP_WBSH] * dwtr
        dx[o + D_PLL] = wb * dw_pll
        dx[o + D_PLLI] = dxi_pll
        # back-calculation anti-windup: each integrator tracks its limited output (T_AW)
        dx[o + D_XP] = dp[j, DP_KI_P] * err_p + (irq_ref - irq_u) / T_AW
        dx[o + D_XQ] = dp[j, DP_KI_Q] * err_q + (ird_ref - ird_u) / T_AW
        dx[o + D_XIRD] = dp[j, DP_KI_IR] * ed + aw_d / T_AW
        dx[o + D_XIRQ] = dp[j, DP_KI_IR] * eq + aw_q / T_AW
        dx[o + D_VDC] = (-p_rotor - p_gsc) / (2.0 * dp[j, DP_HDC] * max(vdc, 0.1))
        dx[o + D_XVDC] = dp[j, DP_KI_DC] * err_dc + (igd_ref - igd_u) / T_AW
        didq = (complex(ud, uq) - rg * igp) * (wb / lg)
        dx[o + D_IGD] = didq.real
        dx[o + D_IGQ] = didq.imag
        dx[o + D_XIGD] = dp[j, DP_KI_IG] * eg_d
        dx[o + D_XIGQ] = dp[j, DP_KI_IG] * eg_q
        # pitch: PI on the speed error through a servo lag with a rate limit
        err_w = wr - dp[j, DP_WMAX]
        b_u = dp[j, DP_KP_B] * err_w + x[o + D_XBETA]
        b_ref = _clip(b_u, 0.0, dp[j, DP_BMAX])
        dx[o + D_BETA] = _clip((b_ref - beta) / dp[j, DP_TB], -dp[j, DP_BRATE], dp[j, DP_BRATE])
        dx[o + D_XBETA] = _aw_rate(dp[j, DP_KI_B] * err_w, b_u, 0.0, dp[j, DP_BMAX], err_w)
    sig[0] = p_e
    sig[1] = q_e
    sig[2] = ss.real
    sig[3] = ss.imag
    sig[4] = sg.real
    sig[5] = abs(i_r)
    sig[6] = t_em
    sig[7] = t_m
    sig[8] = p_ref
    sig[9] = ird
    sig[10] = irq
    sig[11] = vm
    sig[12] = p_rotor
    sig[13] = wr
    sig[14] = beta
    sig[15] = vdc


@njit
def dfig_clamp(x, o, j, dp):
    """Keep the pitch angle and its integrator inside [0, beta_max] after an update."""
    x[o + D_BETA] = _clip(x[o + D_BETA], 0.0, dp[j, DP_BMAX])
    x[o + D_XBETA] = _clip(x[o + D_XBETA], -dp[j, DP_BMAX], dp[j, DP_BMAX])


# -- the Python side: case table, parameters, initialisation --------------------------------------------------
#: the case file's [dfig] table: one row per farm
TABLE_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "bus": (INT, REQUIRED, "any"),
    "type": (STR, REQUIRED, "any"),
    "n_turbines": (INT, REQUIRED, "pos"),
    "wind_ms": (FLOAT, REQUIRED, "pos"),
    "qs0_pu": (FLOAT, 0.0, "any"),
}
#: the case file's [dfig_types.NAME] parameter sets (values with units and a source)
TYPES_SCHEMA: dict[str, str] = {
    "unit_mva": "pos", "unit_mw": "pos", "vn_kv": "pos", "rs": "nonneg", "lls": "pos", "rr": "pos",
    "llr": "pos", "lm": "pos", "ht_s": "pos", "hg_s": "pos", "ksh": "pos", "dsh": "nonneg",
    "shaft_pole_pairs": "pos", "rho_kg_m3": "pos", "p_at_base_wind_pu": "pos", "rated_wind_ms": "pos",
    "w_rated_pu": "pos",
    "cp_c1": "any", "cp_c2": "any", "cp_c3": "any", "cp_c4": "any", "cp_c5": "any", "cp_c6": "any",
    "p_max_pu": "pos", "w_max_pu": "pos",
    "pll_kp": "pos", "pll_ki": "pos", "p_kp": "nonneg", "p_ki": "pos", "q_kp": "nonneg", "q_ki": "pos",
    "ir_kp": "pos", "ir_ki": "nonneg", "ir_max_pu": "pos", "vr_max_pu": "pos", "vdc_kv": "pos",
    "c_dc_uf": "pos", "vdc_kp": "nonneg", "vdc_ki": "pos", "lg_pu": "pos", "rg_pu": "nonneg",
    "ig_kp": "pos", "ig_ki": "nonneg", "ig_max_pu": "pos", "pitch_kp": "nonneg", "pitch_ki": "nonneg",
    "pitch_t_s": "pos", "pitch_rate_deg_s": "pos", "pitch_max_deg": "pos",
}  # fmt: skip


def cp_optimum(c: tuple[float, ...]) -> tuple[float, float]:
    """(lambda_opt, C_p,max) of the Heier curve at zero pitch (golden-section search on lambda in [2, 16])."""
    f = lambda lam: -cp_heier(lam, 0.0, *c)  # noqa: E731
    a, b = 2.0, 16.0
    g = (math.sqrt(5) - 1) / 2
    x1, x2 = b - g * (b - a), a + g * (b - a)
    for _ in range(200):
        if f(x1) < f(x2):
            b, x2 = x2, x1
            x1 = b - g * (b - a)
        else:
            a, x1 = x1, x2
            x2 = a + g * (b - a)
    lam = 0.5 * (a + b)
    return lam, -f(lam)


def dfig_parameters(row: dict, t: ParamSet, base_mva: float, freq_hz: float) -> np.ndarray:
    """Engine parameter vector of one farm from its [dfig] row and its [dfig_types] set."""
    dp = np.zeros(NDP)
    n = int(row["n_turbines"])
    s_farm = n * t["unit_mva"]
    dp[DP_SRATIO] = s_farm / base_mva
    lm, ls, lr = t["lm"], t["lls"] + t["lm"], t["llr"] + t["lm"]
    xp = ls - lm * lm / lr
    dp[DP_RS], dp[DP_XP], dp[DP_LS], dp[DP_LM], dp[DP_LR], dp[DP_RR] = t["rs"], xp, ls, lm, lr, t["rr"]
    dp[DP_WB] = 2 * math.pi * freq_hz
    dp[DP_WBSH] = dp[DP_WB] / t["shaft_pole_pairs"]
    y = 1.0 / complex(t["rs"], xp)
    dp[DP_YRE], dp[DP_YIM] = y.real, y.imag
    dp[DP_HT], dp[DP_HG], dp[DP_KSH], dp[DP_DSH] = t["ht_s"], t["hg_s"], t["ksh"], t["dsh"]
    c = tuple(t[f"cp_c{i}"] for i in range(1, 7))
    dp[DP_C1 : DP_C6 + 1] = c
    lam_opt, cp_max = cp_optimum(c)
    p_mech = t["unit_mw"] / t["unit_mva"]  # nominal mechanical power, pu of the unit rating
    vb = t["rated_wind_ms"]
    dp[DP_PAERO_K] = t["p_at_base_wind_pu"] * p_mech / (cp_max * vb**3)  # 1/2 rho A / S_unit, pu per (m/s)^3
    dp[DP_OMB_R] = lam_opt * vb / t["w_rated_pu"]  # Omega_base * R, m/s per pu speed
    dp[DP_VW] = float(row["wind_ms"])
    dp[DP_KOPT] = t["p_at_base_wind_pu"] * p_mech / t["w_rated_pu"] ** 3
    dp[DP_PMAX] = t["p_max_pu"]
    dp[DP_KP_PLL], dp[DP_KI_PLL] = t["pll_kp"], t["pll_ki"]
    dp[DP_KP_P], dp[DP_KI_P], dp[DP_KP_Q], dp[DP_KI_Q] = t["p_kp"], t["p_ki"], t["q_kp"], t["q_ki"]
    dp[DP_QREF] = float(row["qs0_pu"])
    dp[DP_DQREF] = 0.0
    dp[DP_KP_IR], dp[DP_KI_IR], dp[DP_IRMAX], dp[DP_VRMAX] = t["ir_kp"], t["ir_ki"], t["ir_max_pu"], t["vr_max_pu"]
    c_farm = n * t["c_dc_uf"] * 1e-6
    dp[DP_HDC] = 0.5 * c_farm * (t["vdc_kv"] * 1e3) ** 2 / (s_farm * 1e6)
    dp[DP_VDCREF] = 1.0
    dp[DP_KP_DC], dp[DP_KI_DC] = t["vdc_kp"], t["vdc_ki"]
    dp[DP_LG], dp[DP_RG], dp[DP_KP_IG], dp[DP_KI_IG] = t["lg_pu"], t["rg_pu"], t["ig_kp"], t["ig_ki"]
    dp[DP_IGMAX] = t["ig_max_pu"]
    dp[DP_WMAX] = t["w_max_pu"]
    dp[DP_KP_B], dp[DP_KI_B], dp[DP_TB] = t["pitch_kp"], t["pitch_ki"], t["pitch_t_s"]
    dp[DP_BRATE], dp[DP_BMAX] = t["pitch_rate_deg_s"], t["pitch_max_deg"]
    return dp


def mppt_speed_range(t: ParamSet) -> tuple[float, float]:
    """Wind speeds (m/s) whose MPPT steady state lies in the supported speed range [0.7, w_rated] pu."""
    vb, wr = t["rated_wind_ms"], t["w_rated_pu"]
    return 0.7 / wr * vb, vb


def _dfig_resid(z, idx, x, dp2, v):
    x[idx] = z
    dx = np.zeros(NS_DFIG)
    sig = np.empty(NDS)
    dfig_eval(x, 0, 0, dp2, v, dx, sig, 0.0)
    return dx[idx], sig


def dfig_steady_state(dp: np.ndarray, v: complex, where: str) -> tuple[np.ndarray, np.ndarray]:
    """Steady state (states, signals) of one farm at terminal voltage ``v`` (farm base), below rated wind.

    Analytic first guess (MPPT speed, stator current for P_e and Q_s0, rotor quantities from the flux equations),
    then Newton on every derivative with the terminal voltage held.
    """
    dp2 = dp.reshape(1, -1)
    c = tuple(dp[DP_C1 : DP_C6 + 1])
    lam_opt, _ = cp_optimum(c)
    wr = lam_opt * dp[DP_VW] / dp[DP_OMB_R]
    lm, ls, lr, rr = dp[DP_LM], dp[DP_LS], dp[DP_LR], dp[DP_RR]
    s = 1.0 - wr
    p_e = min(dp[DP_KOPT] * wr**3, dp[DP_PMAX])
    ps = p_e / (1.0 - s)
    i_s = np.conj(complex(ps, dp[DP_QREF]) / v)
    e = v + complex(dp[DP_RS], dp[DP_XP]) * i_s
    i_r = -1j * e / lm + lm / lr * i_s
    v_r = ((rr / lr) * (e + 1j * (ls - dp[DP_XP]) * i_s) + 1j * s * e) * lr / (1j * lm)
    th = np.angle(v)
    ejf = np.exp(1j * th) * -1j
    irf, vrf = i_r * np.conj(ejf), v_r * np.conj(ejf)
    sig_lr = lr - lm * lm / ls
    p_rot = (v_r * np.conj(i_r)).real
    igd = -p_rot / abs(v)
    t_em = (e * np.conj(i_s)).real
    x = np.zeros(NS_DFIG)
    x[D_ERE], x[D_EIM], x[D_WT], x[D_WG] = e.real, e.imag, wr, wr
    x[D_TW] = t_em / dp[DP_KSH]
    x[D_PLL], x[D_PLLI] = th, 0.0
    x[D_XP], x[D_XQ] = irf.imag, irf.real
    x[D_XIRD] = vrf.real + s * sig_lr * irf.imag
    x[D_XIRQ] = vrf.imag - s * (sig_lr * irf.real + lm / ls * abs(v))
    x[D_VDC], x[D_XVDC], x[D_IGD], x[D_IGQ] = 1.0, igd, igd, 0.0
    x[D_XIGD], x[D_XIGQ] = dp[DP_RG] * igd, 0.0
    x[D_BETA], x[D_XBETA] = 0.0, 0.0
    if abs(i_r) > dp[DP_IRMAX]:
        raise DeviceInitError(
            f"{where}: the operating point needs a rotor current of {abs(i_r):.3f} pu, above ir_max_pu = "
            f"{dp[DP_IRMAX]}: no steady state"
        )
    idx = np.array([i for i in range(NS_DFIG) if i not in (D_PLL, D_PLLI, D_BETA, D_XBETA)])
    z = x[idx].copy()
    for _ in range(40):
        r, sig = _dfig_resid(z, idx, x, dp2, v)
        if np.max(np.abs(r)) < 1e-11:
            break
        jac = np.empty((len(idx), len(idx)))
        for k in range(len(idx)):
            dz = np.zeros(len(idx))
            dz[k] = 1e-7 * max(1.0, abs(z[k]))
            jac[:, k] = (_dfig_resid(z + dz, idx, x, dp2, v)[0] - _dfig_resid(z - dz, idx, x, dp2, v)[0]) / (2 * dz[k])
        try:
            z = z - np.linalg.solve(jac, r)
        except np.linalg.LinAlgError:
            break
    r, sig = _dfig_resid(z, idx, x, dp2, v)
    if not np.all(np.isfinite(r)) or np.max(np.abs(r)) > 1e-9:
        raise DeviceInitError(f"{where}: no steady state found (residual {np.max(np.abs(r)):.3g})")
    x[idx] = z
    if x[D_WG] < 0.7 or x[D_WG] > dp[DP_WMAX]:
        raise DeviceInitError(f"{where}: steady rotor speed {x[D_WG]:.3f} pu is outside [0.7, {dp[DP_WMAX]}] pu")
    irmag = math.hypot(sig[DS_IRD], sig[DS_IRQ])
    if irmag > dp[DP_IRMAX]:
        raise DeviceInitError(f"{where}: steady rotor current {irmag:.3f} pu exceeds ir_max_pu {dp[DP_IRMAX]}")
    if abs(x[D_IGD]) > dp[DP_IGMAX]:
        raise DeviceInitError(f"{where}: steady GSC current {abs(x[D_IGD]):.3f} pu exceeds ig_max_pu")
    return x, sig


def check_buses(case) -> None:
    """A farm bus is a PQ bus: no [generator] (PV or slack) on it."""
    if not case.has("dfig"):
        return
    gen_buses = set(case["generator"]["bus"].tolist())
    for i, b in enumerate(case["dfig"]["bus"]):
        if int(b) in gen_buses:
            raise CaseError(f"case {case.name!r}: table [dfig] row {i}: bus {b} also has a [generator] (a farm bus "
                            "is not PV/slack)")  # fmt: skip


#: the family's declaration (:mod:`.family`)
def _assembly_buses(ctx) -> None:
    """``build_system``'s step (:attr:`.family.Family.buses`): the farms' ids, buses and parameters (from the
    device power flow, ``ctx.farms``, ``ctx.dfig_params``); their buses are active."""
    bus = np.array([ctx.bus_pos[int(r["bus"])] for r, _ in ctx.farms], np.int64)
    ctx.arrays.update(dfig_ids=[int(r["id"]) for r, _ in ctx.farms], dfig_bus=bus, dfig_params=ctx.dfig_params)
    ctx.need_buses(bus)


def _assembly_states(ctx) -> None:
    """The farms' active-bus positions and their initial states (the device power flow's, every slot used)."""
    ctx.arrays["dfig_a"] = ctx.active_index(ctx.arrays["dfig_bus"])
    for (r, _), x in zip(ctx.farms, ctx.x_farm, strict=True):
        ctx.add_states(x, [f"{n}_W{int(r['id'])}" for n in DFIG_STATE_NAMES], np.ones(len(x), bool))


FAMILY = Family(
    "dfig",
    NS_DFIG,
    tables={"dfig": TableSpec(TABLE_SCHEMA, {"bus": REF_BUS, "type": "dfig_types"})},
    param_sets={"dfig_types": TYPES_SCHEMA},
    check=check_buses,
    buses=_assembly_buses,
    states=_assembly_states,
    arrays=(
        ArraySpec("dfig_a", "i", "shared", 1, "each wind farm's active-bus position"),
        ArraySpec(
            "dfig_params",
            "f",
            "system",
            2,
            "wind farm (DFIG) parameters and set points (n_dfig, layout.NDP), farm base",
            columns=NDP,
        ),  # fmt: skip
    ),
    fields=(
        SystemField("dfig_ids", list, "the farms' case ids"),
        SystemField("dfig_bus", lambda: np.zeros(0, np.int64), "each farm's bus position"),
    ),
)
