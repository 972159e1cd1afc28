"""STATCOM, paper Sec. II-C and Fig. 5, as an RMS current-injection model. The family's module: its compiled
equations, its case table ([statcom], [statcom_types]), its parameter assembly and its steady state.

Per unit on the STATCOM rating (S_n, rated ac voltage), time in s. A PLL gives the terminal-voltage angle; in that
frame the converter injects I = (i_d - j i_q) e^{j theta}, so P = V i_d and Q = V i_q (i_q > 0: capacitive).

* ac-voltage regulator: PI on e = V_ref - V_m - X_droop i_q, V_ref = Vs0 + dVref, V_m a first-order measurement;
* dc-voltage regulator: PI on (V_dc - V_dc,ref) gives i_d,ref (charging the capacitor draws active power);
* PI anti-windup by back-calculation with a 20 ms tracking time constant (continuous, so the response
  converges with the step size);
* inner current regulator: first-order lag T_i on each axis (acceptable in RMS: far faster than the
  electromechanical dynamics);
* current limit at the converter rating, reactive priority with 10 % of the rating reserved for the active
  current that keeps the dc link charged: |i_q,ref| <= I_max sqrt(1 - 0.1^2), |i_d,ref| <= sqrt(I_max^2 - i_q,ref^2).
  (Without the reserve the active-current limit has an infinite slope where i_q reaches I_max; the response
  then depends on the step size instead of converging with it.)
* dc link: 2 H_dc V_dc dV_dc/dt = -(P + G_loss V_dc^2), with H_dc = C V_dc,n^2 / (2 S_n).

This follows the structure of the MATLAB/Simulink "Static Synchronous Compensator (Phasor Type)" block
(voltage regulator with droop, dc regulator, current regulator); gains are in the case file.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..jit import njit
from .converter_control import T_AW, DeviceInitError, srf_pll
from .family import REF_BUS, ArraySpec, Family, SystemField, TableSpec
from .layout import (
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
    STAT_STATE_NAMES,
)
from .schema import FLOAT, INT, REQUIRED, STR

if TYPE_CHECKING:
    from ..case import ParamSet

#: i_q limit as a fraction of the rating: sqrt(1 - 0.1^2), leaving 10 % of the rating for i_d
ID_RESERVE_Q = 0.99498743710662


@njit
def statcom_injection(x, o, j, sp):
    """Current injected into the network, system base."""
    th = x[o + SC_PLL]
    return complex(x[o + SC_ID], -x[o + SC_IQ]) * complex(math.cos(th), math.sin(th)) * sp[j, SP_SRATIO]


@njit
def statcom_eval(x, o, j, sp, v, dx, sig, dv_pod):
    """Derivatives into ``dx`` (if it has entries) and signals [P, Q, i_d, i_q, |V|, V_dc, V error] into ``sig``.

    ``dv_pod``: the POD devices' output onto this STATCOM's Delta V_ref, pu (see :mod:`.pod`), added to
    Vs0 + dVref; of the signals only the V error depends on it."""
    th = x[o + SC_PLL]
    ejt = complex(math.cos(th), math.sin(th))
    vm = abs(v)
    vp = v * ejt.conjugate()
    dw, dxi = srf_pll(vp.imag, vm, x[o + SC_PLLI], sp[j, SP_KP_PLL], sp[j, SP_KI_PLL])
    imax = sp[j, SP_IMAX]
    iqmax = imax * ID_RESERVE_Q
    i_d = x[o + SC_ID]
    i_q = x[o + SC_IQ]
    err_v = sp[j, SP_VREF0] + sp[j, SP_DVREF] + dv_pod - x[o + SC_VM] - sp[j, SP_DROOP] * i_q
    iq_u = sp[j, SP_KP_AC] * err_v + x[o + SC_XAC]
    iq_ref = min(max(iq_u, -iqmax), iqmax)
    vdc = x[o + SC_VDC]
    err_dc = vdc - sp[j, SP_VDCREF]
    id_lim = math.sqrt(max(imax * imax - iq_ref * iq_ref, 0.0))
    id_u = sp[j, SP_KP_DC] * err_dc + x[o + SC_XDC]
    id_ref = min(max(id_u, -id_lim), id_lim)
    # S = V conj(I) with I = (i_d - j i_q) e^{j theta}: S = vp (i_d + j i_q)
    p = vp.real * i_d - vp.imag * i_q
    q = vp.real * i_q + vp.imag * i_d
    if dx.shape[0] > 0:
        dx[o + SC_PLL] = sp[j, SP_WB] * dw
        dx[o + SC_PLLI] = dxi
        dx[o + SC_VM] = (vm - x[o + SC_VM]) / sp[j, SP_TM]
        # back-calculation anti-windup (Astrom & Hagglund): the integrator tracks the limited output
        dx[o + SC_XAC] = sp[j, SP_KI_AC] * err_v + (iq_ref - iq_u) / T_AW
        dx[o + SC_XDC] = sp[j, SP_KI_DC] * err_dc + (id_ref - id_u) / T_AW
        dx[o + SC_ID] = (id_ref - i_d) / sp[j, SP_TI]
        dx[o + SC_IQ] = (iq_ref - i_q) / sp[j, SP_TI]
        dx[o + SC_VDC] = -(p + sp[j, SP_GLOSS] * vdc * vdc) / (2.0 * sp[j, SP_HDC] * max(vdc, 0.1))
    sig[0] = p
    sig[1] = q
    sig[2] = i_d
    sig[3] = i_q
    sig[4] = vm
    sig[5] = vdc
    sig[6] = err_v


# -- the Python side: case table, parameters, initialisation --------------------------------------------------
#: the case file's [statcom] table: one row per STATCOM
TABLE_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "bus": (INT, REQUIRED, "any"),
    "type": (STR, REQUIRED, "any"),
    "s_mva": (FLOAT, REQUIRED, "pos"),
    "vdc_kv": (FLOAT, REQUIRED, "pos"),
    "c_uf": (FLOAT, REQUIRED, "pos"),
    "vs0_pu": (FLOAT, 1.0, "pos"),
}
#: the case file's [statcom_types.NAME] parameter sets
TYPES_SCHEMA: dict[str, str] = {
    "pll_kp": "pos", "pll_ki": "pos", "tm_s": "pos", "vac_kp": "nonneg", "vac_ki": "pos", "droop_pu": "nonneg",
    "vdc_kp": "nonneg", "vdc_ki": "pos", "ti_s": "pos", "imax_pu": "pos", "gloss_pu": "nonneg",
}  # fmt: skip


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
    """Steady state of one STATCOM injecting reactive power ``q_pu`` (own base) at terminal voltage ``v``. With
    ``check`` False (an iterate of the joint power flow, which may pass through currents the converged point does
    not need) neither its current limit nor the derivatives are checked."""
    vm = abs(v)
    iq = q_pu / vm
    if check and abs(iq) > sp[SP_IMAX] * ID_RESERVE_Q:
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
    statcom_eval(x, 0, 0, sp.reshape(1, -1), v, dx, sig, 0.0)
    if check and np.max(np.abs(dx)) > 1e-9:
        raise DeviceInitError(f"{where}: inconsistent steady state (max derivative {np.max(np.abs(dx)):.3g})")
    return x


#: the family's declaration (:mod:`.family`)
def _assembly_buses(ctx) -> None:
    """``build_system``'s step (:attr:`.family.Family.buses`): the STATCOMs' ids, buses and parameters (from the
    device power flow, ``ctx.stats``, ``ctx.statcom_params``); their buses are active."""
    bus = np.array([ctx.bus_pos[int(r["bus"])] for r, _ in ctx.stats], np.int64)
    ctx.arrays.update(statcom_ids=[int(r["id"]) for r, _ in ctx.stats], stat_bus=bus,
                      statcom_params=ctx.statcom_params)  # fmt: skip
    ctx.need_buses(bus)


def _assembly_states(ctx) -> None:
    """The STATCOMs' active-bus positions and their initial states (the device power flow's, every slot used)."""
    ctx.arrays["stat_a"] = ctx.active_index(ctx.arrays["stat_bus"])
    for (r, _), x in zip(ctx.stats, ctx.x_stat, strict=True):
        ctx.add_states(x, [f"{n}_S{int(r['id'])}" for n in STAT_STATE_NAMES], np.ones(len(x), bool))


FAMILY = Family(
    "statcom",
    NS_STAT,
    tables={"statcom": TableSpec(TABLE_SCHEMA, {"bus": REF_BUS, "type": "statcom_types"})},
    param_sets={"statcom_types": TYPES_SCHEMA},
    buses=_assembly_buses,
    states=_assembly_states,
    arrays=(
        ArraySpec("stat_a", "i", "shared", 1, "each STATCOM's active-bus position"),
        ArraySpec(
            "statcom_params",
            "f",
            "system",
            2,
            "STATCOM parameters and set points (n_statcom, layout.NSP), own base",
            columns=NSP,
        ),  # fmt: skip
    ),
    fields=(
        SystemField("statcom_ids", list, "the STATCOMs' case ids"),
        SystemField("stat_bus", lambda: np.zeros(0, np.int64), "each STATCOM's bus position"),
    ),
)
