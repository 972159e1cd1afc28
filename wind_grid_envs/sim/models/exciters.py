"""The exciter family: EXDC2, IEEEX1, ESDC2A, Kundur's thyristor exciter ST_TGR, SEXS, EXST1 and ESST3A (case
tables ``[exdc2]``, ``[ieeex1]``, ``[esdc2a]``, ``[st_tgr]``, ``[sexs]``, ``[exst1]``, ``[esst3a]``; one device
per machine that has one, at most one per machine).

* EXDC2 (IEEE Std 421.5-1992 DC2A as PSS/E and ANDES implement it, the field voltage multiplied by speed):
  sensing lag 1/(1 + s TR), lead-lag (1 + s TC)/(1 + s TB), regulator KA/(1 + s TA) with the anti-windup limits
  VRMIN <= VR <= VRMAX, exciter 1/(KE + SE + s TE) with the quadratic saturation SE(vp) through (E1, SE1),
  (E2, SE2), and the rate feedback s KF1/(1 + s TF1).
* IEEEX1 (IEEE Std 421.5-1992 DC1A, the PSS/E IEEEX1 form; ANDES 2.0 ``IEEEX1``): EXDC2's blocks with the field
  voltage vp (no speed factor) and the regulator limits VRMIN <= VR <= VRMAX. (ANDES 2.0 declares VRMAX Vt and
  VRMIN Vt, but its anti-windup lag keeps the limits it was built with: on the 39-bus fault its VR reaches
  5.0 = VRMAX of G6 at Vt = 0.59. The plain limits are DC1A's and what ANDES computes.) A zero TR drops the
  sensing lag (LS_y = Vt) and a zero TB the lead-lag (its output is its input), as ANDES reads zero time
  constants.
* ESDC2A (IEEE Std 421.5-2005 DC2A; ANDES 2.0 ``ESDC2A``): IEEEX1's blocks with the regulator limits scaled by
  the terminal voltage, VRMIN Vt <= VR <= VRMAX Vt (VRMAX = 0 reads as unlimited, 999, as ANDES), and no speed
  factor. As ANDES 2.0 computes it, the regulator's input takes the terminal voltage itself: the transducer
  1/(1 + s TR) is a state of the model but feeds nothing. On kundur_esdc2a's bus-8 fault (TR = 0.01 s) the
  speeds differ from ANDES's by 2.6e-5 pu with its reading and by 8.2e-5 pu with the transducer in the loop
  (IEEE's DC2A); the validation is against ANDES, so its reading is kept.
* ST_TGR: Kundur (1994) Example 12.6 / Fig. 12.13:
  Efd = KA * (1 + s TA)/(1 + s TB) * (Vref - Vt/(1 + s TR) + Vs), clamped to [EFD_MIN, EFD_MAX].
* SEXS (the PSS/E simplified excitation system without its PI option; ANDES 2.0 ``SEXS``): no transducer,
  Efd = K/(1 + s TE) * (1 + s TA)/(1 + s TB) * (Vref - Vt + Vs), TA = TA/TB * TB, the lag's output held in
  [EMIN, EMAX] by a non-windup limit (IEEE Std 421.5-2016 Annex E.5). TB = 0 drops the lead-lag.
* EXST1 (IEEE Std 421.5-1992 ST1A in the PSS/E EXST1 layout; ANDES 2.0 ``EXST1``): transducer 1/(1 + s TR), the
  error Vref - Vm - Vf + Vs clipped to [VIMIN, VIMAX], lead-lag (1 + s TC)/(1 + s TB), regulator KA/(1 + s TA),
  rate feedback s KF/(1 + s TF) from the regulator output, Efd = the regulator output. The output limits
  Vt VRMAX - KC Ifd and Vt VRMIN - KC Ifd are not applied: they need the machine's field current, which the
  exciter pass does not have, and ANDES 2.0 compares its washout output with them, so they never act there
  either (its reference runs stay far inside them). KC, VRMAX and VRMIN are read and kept in the case.
* ESST3A (IEEE Std 421.5-2005 ST3A; ANDES 2.0 ``ESST3A``): transducer 1/(1 + s TR); the error Vref - Vm + Vs
  clipped to [VIMIN, VIMAX]; lead-lag (1 + s TC)/(1 + s TB); regulator VR = KA/(1 + s TA) with the non-windup
  limits [VRMIN, VRMAX] (TA = 0: VR = clip(KA VA), algebraic); the inner field-voltage loop
  VM = KM/(1 + s TM) (VR - VG), non-windup [VMMIN, VMMAX], VG = min(KG Efd, VGMAX); the power source
  VE = |KP e^(j THETAP) Vt + j (KI + KP e^(j THETAP) XL) It| (THETAP in degrees, the terminal current It on the
  system base, as ANDES reads them), IN = KC Ifd / VE with Ifd the machine's XadIfd, the rectifier's FEX(IN)
  (IEEE 421.5 Annex D), VB = min(VE FEX, VBMAX); Efd = VB VM. Where the inner loop is far faster than any step
  (its closed-loop time constant TM / (1 + KM KG VB) below :data:`ESST3A_ALGEBRAIC_S` at the operating point:
  Kundur's data, KM = 500, TM = 0.1 s, put it at 46 us, an eigenvalue of -2.2e4 1/s that explicit RK4 cannot
  step at 2 ms) VM is taken at its quasi-steady state, VM = clip(KM (VR - VG)) with VG = KG VB VM solved in
  closed form, and its slot is masked; ANDES's implicit trapezoid keeps it a state (and rings at that pole for
  ~0.15 s after each event).

Inputs: the machine's terminal voltage magnitude, its speed (EXDC2) and its PSS output Vs; output: the field
voltage of its machine (:func:`field_voltage`, read by the machine pass of :func:`..engine.kernel.derivs`).
Parameters sit in the machine-indexed rows ``exciter_params`` (NEP columns of :mod:`.layout`, time constants as their
reciprocals after :func:`.synchronous.derive_parameters`), the model code in ``etype``; the device's states at
its first state (``NS_EXC`` slots, :data:`.layout.EX_VP` ...; ST_TGR uses two, the rest stay zero and masked).
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from .blocks import anti_windup, quad_saturation, reciprocal
from .family import REF_MACHINE, ArraySpec, Family, MachineControl, TableSpec
from .layout import MC_EXC, MP_VF0, S_OMEGA
from .machines import genrou_eval
from .schema import FLOAT, INT, REQUIRED, InitError

# -- model codes, state slots and parameter columns -------------------------------------------------------------
#: model codes (``System.etype``; 0: the machine has no exciter, its field voltage is the constant vf0)
ET_NONE, ET_EXDC2, ET_ST_TGR, ET_IEEEX1, ET_SEXS, ET_ESDC2A, ET_EXST1, ET_ESST3A = 0, 1, 2, 3, 4, 5, 6, 7
#: state slots from the device's first state: EXDC2, IEEEX1 and ESDC2A use all five (vp, LS_y, LL_x, LA_y, W_x; LS_y
#: unused with TR = 0, LL_x with TB = 0); ST_TGR uses (vm, LL_x)
EX_VP, EX_LS, EX_LL, EX_LA, EX_W = 0, 1, 2, 3, 4
EX_VM, EX_TGR = 0, 1
#: SEXS: the lead-lag's low-pass state, the field voltage (the lag's output)
EX_SX_LL, EX_SX_EFD = 0, 1
#: EXST1: the transducer, the lead-lag's low-pass state, the regulator (= Efd), the rate feedback's low-pass state
EX_S1_LG, EX_S1_LL, EX_S1_LR, EX_S1_WF = 0, 1, 2, 3
#: ESST3A: the transducer, the lead-lag's low-pass state, the regulator VR, the inner loop VM
EX_S3_LG, EX_S3_LL, EX_S3_VR, EX_S3_VM = 0, 1, 2, 3
#: an ESST3A inner loop whose closed-loop time constant at the operating point is below this is algebraic, s
ESST3A_ALGEBRAIC_S = 1e-3
NS_EXC = 5
#: parameter columns (machine-indexed rows ``System.exciter_params``)
(
    EP_TR,
    EP_TA,
    EP_TC,
    EP_TB,
    EP_TE,
    EP_TF1,
    EP_KF1,
    EP_KA,
    EP_KE,
    EP_VRMAX,
    EP_VRMIN,
    EP_SATA,
    EP_SATB,
    EP_VREF,
) = range(14)
#: SEXS: TA, TB, TE, K in KA, EMAX and EMIN in VRMAX and VRMIN
#: derived: 1/TR, 1/TA, 1/TB, 1/TE, 1/TF1, TC/TB (EXDC2, IEEEX1) or TA/TB (ST_TGR, SEXS), KF1/TF1
EP_ITR, EP_ITA, EP_ITB, EP_ITE, EP_ITF1, EP_LLR, EP_KF1TF1 = range(14, 21)
#: EXST1's input limits and rectifier loading factor (its KF, TF in KF1, TF1)
EP_VIMAX, EP_VIMIN, EP_KC = range(21, 24)
#: ESST3A's further columns (TR, TC, TB, KA, TA, VRMAX, VRMIN, VIMAX, VIMIN, KC as above; THETAP in degrees), then
#: derived: 1/TM, the inner loop algebraic (1.0) or a state (0.0), KP cos(THETAP), KP sin(THETAP)
EP_KM, EP_KG, EP_KP, EP_KI, EP_VBMAX, EP_XL, EP_VGMAX, EP_THETAP, EP_TM, EP_VMMAX, EP_VMMIN = range(24, 35)
EP_ITM, EP_VM_ALG, EP_KPC_RE, EP_KPC_IM = range(35, 39)
NEP = 39

# -- case tables ---------------------------------------------------------------------------------------------------
#: [exdc2] (PSS/E EXDC2; time constants in s, gains and limits in pu of the machine's field base)
EXDC2_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "TR": (FLOAT, REQUIRED, "pos"),
    "TA": (FLOAT, REQUIRED, "pos"),
    "TC": (FLOAT, REQUIRED, "nonneg"),
    "TB": (FLOAT, REQUIRED, "pos"),
    "TE": (FLOAT, REQUIRED, "pos"),
    "TF1": (FLOAT, REQUIRED, "pos"),
    "KF1": (FLOAT, REQUIRED, "nonneg"),
    "KA": (FLOAT, REQUIRED, "pos"),
    "KE": (FLOAT, REQUIRED, "any"),
    "VRMAX": (FLOAT, REQUIRED, "any"),
    "VRMIN": (FLOAT, REQUIRED, "any"),
    "E1": (FLOAT, 0.0, "nonneg"),
    "SE1": (FLOAT, 0.0, "nonneg"),
    "E2": (FLOAT, 1.0, "nonneg"),
    "SE2": (FLOAT, 1.0, "nonneg"),
}
#: [ieeex1] (IEEE 421.5 DC1A as PSS/E and ANDES 2.0): EXDC2's columns; TR = 0 and TB = 0 drop their blocks
IEEEX1_SCHEMA = EXDC2_SCHEMA | {"TR": (FLOAT, REQUIRED, "nonneg"), "TB": (FLOAT, REQUIRED, "nonneg"),
                                "TC": (FLOAT, 0.0, "nonneg")}  # fmt: skip
#: [st_tgr] (Kundur Example 12.6: gain, transient gain reduction TA/TB, transducer TR; field limits in pu)
ST_TGR_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "KA": (FLOAT, REQUIRED, "pos"),
    "TR": (FLOAT, REQUIRED, "pos"),
    "TA": (FLOAT, REQUIRED, "nonneg"),
    "TB": (FLOAT, REQUIRED, "pos"),
    "EFD_MAX": (FLOAT, REQUIRED, "any"),
    "EFD_MIN": (FLOAT, REQUIRED, "any"),
}
#: [sexs] (PSS/E SEXS; TA/TB and K in pu, time constants in s, EMIN and EMAX in pu of the machine's field)
SEXS_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "TATB": (FLOAT, REQUIRED, "nonneg"),
    "TB": (FLOAT, REQUIRED, "nonneg"),
    "K": (FLOAT, REQUIRED, "pos"),
    "TE": (FLOAT, REQUIRED, "pos"),
    "EMIN": (FLOAT, REQUIRED, "any"),
    "EMAX": (FLOAT, REQUIRED, "any"),
}
#: [esdc2a] (ANDES 2.0 ESDC2A / IEEE DC2A: EXDC2's columns with PSS/E names KF, TF1; VRMAX, VRMIN multiply Vt)
ESDC2A_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "TR": (FLOAT, REQUIRED, "nonneg"),
    "KA": (FLOAT, REQUIRED, "pos"),
    "TA": (FLOAT, REQUIRED, "pos"),
    "TB": (FLOAT, REQUIRED, "nonneg"),
    "TC": (FLOAT, REQUIRED, "nonneg"),
    "VRMAX": (FLOAT, REQUIRED, "any"),
    "VRMIN": (FLOAT, REQUIRED, "any"),
    "KE": (FLOAT, REQUIRED, "any"),
    "TE": (FLOAT, REQUIRED, "pos"),
    "KF": (FLOAT, REQUIRED, "nonneg"),
    "TF1": (FLOAT, REQUIRED, "pos"),
    "E1": (FLOAT, 0.0, "nonneg"),
    "SE1": (FLOAT, 0.0, "nonneg"),
    "E2": (FLOAT, 0.0, "nonneg"),
    "SE2": (FLOAT, 0.0, "nonneg"),
}
#: [exst1] (PSS/E EXST1 / ANDES 2.0 EXST1; time constants in s, gains and limits in pu of the machine's field)
EXST1_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "TR": (FLOAT, REQUIRED, "nonneg"),
    "VIMAX": (FLOAT, REQUIRED, "any"),
    "VIMIN": (FLOAT, REQUIRED, "any"),
    "TC": (FLOAT, REQUIRED, "nonneg"),
    "TB": (FLOAT, REQUIRED, "nonneg"),
    "KA": (FLOAT, REQUIRED, "pos"),
    "TA": (FLOAT, REQUIRED, "pos"),
    "VRMAX": (FLOAT, REQUIRED, "any"),
    "VRMIN": (FLOAT, REQUIRED, "any"),
    "KC": (FLOAT, REQUIRED, "nonneg"),
    "KF": (FLOAT, REQUIRED, "nonneg"),
    "TF": (FLOAT, REQUIRED, "pos"),
}
#: [esst3a] (ANDES 2.0 ESST3A / IEEE ST3A; time constants in s, gains and limits in pu of the machine's field,
#: THETAP in degrees)
ESST3A_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "TR": (FLOAT, REQUIRED, "nonneg"),
    "VIMAX": (FLOAT, REQUIRED, "any"),
    "VIMIN": (FLOAT, REQUIRED, "any"),
    "KM": (FLOAT, REQUIRED, "pos"),
    "TC": (FLOAT, REQUIRED, "nonneg"),
    "TB": (FLOAT, REQUIRED, "nonneg"),
    "KA": (FLOAT, REQUIRED, "pos"),
    "TA": (FLOAT, REQUIRED, "nonneg"),
    "VRMAX": (FLOAT, REQUIRED, "any"),
    "VRMIN": (FLOAT, REQUIRED, "any"),
    "KG": (FLOAT, REQUIRED, "nonneg"),
    "KP": (FLOAT, REQUIRED, "pos"),
    "KI": (FLOAT, REQUIRED, "any"),
    "VBMAX": (FLOAT, REQUIRED, "pos"),
    "KC": (FLOAT, REQUIRED, "nonneg"),
    "XL": (FLOAT, REQUIRED, "any"),
    "VGMAX": (FLOAT, REQUIRED, "any"),
    "THETAP": (FLOAT, REQUIRED, "any"),
    "TM": (FLOAT, REQUIRED, "pos"),
    "VMMAX": (FLOAT, REQUIRED, "any"),
    "VMMIN": (FLOAT, REQUIRED, "any"),
}


# -- compiled equations --------------------------------------------------------------------------------------------
@njit
def rectifier_fex(i_n):
    """The rectifier regulation FEX of the normalised load current IN (IEEE Std 421.5 Annex D)."""
    if i_n <= 0.0:
        return 1.0
    if i_n <= 0.433:
        return 1.0 - 0.577 * i_n
    if i_n <= 0.75:
        return math.sqrt(0.75 - i_n * i_n)
    if i_n <= 1.0:
        return 1.732 * (1.0 - i_n)
    return 0.0


@njit
def _esst3a_vb(x, om, k, mtype, mp, ep, vt, sd, cd, buf):
    """ESST3A's power-source voltage VB = min(VE FEX(KC XadIfd / VE), VBMAX) of machine ``k`` at terminal voltage
    ``vt`` (network frame), from the machine's stator algebra (``buf``: scratch for :func:`.machines.genrou_eval`,
    its field voltage not used)."""
    genrou_eval(x, om, k, mtype, mp, vt, 0.0, sd, cd, buf)
    vdq = vt * complex(sd, cd)
    kpc = complex(ep[k, EP_KPC_RE], ep[k, EP_KPC_IM])
    ve = abs(kpc * vdq + 1j * (ep[k, EP_KI] + kpc * ep[k, EP_XL]) * complex(buf[0], buf[1]))
    i_n = ep[k, EP_KC] * buf[9] / ve if ve > 0.0 else 2.0
    return min(ve * rectifier_fex(i_n), ep[k, EP_VBMAX])


@njit
def _esst3a_vm(vr, vb, k, ep):
    """ESST3A's inner loop at its quasi-steady state: VM = KM (VR - VG), VG = min(KG VB VM, VGMAX), clipped to
    [VMMIN, VMMAX]."""
    vm = ep[k, EP_KM] * vr / (1.0 + ep[k, EP_KM] * ep[k, EP_KG] * vb)
    if ep[k, EP_KG] * vb * vm > ep[k, EP_VGMAX]:
        vm = ep[k, EP_KM] * (vr - ep[k, EP_VGMAX])
    return min(max(vm, ep[k, EP_VMMIN]), ep[k, EP_VMMAX])


@njit
def _esst3a_va(x, oe, k, ep, vmag, vs):
    """ESST3A's lead-lag output VA and its input (the clipped error) at terminal voltage magnitude ``vmag``."""
    lg = x[oe + EX_S3_LG] if ep[k, EP_ITR] != 0.0 else vmag  # TR = 0: no transducer
    vil = min(max(ep[k, EP_VREF] - lg + vs, ep[k, EP_VIMIN]), ep[k, EP_VIMAX])
    ll_x = x[oe + EX_S3_LL]
    va = ep[k, EP_LLR] * (vil - ll_x) + ll_x if ep[k, EP_ITB] != 0.0 else vil  # TB = 0: no lead-lag
    return va, vil


@njit
def _esst3a_vr(x, oe, k, ep, va):
    """ESST3A's regulator output: its state, or clip(KA VA) when TA = 0."""
    if ep[k, EP_ITA] != 0.0:
        return x[oe + EX_S3_VR]
    return min(max(ep[k, EP_KA] * va, ep[k, EP_VRMIN]), ep[k, EP_VRMAX])


@njit
def field_voltage(x, om, oe, k, mp, etype, ep, vs, vt, mtype, sd, cd, buf):
    """Field voltage vf of machine ``k`` (its states at ``om``, its exciter's at ``oe``; ``vt`` its terminal
    voltage, network frame, ``sd``, ``cd`` the sine and cosine of its rotor angle, ``buf`` scratch of 10):
    EXDC2 omega * vp, IEEEX1 and ESDC2A vp, ST_TGR clamp(KA * lead-lag output), SEXS and EXST1 their lag's output,
    ESST3A VB VM; without an exciter the constant vf0."""
    if etype == ET_EXDC2:
        return x[om + S_OMEGA] * x[oe + EX_VP]
    if etype == ET_IEEEX1 or etype == ET_ESDC2A:
        return x[oe + EX_VP]
    if etype == ET_EXST1:
        return x[oe + EX_S1_LR]
    if etype == ET_ST_TGR:
        vin = ep[k, EP_VREF] - x[oe + EX_VM] + vs
        y = ep[k, EP_LLR] * (vin - x[oe + EX_TGR]) + x[oe + EX_TGR]
        return min(max(ep[k, EP_KA] * y, ep[k, EP_VRMIN]), ep[k, EP_VRMAX])
    if etype == ET_SEXS:
        return x[oe + EX_SX_EFD]
    if etype == ET_ESST3A:
        vb = _esst3a_vb(x, om, k, mtype, mp, ep, vt, sd, cd, buf)
        if ep[k, EP_VM_ALG] == 0.0:
            return vb * x[oe + EX_S3_VM]
        va, _ = _esst3a_va(x, oe, k, ep, abs(vt), vs)
        return vb * _esst3a_vm(_esst3a_vr(x, oe, k, ep, va), vb, k, ep)
    return mp[k, MP_VF0]


@njit
def exciter_eval(x, oe, om, k, dx, vt, etype, ep, vs, mtype, mp, sd, cd, buf):
    """Derivatives of machine ``k``'s exciter (states at ``oe``, its machine's at ``om``) at terminal voltage
    ``vt`` (network frame) and PSS output ``vs`` (``sd``, ``cd``: the rotor angle's sine and cosine; ``buf``:
    scratch of 10)."""
    vmag = abs(vt)
    if etype == ET_EXDC2 or etype == ET_IEEEX1 or etype == ET_ESDC2A:
        vp = x[oe + EX_VP]
        ls = x[oe + EX_LS] if ep[k, EP_ITR] != 0.0 else vmag  # TR = 0: no sensing lag
        w_y = ep[k, EP_KF1TF1] * (vp - x[oe + EX_W])
        vsense = vmag if etype == ET_ESDC2A else ls  # ESDC2A: the terminal voltage itself (module docstring)
        vi = ep[k, EP_VREF] - vsense - w_y + vs
        lo, hi = ep[k, EP_VRMIN], ep[k, EP_VRMAX]
        if etype == ET_ESDC2A:
            lo, hi = lo * vmag, hi * vmag
        ll_x = x[oe + EX_LL]
        ll_y = ep[k, EP_LLR] * (vi - ll_x) + ll_x if ep[k, EP_ITB] != 0.0 else vi  # TB = 0: no lead-lag
        la = x[oe + EX_LA]
        se = 0.0
        if vp > ep[k, EP_SATA] and ep[k, EP_SATB] != 0.0:
            se = ep[k, EP_SATB] * (vp - ep[k, EP_SATA]) ** 2 / vp
        dx[oe + EX_LS] = (vmag - ls) * ep[k, EP_ITR]
        dx[oe + EX_W] = (vp - x[oe + EX_W]) * ep[k, EP_ITF1]
        dx[oe + EX_LL] = (vi - ll_x) * ep[k, EP_ITB]
        dx[oe + EX_LA] = anti_windup(la, (ep[k, EP_KA] * ll_y - la) * ep[k, EP_ITA], lo, hi)
        dx[oe + EX_VP] = (la - ep[k, EP_KE] * vp - se * vp) * ep[k, EP_ITE]
    elif etype == ET_ST_TGR:
        vm = x[oe + EX_VM]
        vin = ep[k, EP_VREF] - vm + vs
        dx[oe + EX_VM] = (vmag - vm) * ep[k, EP_ITR]
        dx[oe + EX_TGR] = (vin - x[oe + EX_TGR]) * ep[k, EP_ITB]
        for s in range(EX_TGR + 1, NS_EXC):
            dx[oe + s] = 0.0
    elif etype == ET_SEXS:
        vi = ep[k, EP_VREF] - vmag + vs
        ll_x = x[oe + EX_SX_LL]
        ll_y = ep[k, EP_LLR] * (vi - ll_x) + ll_x if ep[k, EP_ITB] != 0.0 else vi  # TB = 0: no lead-lag
        efd = x[oe + EX_SX_EFD]
        dx[oe + EX_SX_LL] = (vi - ll_x) * ep[k, EP_ITB]
        dx[oe + EX_SX_EFD] = anti_windup(efd, (ep[k, EP_KA] * ll_y - efd) * ep[k, EP_ITE], ep[k, EP_VRMIN],
                                         ep[k, EP_VRMAX])  # fmt: skip
        for s in range(EX_SX_EFD + 1, NS_EXC):
            dx[oe + s] = 0.0
    elif etype == ET_EXST1:
        lg = x[oe + EX_S1_LG] if ep[k, EP_ITR] != 0.0 else vmag  # TR = 0: no transducer
        lr = x[oe + EX_S1_LR]
        wf_y = ep[k, EP_KF1TF1] * (lr - x[oe + EX_S1_WF])
        vl = min(max(ep[k, EP_VREF] - lg - wf_y + vs, ep[k, EP_VIMIN]), ep[k, EP_VIMAX])
        ll_x = x[oe + EX_S1_LL]
        ll_y = ep[k, EP_LLR] * (vl - ll_x) + ll_x if ep[k, EP_ITB] != 0.0 else vl  # TB = 0: no lead-lag
        dx[oe + EX_S1_LG] = (vmag - lg) * ep[k, EP_ITR]
        dx[oe + EX_S1_LL] = (vl - ll_x) * ep[k, EP_ITB]
        dx[oe + EX_S1_LR] = (ep[k, EP_KA] * ll_y - lr) * ep[k, EP_ITA]
        dx[oe + EX_S1_WF] = (lr - x[oe + EX_S1_WF]) * ep[k, EP_ITF1]
        for s in range(EX_S1_WF + 1, NS_EXC):
            dx[oe + s] = 0.0
    elif etype == ET_ESST3A:
        va, vil = _esst3a_va(x, oe, k, ep, vmag, vs)
        dx[oe + EX_S3_LG] = (vmag - x[oe + EX_S3_LG]) * ep[k, EP_ITR]
        dx[oe + EX_S3_LL] = (vil - x[oe + EX_S3_LL]) * ep[k, EP_ITB]
        vr = x[oe + EX_S3_VR]
        dx[oe + EX_S3_VR] = anti_windup(vr, (ep[k, EP_KA] * va - vr) * ep[k, EP_ITA], ep[k, EP_VRMIN], ep[k, EP_VRMAX])
        if ep[k, EP_VM_ALG] == 0.0:
            vr = _esst3a_vr(x, oe, k, ep, va)
            vb = _esst3a_vb(x, om, k, mtype, mp, ep, vt, sd, cd, buf)
            vm = x[oe + EX_S3_VM]
            vg = min(ep[k, EP_KG] * vb * vm, ep[k, EP_VGMAX])
            dx[oe + EX_S3_VM] = anti_windup(vm, (ep[k, EP_KM] * (vr - vg) - vm) * ep[k, EP_ITM], ep[k, EP_VMMIN],
                                            ep[k, EP_VMMAX])  # fmt: skip
        else:
            dx[oe + EX_S3_VM] = 0.0
        for s in range(EX_S3_VM + 1, NS_EXC):
            dx[oe + s] = 0.0
    else:
        for s in range(NS_EXC):
            dx[oe + s] = 0.0


@njit
def exciter_lag(etype, ep, k):
    """The exciter's fast first-order linear lag for the exponential step (:mod:`..engine.exponential`): (its
    slot, its rate in 1/s), or (-1, 0.0) for none. ST_TGR: the voltage transducer, -1 / T_R."""
    if etype == ET_ST_TGR:
        return EX_VM, -ep[k, EP_ITR]
    return -1, 0.0


@njit
def exciter_clamp(x, oe, k, etype, ep, vmag):
    """Hold the non-windup states inside their limits after an update (``vmag``: the terminal voltage of the
    network last solved): EXDC2's and IEEEX1's regulator in [VRMIN, VRMAX], ESDC2A's in [VRMIN Vt, VRMAX Vt],
    SEXS's field voltage in [EMIN, EMAX]."""
    if etype == ET_EXDC2 or etype == ET_IEEEX1:
        x[oe + EX_LA] = min(max(x[oe + EX_LA], ep[k, EP_VRMIN]), ep[k, EP_VRMAX])
    elif etype == ET_ESDC2A:
        x[oe + EX_LA] = min(max(x[oe + EX_LA], ep[k, EP_VRMIN] * vmag), ep[k, EP_VRMAX] * vmag)
    elif etype == ET_ESST3A:
        if ep[k, EP_ITA] != 0.0:
            x[oe + EX_S3_VR] = min(max(x[oe + EX_S3_VR], ep[k, EP_VRMIN]), ep[k, EP_VRMAX])
        if ep[k, EP_VM_ALG] == 0.0:
            x[oe + EX_S3_VM] = min(max(x[oe + EX_S3_VM], ep[k, EP_VMMIN]), ep[k, EP_VMMAX])
    elif etype == ET_SEXS:
        x[oe + EX_SX_EFD] = min(max(x[oe + EX_SX_EFD], ep[k, EP_VRMIN]), ep[k, EP_VRMAX])


# -- parameters, steady state and names ----------------------------------------------------------------------------
def _dc_row(r: dict, k: int, ps: float, etype: np.ndarray, ep: np.ndarray, ctx: dict) -> None:
    """Machine ``k``'s EXDC2 or IEEEX1 from its row ``r`` (the machine's own base: DC exciters are per unit of its
    field, so ``ps`` does not enter)."""
    for col, idx in (("TR", EP_TR), ("TA", EP_TA), ("TC", EP_TC), ("TB", EP_TB), ("TE", EP_TE), ("TF1", EP_TF1),
                     ("KF1", EP_KF1), ("KA", EP_KA), ("KE", EP_KE), ("VRMAX", EP_VRMAX),
                     ("VRMIN", EP_VRMIN)):  # fmt: skip
        ep[k, idx] = r[col]
    ep[k, EP_SATA], ep[k, EP_SATB] = quad_saturation(r["E1"], r["SE1"], r["E2"], r["SE2"])


def _st_tgr_row(r: dict, k: int, ps: float, etype: np.ndarray, ep: np.ndarray, ctx: dict) -> None:
    """Machine ``k``'s ST_TGR from its row ``r`` (per unit of the machine's field)."""
    ep[k, EP_KA], ep[k, EP_TR], ep[k, EP_TB] = r["KA"], r["TR"], r["TB"]
    ep[k, EP_TA] = r["TA"] if r["TA"] > 0 else r["TB"]  # TA = 0: no transient gain reduction
    ep[k, EP_VRMAX], ep[k, EP_VRMIN] = r["EFD_MAX"], r["EFD_MIN"]


def _esdc2a_row(r: dict, k: int, ps: float, etype: np.ndarray, ep: np.ndarray, ctx: dict) -> None:
    """Machine ``k``'s ESDC2A from its row ``r`` (per unit of the machine's field); VRMAX = 0 is unlimited (999),
    as ANDES reads it."""
    for col, idx in (("TR", EP_TR), ("TA", EP_TA), ("TC", EP_TC), ("TB", EP_TB), ("TE", EP_TE), ("TF1", EP_TF1),
                     ("KF", EP_KF1), ("KA", EP_KA), ("KE", EP_KE), ("VRMIN", EP_VRMIN)):  # fmt: skip
        ep[k, idx] = r[col]
    ep[k, EP_VRMAX] = r["VRMAX"] if r["VRMAX"] != 0 else 999.0
    ep[k, EP_SATA], ep[k, EP_SATB] = quad_saturation(r["E1"], r["SE1"], r["E2"], r["SE2"])


def _exst1_row(r: dict, k: int, ps: float, etype: np.ndarray, ep: np.ndarray, ctx: dict) -> None:
    """Machine ``k``'s EXST1 from its row ``r`` (per unit of the machine's field)."""
    for col, idx in (("TR", EP_TR), ("VIMAX", EP_VIMAX), ("VIMIN", EP_VIMIN), ("TC", EP_TC), ("TB", EP_TB),
                     ("KA", EP_KA), ("TA", EP_TA), ("VRMAX", EP_VRMAX), ("VRMIN", EP_VRMIN), ("KC", EP_KC),
                     ("KF", EP_KF1), ("TF", EP_TF1)):  # fmt: skip
        ep[k, idx] = r[col]


def _esst3a_row(r: dict, k: int, ps: float, etype: np.ndarray, ep: np.ndarray, ctx: dict) -> None:
    """Machine ``k``'s ESST3A from its row ``r`` (per unit of the machine's field; THETAP in degrees)."""
    for col, idx in (("TR", EP_TR), ("VIMAX", EP_VIMAX), ("VIMIN", EP_VIMIN), ("KM", EP_KM), ("TC", EP_TC),
                     ("TB", EP_TB), ("KA", EP_KA), ("TA", EP_TA), ("VRMAX", EP_VRMAX), ("VRMIN", EP_VRMIN),
                     ("KG", EP_KG), ("KP", EP_KP), ("KI", EP_KI), ("VBMAX", EP_VBMAX), ("KC", EP_KC), ("XL", EP_XL),
                     ("VGMAX", EP_VGMAX), ("THETAP", EP_THETAP), ("TM", EP_TM), ("VMMAX", EP_VMMAX),
                     ("VMMIN", EP_VMMIN)):  # fmt: skip
        ep[k, idx] = r[col]


def _sexs_row(r: dict, k: int, ps: float, etype: np.ndarray, ep: np.ndarray, ctx: dict) -> None:
    """Machine ``k``'s SEXS from its row ``r`` (per unit of the machine's field): TA = TA/TB * TB."""
    ep[k, EP_TA], ep[k, EP_TB], ep[k, EP_KA], ep[k, EP_TE] = r["TATB"] * r["TB"], r["TB"], r["K"], r["TE"]
    ep[k, EP_VRMAX], ep[k, EP_VRMIN] = r["EMAX"], r["EMIN"]


def derive(etype: np.ndarray, ep: np.ndarray) -> None:
    """Fill the derived columns (reciprocals of the time constants, the lead-lag ratio, KF1/TF1) in place; any
    leading axes. Call again after changing a base column."""
    for src, dst in ((EP_TR, EP_ITR), (EP_TA, EP_ITA), (EP_TB, EP_ITB), (EP_TE, EP_ITE), (EP_TF1, EP_ITF1)):
        ep[..., dst] = reciprocal(ep[..., src])
    lead = np.where(np.isin(etype, (ET_EXDC2, ET_IEEEX1, ET_ESDC2A, ET_EXST1, ET_ESST3A)), ep[..., EP_TC],
                    ep[..., EP_TA])  # fmt: skip
    ep[..., EP_LLR] = lead * reciprocal(ep[..., EP_TB])
    ep[..., EP_ITM] = reciprocal(ep[..., EP_TM])
    theta = np.radians(ep[..., EP_THETAP])
    ep[..., EP_KPC_RE], ep[..., EP_KPC_IM] = ep[..., EP_KP] * np.cos(theta), ep[..., EP_KP] * np.sin(theta)
    ep[..., EP_KF1TF1] = ep[..., EP_KF1] * reciprocal(ep[..., EP_TF1])


def exciter_steady_state(etype: int, epk: np.ndarray, op: dict, where: str) -> np.ndarray:
    """The exciter's states holding its machine's field voltage ``op["vf0"]`` at terminal voltage ``op["vt"]``;
    sets V_ref in ``epk`` (its parameter row). ``InitError`` if the regulator output needed is outside its
    limits."""
    vf0, vm = op["vf0"], op["vt"]
    xe = np.zeros(NS_EXC)
    if etype == ET_ESST3A:
        return _esst3a_steady_state(epk, op, where)
    if etype == ET_EXDC2 or etype == ET_IEEEX1 or etype == ET_ESDC2A:
        a, bsat = epk[EP_SATA], epk[EP_SATB]
        se0 = bsat * (vf0 - a) ** 2 / vf0 if (vf0 > a and bsat != 0) else 0.0
        vr0 = (epk[EP_KE] + se0) * vf0
        scale = vm if etype == ET_ESDC2A else 1.0
        if not epk[EP_VRMIN] * scale <= vr0 <= epk[EP_VRMAX] * scale:
            name = {ET_EXDC2: "EXDC2", ET_IEEEX1: "IEEEX1", ET_ESDC2A: "ESDC2A"}[etype]
            raise InitError(f"{where}: {name} regulator output {vr0:.4f} outside its limits")
        xe[EX_VP] = vf0
        xe[EX_LS] = vm if epk[EP_TR] > 0 else 0.0  # TR = 0: no sensing-lag state
        xe[EX_LL] = vr0 / epk[EP_KA] if epk[EP_TB] > 0 else 0.0  # TB = 0: no lead-lag state
        xe[EX_LA] = vr0
        xe[EX_W] = vf0
        epk[EP_VREF] = vm + vr0 / epk[EP_KA]
    elif etype == ET_ST_TGR:
        if not epk[EP_VRMIN] <= vf0 <= epk[EP_VRMAX]:
            raise InitError(f"{where}: field voltage {vf0:.4f} outside [EFD_MIN, EFD_MAX]")
        xe[EX_VM] = vm
        xe[EX_TGR] = vf0 / epk[EP_KA]
        epk[EP_VREF] = vm + vf0 / epk[EP_KA]
    elif etype == ET_EXST1:
        vi0 = vf0 / epk[EP_KA]
        if not epk[EP_VIMIN] <= vi0 <= epk[EP_VIMAX]:
            raise InitError(f"{where}: EXST1 regulator input {vi0:.4f} outside [VIMIN, VIMAX]")
        xe[EX_S1_LG] = vm if epk[EP_TR] > 0 else 0.0
        xe[EX_S1_LL] = vi0 if epk[EP_TB] > 0 else 0.0
        xe[EX_S1_LR] = vf0
        xe[EX_S1_WF] = vf0
        epk[EP_VREF] = vm + vi0
    elif etype == ET_SEXS:
        if not epk[EP_VRMIN] <= vf0 <= epk[EP_VRMAX]:
            raise InitError(f"{where}: SEXS field voltage {vf0:.4f} outside [EMIN, EMAX]")
        xe[EX_SX_LL] = vf0 / epk[EP_KA] if epk[EP_TB] > 0 else 0.0  # TB = 0: no lead-lag state
        xe[EX_SX_EFD] = vf0
        epk[EP_VREF] = vm + vf0 / epk[EP_KA]
    return xe


def _esst3a_steady_state(epk: np.ndarray, op: dict, where: str) -> np.ndarray:
    """ESST3A's states at its machine's operating point (``op``: vf0, the terminal voltage and current phasors
    ``v``, ``i`` on the system base); decides whether its inner loop is algebraic (:data:`ESST3A_ALGEBRAIC_S`)
    and sets V_ref."""
    vf0, v, i = op["vf0"], op["v"], op["i"]
    theta = math.radians(epk[EP_THETAP])
    kpc = epk[EP_KP] * complex(math.cos(theta), math.sin(theta))
    ve = abs(kpc * v + 1j * (epk[EP_KI] + kpc * epk[EP_XL]) * i)
    vb = min(ve * float(rectifier_fex(epk[EP_KC] * vf0 / ve)), epk[EP_VBMAX]) if ve > 0 else 0.0
    if not vb > 0:
        raise InitError(f"{where}: ESST3A power source VB = {vb:.4f} at the operating point (no field voltage)")
    vm0 = vf0 / vb
    if not epk[EP_VMMIN] <= vm0 <= epk[EP_VMMAX]:
        raise InitError(f"{where}: ESST3A inner-loop output {vm0:.4f} outside [VMMIN, VMMAX]")
    vr0 = vm0 / epk[EP_KM] + min(epk[EP_KG] * vf0, epk[EP_VGMAX])
    if not epk[EP_VRMIN] <= vr0 <= epk[EP_VRMAX]:
        raise InitError(f"{where}: ESST3A regulator output {vr0:.4f} outside [VRMIN, VRMAX]")
    va0 = vr0 / epk[EP_KA]
    if not epk[EP_VIMIN] <= va0 <= epk[EP_VIMAX]:
        raise InitError(f"{where}: ESST3A regulator input {va0:.4f} outside [VIMIN, VIMAX]")
    epk[EP_VM_ALG] = 1.0 if epk[EP_TM] / (1.0 + epk[EP_KM] * epk[EP_KG] * vb) < ESST3A_ALGEBRAIC_S else 0.0
    xe = np.zeros(NS_EXC)
    xe[EX_S3_LG] = abs(v) if epk[EP_TR] > 0 else 0.0
    xe[EX_S3_LL] = va0 if epk[EP_TB] > 0 else 0.0
    xe[EX_S3_VR] = vr0 if epk[EP_TA] > 0 else 0.0
    xe[EX_S3_VM] = vm0 if epk[EP_VM_ALG] == 0.0 else 0.0
    epk[EP_VREF] = abs(v) + va0
    return xe


def exciter_state_names(etype: int, epk: np.ndarray, mid: int) -> tuple[list[str], np.ndarray]:
    """Names (``<state>_G<machine>``) and linearisation mask of one exciter's ``NS_EXC`` slots."""
    if etype == ET_ST_TGR:
        labels = {EX_VM: "exc_vm", EX_TGR: "exc_tgr"}
        used = [EX_VM, EX_TGR]
    elif etype == ET_SEXS:
        labels = {EX_SX_LL: "sexs_ll", EX_SX_EFD: "sexs_efd"}
        used = [EX_SX_EFD] + ([EX_SX_LL] if epk[EP_TB] > 0 else [])
    elif etype == ET_ESST3A:
        labels = {EX_S3_LG: "esst3a_lg", EX_S3_LL: "esst3a_ll", EX_S3_VR: "esst3a_vr", EX_S3_VM: "esst3a_vm"}
        used = ([EX_S3_LG] if epk[EP_TR] > 0 else []) + ([EX_S3_LL] if epk[EP_TB] > 0 else []) + (
            [EX_S3_VR] if epk[EP_TA] > 0 else []) + ([EX_S3_VM] if epk[EP_VM_ALG] == 0.0 else [])  # fmt: skip
    elif etype == ET_EXST1:
        labels = {EX_S1_LG: "exst1_lg", EX_S1_LL: "exst1_ll", EX_S1_LR: "exst1_lr", EX_S1_WF: "exst1_wf"}
        used = [EX_S1_LR, EX_S1_WF] + ([EX_S1_LG] if epk[EP_TR] > 0 else []) + ([EX_S1_LL] if epk[EP_TB] > 0 else [])
    else:
        pre = {ET_EXDC2: "exdc2", ET_IEEEX1: "ieeex1", ET_ESDC2A: "esdc2a"}[etype]
        labels = {EX_VP: f"{pre}_vp", EX_LS: f"{pre}_ls", EX_LL: f"{pre}_ll", EX_LA: f"{pre}_la", EX_W: f"{pre}_w"}
        used = [EX_VP, EX_LA, EX_W] + ([EX_LS] if epk[EP_TR] > 0 else []) + ([EX_LL] if epk[EP_TB] > 0 else [])
    mask = np.zeros(NS_EXC, bool)
    mask[used] = True
    return [f"{labels.get(s, f'exc_unused{s}')}_G{mid}" for s in range(NS_EXC)], mask


_ON_MACHINE = {"machine": REF_MACHINE}
#: the family's declaration (:mod:`.family`)
FAMILY = Family(
    "exciter",
    NS_EXC,
    tables={
        "exdc2": TableSpec(EXDC2_SCHEMA, _ON_MACHINE, ET_EXDC2, _dc_row),
        "ieeex1": TableSpec(IEEEX1_SCHEMA, _ON_MACHINE, ET_IEEEX1, _dc_row),
        "st_tgr": TableSpec(ST_TGR_SCHEMA, _ON_MACHINE, ET_ST_TGR, _st_tgr_row),
        "sexs": TableSpec(SEXS_SCHEMA, _ON_MACHINE, ET_SEXS, _sexs_row),
        "esdc2a": TableSpec(ESDC2A_SCHEMA, _ON_MACHINE, ET_ESDC2A, _esdc2a_row),
        "exst1": TableSpec(EXST1_SCHEMA, _ON_MACHINE, ET_EXST1, _exst1_row),
        "esst3a": TableSpec(ESST3A_SCHEMA, _ON_MACHINE, ET_ESST3A, _esst3a_row),
    },
    one_per_machine="exciter",
    control=MachineControl(
        "etype",
        "exciter_params",
        NEP,
        MC_EXC,
        lambda code: code != ET_NONE,
        derive,
        exciter_steady_state,
        exciter_state_names,
    ),  # fmt: skip
    arrays=(
        ArraySpec("etype", "i", "shared", 1, "each machine's exciter code (ET_*, 0 none)"),
        ArraySpec("exciter_params", "f", "system", 2, "exciter parameters (ng, NEP), system base", columns=NEP),
    ),
)
