"""The lead-lag PSS family: Kundur's stabiliser (case table ``[pss_leadlag]``; one device per machine that has
one). IEEEST, the IEEE 421.5 PSS1A-type stabiliser with input filters, is a family of its own (:mod:`.ieeest`).

Vs = clamp( KSTAB * sTW/(1 + sTW) * (1 + sT1)/(1 + sT2) * (1 + sT3)/(1 + sT4) * (omega - 1), VS_MIN, VS_MAX )
(Kundur (1994) Example 12.6, Fig. 12.13). Input: its machine's speed; output: Vs into its machine's exciter.
Parameters in the machine-indexed rows ``pss_params`` (NPP columns of :mod:`.layout`), code ``PT_LEADLAG`` in ``ptype``;
states (``NS_PSS``): the washout's and the two lead-lags' low-pass states, zero at the steady state.
"""

from __future__ import annotations

import numpy as np

from ..jit import njit
from .blocks import reciprocal
from .family import REF_MACHINE, ArraySpec, Family, MachineControl, TableSpec
from .layout import MC_PSS, S_OMEGA
from .schema import FLOAT, INT, REQUIRED

#: PSS codes of a machine (``System.ptype``): none, this family's lead-lag stabiliser, or an IEEEST (a device of
#: the IEEEST family, :mod:`.ieeest`, not in this family's states)
PT_NONE, PT_LEADLAG, PT_IEEEST = 0, 1, 2
#: state slots: washout, lead-lag 1, lead-lag 2
PS_W, PS_L1, PS_L2 = 0, 1, 2
NS_PSS = 3
#: parameter columns (machine-indexed rows ``System.pss_params``)
PP_K, PP_TW, PP_T1, PP_T2, PP_T3, PP_T4, PP_MAX, PP_MIN = range(8)
#: derived: 1/TW, 1/T2, 1/T4, T1/T2, T3/T4
PP_ITW, PP_IT2, PP_IT4, PP_R12, PP_R34 = range(8, 13)
NPP = 13

#: [pss_leadlag] (time constants in s, KSTAB in pu of the exciter input per pu speed, the limits in pu)
TABLE_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "KSTAB": (FLOAT, REQUIRED, "any"),
    "TW": (FLOAT, REQUIRED, "pos"),
    "T1": (FLOAT, REQUIRED, "nonneg"),
    "T2": (FLOAT, REQUIRED, "pos"),
    "T3": (FLOAT, REQUIRED, "nonneg"),
    "T4": (FLOAT, REQUIRED, "pos"),
    "VS_MAX": (FLOAT, REQUIRED, "any"),
    "VS_MIN": (FLOAT, REQUIRED, "any"),
}
STATE_NAMES = ("pss_w", "pss_ll1", "pss_ll2")


@njit
def pss_output(x, om, op, k, pp):
    """Output Vs of machine ``k``'s PSS (its machine's states at ``om``, its own at ``op``)."""
    u = pp[k, PP_K] * (x[om + S_OMEGA] - 1.0)
    y1 = u - x[op + PS_W]
    y2 = pp[k, PP_R12] * (y1 - x[op + PS_L1]) + x[op + PS_L1]
    y3 = pp[k, PP_R34] * (y2 - x[op + PS_L2]) + x[op + PS_L2]
    return min(max(y3, pp[k, PP_MIN]), pp[k, PP_MAX])


@njit
def pss_eval(x, om, op, k, pp, dx):
    """Derivatives of machine ``k``'s PSS; returns its output Vs."""
    u = pp[k, PP_K] * (x[om + S_OMEGA] - 1.0)
    y1 = u - x[op + PS_W]
    y2 = pp[k, PP_R12] * (y1 - x[op + PS_L1]) + x[op + PS_L1]
    dx[op + PS_W] = y1 * pp[k, PP_ITW]
    dx[op + PS_L1] = (y1 - x[op + PS_L1]) * pp[k, PP_IT2]
    dx[op + PS_L2] = (y2 - x[op + PS_L2]) * pp[k, PP_IT4]
    return pss_output(x, om, op, k, pp)


def pss_row(r: dict, k: int, ps: float, ptype: np.ndarray, pp: np.ndarray, ctx: dict) -> None:
    """Machine ``k``'s PSS from its ``[pss_leadlag]`` row ``r`` into its parameter row."""
    for col, idx in (("KSTAB", PP_K), ("TW", PP_TW), ("T1", PP_T1), ("T2", PP_T2), ("T3", PP_T3), ("T4", PP_T4),
                     ("VS_MAX", PP_MAX), ("VS_MIN", PP_MIN)):  # fmt: skip
        pp[k, idx] = r[col]


def derive(ptype: np.ndarray, pp: np.ndarray) -> None:
    """Fill the derived columns (reciprocals, lead-lag ratios) in place; any leading axes."""
    pp[..., PP_ITW], pp[..., PP_IT2], pp[..., PP_IT4] = (
        reciprocal(pp[..., PP_TW]),
        reciprocal(pp[..., PP_T2]),
        reciprocal(pp[..., PP_T4]),
    )
    pp[..., PP_R12] = pp[..., PP_T1] * pp[..., PP_IT2]
    pp[..., PP_R34] = pp[..., PP_T3] * pp[..., PP_IT4]


def pss_steady_state(ptype: int, ppk: np.ndarray, op: dict, where: str) -> np.ndarray:
    """The PSS's states at a steady state (speed 1 pu): all zero."""
    return np.zeros(NS_PSS)


def pss_state_names(ptype: int, ppk: np.ndarray, mid: int) -> tuple[list[str], np.ndarray]:
    """Names (``<state>_G<machine>``) and linearisation mask of one PSS's states."""
    return [f"{n}_G{mid}" for n in STATE_NAMES], np.ones(NS_PSS, bool)


#: the family's declaration (:mod:`.family`); a machine has one PSS of this family or of IEEEST's ("PSS")
FAMILY = Family(
    "pss",
    NS_PSS,
    tables={"pss_leadlag": TableSpec(TABLE_SCHEMA, {"machine": REF_MACHINE}, PT_LEADLAG, pss_row)},
    one_per_machine="PSS",
    control=MachineControl(
        "ptype", "pss_params", NPP, MC_PSS, lambda code: code == PT_LEADLAG, derive, pss_steady_state, pss_state_names
    ),  # fmt: skip
    arrays=(
        ArraySpec("ptype", "i", "shared", 1, "each machine's PSS code (PT_*, 0 none)"),
        ArraySpec("pss_params", "f", "system", 2, "lead-lag PSS parameters (ng, NPP)", columns=NPP),
    ),
)
