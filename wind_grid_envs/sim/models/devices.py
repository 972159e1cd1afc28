"""Converter devices on the Python side: parameter assembly and steady-state initialisation of DFIG farms and
STATCOMs (the compiled equations are in :mod:`dfig` and :mod:`statcom`).

Wind-turbine normalisation (MATLAB/Simulink wind-turbine block, see the case files): the power at the base wind
speed v_base with the rotor at w_rated is k_p of the nominal mechanical power, at lambda_nom = lambda_opt of the
Heier curve. Written out physically, 1/2 rho A = k_p P_mech / (C_p,max v_base^3) and the tip-speed ratio is
lambda = (w_t / w_rated) lambda_opt v_base / v.
"""

from __future__ import annotations

import math

import numpy as np

from ..case import Case, CaseError, ParamSet
from . import dfig as dfig_model
from . import statcom as statcom_model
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
    DP_BMAX,
    DP_BRATE,
    DP_C1,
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
    NS_STAT,
    NSP,
    NSS,
    SC_ID,
    SC_IQ,
    SC_PLL,
    SC_PLLI,
    SC_VDC,
    SC_VM,
    SC_XAC,
    SC_XDC,
    SP_DROOP,
    SP_DVREF,
    SP_GLOSS,
    SP_HDC,
    SP_IMAX,
    SP_KI_AC,
    SP_KI_DC,
    SP_KI_PLL,
    SP_KP_AC,
    SP_KP_DC,
    SP_KP_PLL,
    SP_SRATIO,
    SP_TI,
    SP_TM,
    SP_VDCREF,
    SP_VREF0,
    SP_WB,
)  # fmt: skip


class DeviceInitError(RuntimeError):
    """A wind farm or STATCOM has no steady state at the requested operating point; the message names it."""


def cp_optimum(c: tuple[float, ...]) -> tuple[float, float]:
    """(lambda_opt, C_p,max) of the Heier curve at zero pitch (golden-section search on lambda in [2, 16])."""
    f = lambda lam: -dfig_model.cp_heier(lam, 0.0, *c)  # noqa: E731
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
    dfig_model.dfig_eval(x, 0, 0, dp2, v, dx, sig, 0.0)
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


def statcom_parameters(row: dict, t: ParamSet, base_mva: float, freq_hz: float) -> np.ndarray:
    """Engine parameter vector of one STATCOM from its [statcom] row (Table III data) and its type."""
    sp = np.zeros(NSP)
    s = float(row["s_mva"])
    sp[SP_SRATIO] = s / base_mva
    sp[SP_WB] = 2 * math.pi * freq_hz
    sp[SP_KP_PLL], sp[SP_KI_PLL], sp[SP_TM] = t["pll_kp"], t["pll_ki"], t["tm_s"]
    sp[SP_KP_AC], sp[SP_KI_AC], sp[SP_DROOP] = t["vac_kp"], t["vac_ki"], t["droop_pu"]
    sp[SP_VREF0], sp[SP_DVREF] = float(row["vs0_pu"]), 0.0
    sp[SP_KP_DC], sp[SP_KI_DC], sp[SP_TI], sp[SP_IMAX] = t["vdc_kp"], t["vdc_ki"], t["ti_s"], t["imax_pu"]
    sp[SP_HDC] = 0.5 * float(row["c_uf"]) * 1e-6 * (float(row["vdc_kv"]) * 1e3) ** 2 / (s * 1e6)
    sp[SP_VDCREF], sp[SP_GLOSS] = 1.0, t["gloss_pu"]
    return sp


def statcom_steady_state(sp: np.ndarray, v: complex, q_pu: float, where: str, check: bool = True) -> np.ndarray:
    """Steady state of one STATCOM injecting reactive power ``q_pu`` (own base) at terminal voltage ``v``."""
    vm = abs(v)
    iq = q_pu / vm
    from .statcom import ID_RESERVE_Q

    if abs(iq) > sp[SP_IMAX] * ID_RESERVE_Q:
        raise DeviceInitError(
            f"{where}: steady reactive current {iq:.3f} pu exceeds the regulator's limit "
            f"{sp[SP_IMAX] * ID_RESERVE_Q:.3f} pu (imax_pu with the 10 % active reserve)"
        )
    i_d = -sp[SP_GLOSS] / vm  # dc losses drawn from the grid
    x = np.zeros(NS_STAT)
    x[SC_PLL], x[SC_PLLI], x[SC_VM] = np.angle(v), 0.0, vm
    x[SC_XAC], x[SC_XDC], x[SC_ID], x[SC_IQ], x[SC_VDC] = iq, i_d, i_d, iq, 1.0
    dx = np.zeros(NS_STAT)
    sig = np.empty(NSS)
    statcom_model.statcom_eval(x, 0, 0, sp.reshape(1, -1), v, dx, sig, 0.0)
    if check and np.max(np.abs(dx)) > 1e-9:
        raise DeviceInitError(f"{where}: inconsistent steady state (max derivative {np.max(np.abs(dx)):.3g})")
    return x


def device_tables(case: Case):
    """Rows and parameter vectors of the case's farms and STATCOMs (empty arrays if none)."""
    farms, stats = [], []
    if case.has("dfig"):
        tb = case["dfig"]
        for i in range(len(tb)):
            row = tb.row(i)
            t = case.param_sets["dfig_types"][row["type"]]
            lo, hi = mppt_speed_range(t)
            if not lo <= row["wind_ms"] <= hi:
                raise CaseError(
                    f"case {case.name!r}: [dfig] row {i} wind_ms = {row['wind_ms']} m/s is outside the supported "
                    f"below-rated range [{lo:.2f}, {hi:.2f}] m/s"
                )
            vbus = float(case["bus"]["vn_kv"][case["bus"].index_of(int(row["bus"]))])
            if abs(vbus - t["vn_kv"]) > 1e-9 * t["vn_kv"]:
                raise CaseError(
                    f"case {case.name!r}: [dfig] row {i}: bus {int(row['bus'])} is at {vbus} kV but the turbine type "
                    f"{row['type']!r} has vn_kv = {t['vn_kv']} (connect the farm behind its collector transformer)"
                )
            farms.append((row, dfig_parameters(row, t, case.base_mva, case.freq_hz)))
    if case.has("statcom"):
        tb = case["statcom"]
        for i in range(len(tb)):
            row = tb.row(i)
            t = case.param_sets["statcom_types"][row["type"]]
            stats.append((row, statcom_parameters(row, t, case.base_mva, case.freq_hz)))
    dp = np.array([f[1] for f in farms], float).reshape(len(farms), NDP)
    sp = np.array([s[1] for s in stats], float).reshape(len(stats), NSP)
    return farms, stats, dp, sp


__all__ = [
    "DeviceInitError", "cp_optimum", "device_tables", "dfig_parameters", "dfig_steady_state", "statcom_parameters",
    "statcom_steady_state", "DP_DQREF", "SP_DVREF", "DS_IRD", "DS_IRQ",
]  # fmt: skip
