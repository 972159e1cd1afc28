"""STATCOM (compiled), paper Sec. II-C and Fig. 5, as an RMS current-injection model.

Per unit on the STATCOM rating (S_n, rated ac voltage), time in s. A PLL gives the terminal-voltage angle; in that
frame the converter injects I = (i_d - j i_q) e^{j theta}, so P = V i_d and Q = V i_q (i_q > 0: capacitive).

* ac-voltage regulator: PI on e = V_ref - V_m - X_droop i_q, V_ref = Vs0 + dVref, V_m a first-order measurement;
* dc-voltage regulator: PI on (V_dc - V_dc,ref) gives i_d,ref (charging the capacitor draws active power);
* PI anti-windup by back-calculation with a 20 ms tracking time constant (continuous, so the response
  converges with the step size);
* inner current regulator: first-order lag T_i (acceptable in RMS, DESIGN.md section 3) on each axis;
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

from ..jit import njit
from .converters import T_AW, srf_pll
from .layout import (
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
)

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
