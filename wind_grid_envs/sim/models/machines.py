"""Synchronous machines (compiled): GENROU as PSS/E and ANDES 2.0 define it, and GENCLS.

Stator transients are neglected and x''d = x''q, so each machine is a Norton source E'' / (ra + j x''d) into the
network (the admittance is part of the factorised network matrix)."""

from __future__ import annotations

import math

from ..jit import njit
from .layout import (
    MP_GD1,
    MP_GD2,
    MP_GQ1,
    MP_GQ2,
    MP_GQD,
    MP_ITD10,
    MP_ITD20,
    MP_ITQ10,
    MP_ITQ20,
    MP_RA,
    MP_SATA,
    MP_SATB,
    MP_XD,
    MP_XD1,
    MP_XD2,
    MP_XL,
    MP_XQ,
    MP_XQ1,
    MP_YIM,
    MP_YRE,
    MT_GENROU,
    NS_MACH,
    S_DELTA,
    S_E1D,
    S_E1Q,
    S_E2D,
    S_E2Q,
)


@njit
def fill_trig(x, ng, trig):
    """trig[k] = sin(delta_k), trig[ng + k] = cos(delta_k): computed once per stage and shared."""
    for k in range(ng):
        d = x[k * NS_MACH + S_DELTA]
        trig[k] = math.sin(d)
        trig[ng + k] = math.cos(d)


@njit
def machine_norton(x, o, k, mtype, mp, sd, cd):
    """Norton current E'' / (ra + j x''d) of a machine, network frame (pu).

    GENROU: psi''d = gd1 e'q + gd2 (x'd - xl) e''d, psi''q = gq1 e'd + (1 - gq1) e''q, and the dq EMF
    E'' = psi''q + j psi''d, rotated by exp(j(delta - pi/2)) = sin(delta) - j cos(delta). GENCLS: e'q on the
    q axis behind ra + j x'd.
    """
    if mtype == MT_GENROU:
        psi2d = mp[k, MP_GD1] * x[o + S_E1Q] + mp[k, MP_GD2] * (mp[k, MP_XD1] - mp[k, MP_XL]) * x[o + S_E2D]
        psi2q = mp[k, MP_GQ1] * x[o + S_E1D] + (1.0 - mp[k, MP_GQ1]) * x[o + S_E2Q]
        e = complex(psi2q, psi2d)
    else:
        e = complex(0.0, x[o + S_E1Q])
    return e * complex(sd, -cd) * complex(mp[k, MP_YRE], mp[k, MP_YIM])


@njit
def machine_y(k, mtype, mp):
    """Norton admittance of the machine (1 / (ra + j x''d) for GENROU, 1 / (ra + j x'd) for GENCLS)."""
    if mtype == MT_GENROU:
        return 1.0 / complex(mp[k, MP_RA], mp[k, MP_XD2])
    return 1.0 / complex(mp[k, MP_RA], mp[k, MP_XD1])


@njit
def genrou_eval(x, o, k, mtype, mp, vt, vf, sd, cd, out):
    """Stator algebra and flux derivatives of one machine (GENROU as in PSS/E and ANDES 2.0 ``GENROU``).

    With vd + j vq = Vt exp(-j(delta - pi/2)) and E'' = psi''q + j psi''d:
    Id + j Iq = (E'' - vd - j vq) / (ra + j x''d); psi_d = ra Iq + vq, psi_q = -(ra Id + vd);
    te = psi_d Iq - psi_q Id;  Se = B (|psi''| - A)^2 / |psi''| for |psi''| > A;
    XadIfd = e'q + (xd - x'd)(gd1 Id - gd2 e''d + gd2 e'q) + Se psi''d;
    XaqI1q = e'd + (xq - x'q)(gq2 e'd - gq2 e''q - gq1 Iq) + Se psi''q gqd;
    T'd0 de'q/dt = vf - XadIfd;   T'q0 de'd/dt = -XaqI1q;
    T''d0 de''d/dt = -e''d + e'q - (x'd - xl) Id;   T''q0 de''q/dt = -e''q + e'd + (x'q - xl) Iq.

    ``out``: [Id, Iq, Pe, Qe, te, de'q, de'd, de''d, de''q, XadIfd]. GENCLS fills Id..te only.
    """
    vdq = vt * complex(sd, cd)
    vd = vdq.real
    vq = vdq.imag
    ra = mp[k, MP_RA]
    y = complex(mp[k, MP_YRE], mp[k, MP_YIM])
    if mtype == MT_GENROU:
        e1q = x[o + S_E1Q]
        e1d = x[o + S_E1D]
        e2d = x[o + S_E2D]
        e2q = x[o + S_E2Q]
        gd1 = mp[k, MP_GD1]
        gq1 = mp[k, MP_GQ1]
        gd2 = mp[k, MP_GD2]
        gq2 = mp[k, MP_GQ2]
        xl = mp[k, MP_XL]
        xd1 = mp[k, MP_XD1]
        xq1 = mp[k, MP_XQ1]
        psi2d = gd1 * e1q + gd2 * (xd1 - xl) * e2d
        psi2q = gq1 * e1d + (1.0 - gq1) * e2q
        idq = (complex(psi2q, psi2d) - vdq) * y
        i_d = idq.real
        i_q = idq.imag
        se = 0.0
        if mp[k, MP_SATB] != 0.0:
            psi2 = math.sqrt(psi2d * psi2d + psi2q * psi2q)
            a = mp[k, MP_SATA]
            if psi2 > a:
                se = mp[k, MP_SATB] * (psi2 - a) ** 2 / psi2
        xadifd = e1q + (mp[k, MP_XD] - xd1) * (gd1 * i_d - gd2 * e2d + gd2 * e1q) + se * psi2d
        xaqi1q = e1d + (mp[k, MP_XQ] - xq1) * (gq2 * e1d - gq2 * e2q - gq1 * i_q) + se * psi2q * mp[k, MP_GQD]
        out[5] = (vf - xadifd) * mp[k, MP_ITD10]
        out[6] = -xaqi1q * mp[k, MP_ITQ10]
        out[7] = (-e2d + e1q - (xd1 - xl) * i_d) * mp[k, MP_ITD20]
        out[8] = (-e2q + e1d + (xq1 - xl) * i_q) * mp[k, MP_ITQ20]
        out[9] = xadifd
    else:
        idq = (complex(0.0, x[o + S_E1Q]) - vdq) * y
        i_d = idq.real
        i_q = idq.imag
        out[5] = 0.0
        out[6] = 0.0
        out[7] = 0.0
        out[8] = 0.0
        out[9] = 0.0
    psid = ra * i_q + vq
    psiq = -(ra * i_d + vd)
    out[0] = i_d
    out[1] = i_q
    out[2] = vd * i_d + vq * i_q
    out[3] = vq * i_d - vd * i_q
    out[4] = psid * i_q - psiq * i_d
