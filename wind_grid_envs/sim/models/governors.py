"""The governor family: TGOV1 and TGOV1N (case tables ``[tgov1]``, ``[tgov1n]``; one device per machine that has
one).

TGOV1 (PSS/E; ANDES 2.0 ``TGOV1``): valve position from the droop, a lag 1/(1 + s T1) with the anti-windup limits
VMIN <= valve <= VMAX, then the turbine's lead-lag (1 + s T2)/(1 + s T3) and the damping Dt (omega - omega_ref):

    Tm = (1 + s T2)/(1 + s T3) * lag( P_ref - (omega - omega_ref)/R ) - Dt (omega - omega_ref)

TGOV1N (ANDES 2.0) sums P_ref after the droop gain; from a steady state with P_ref set to hold it (as here)
its dynamics are TGOV1's, so both tables give the code ``GT_TGOV1``. Power-valued data (VMAX, VMIN, Dt) are
converted from the machine base to the system base, R by S_b / S_n. Parameters in the machine-indexed rows
``gp`` (NGP columns of :mod:`.layout`), states (``NS_GOV``): the valve lag and the lead-lag's low-pass state.
"""

from __future__ import annotations

import numpy as np

from ..jit import njit
from .blocks import anti_windup
from .family import REF_MACHINE, Family, MachineControl, TableSpec
from .layout import MC_GOV, MP_TM0, S_OMEGA
from .schema import FLOAT, INT, REQUIRED, InitError

#: model codes (``System.gtype``; 0: no governor, the mechanical torque is the constant tm0)
GT_NONE, GT_TGOV1 = 0, 1
#: state slots: valve lag (anti-windup), lead-lag
GV_LAG, GV_LL = 0, 1
NS_GOV = 2
#: parameter columns (machine-indexed rows ``System.gp``, system base)
GP_R, GP_VMAX, GP_VMIN, GP_T1, GP_T2, GP_T3, GP_DT, GP_PREF, GP_WREF = range(9)
#: derived: 1/R, 1/T1, 1/T3, T2/T3
GP_IR, GP_IT1, GP_IT3, GP_R23 = range(9, 13)
NGP = 13

#: [tgov1] and [tgov1n] (R, VMAX, VMIN, Dt in pu of the machine base; time constants in s)
TGOV1_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "R": (FLOAT, REQUIRED, "pos"),
    "VMAX": (FLOAT, REQUIRED, "any"),
    "VMIN": (FLOAT, REQUIRED, "any"),
    "T1": (FLOAT, REQUIRED, "pos"),
    "T2": (FLOAT, REQUIRED, "nonneg"),
    "T3": (FLOAT, REQUIRED, "pos"),
    "Dt": (FLOAT, 0.0, "nonneg"),
}
STATE_NAMES = ("gov_lag", "gov_ll")


@njit
def mech_torque(x, om, og, k, mp, gtype, gp):
    """Mechanical torque tm of machine ``k`` (its states at ``om``, its governor's at ``og``): TGOV1's lead-lag
    output minus Dt * (omega - omega_ref), or the constant tm0 without a governor."""
    if gtype == GT_TGOV1:
        lag = x[og + GV_LAG]
        ll = gp[k, GP_R23] * (lag - x[og + GV_LL]) + x[og + GV_LL]
        return ll - gp[k, GP_DT] * (x[om + S_OMEGA] - gp[k, GP_WREF])
    return mp[k, MP_TM0]


@njit
def governor_eval(x, om, og, k, gp, dx):
    """Derivatives of machine ``k``'s TGOV1."""
    pd = gp[k, GP_PREF] - (x[om + S_OMEGA] - gp[k, GP_WREF]) * gp[k, GP_IR]
    lag = x[og + GV_LAG]
    dx[og + GV_LAG] = anti_windup(lag, (pd - lag) * gp[k, GP_IT1], gp[k, GP_VMIN], gp[k, GP_VMAX])
    dx[og + GV_LL] = (lag - x[og + GV_LL]) * gp[k, GP_IT3]


@njit
def governor_clamp(x, og, k, gp):
    """Hold the valve lag inside [VMIN, VMAX] after an update."""
    x[og + GV_LAG] = min(max(x[og + GV_LAG], gp[k, GP_VMIN]), gp[k, GP_VMAX])


def governor_row(r: dict, k: int, ps: float, gtype: np.ndarray, gp: np.ndarray) -> None:
    """Machine ``k``'s governor from its row ``r`` (``ps``: machine base / system base) into its row."""
    gp[k, GP_R] = r["R"] / ps
    gp[k, GP_VMAX], gp[k, GP_VMIN], gp[k, GP_DT] = r["VMAX"] * ps, r["VMIN"] * ps, r["Dt"] * ps
    gp[k, GP_T1], gp[k, GP_T2], gp[k, GP_T3] = r["T1"], r["T2"], r["T3"]
    gp[k, GP_WREF] = 1.0


def derive(gtype: np.ndarray, gp: np.ndarray) -> None:
    """Fill the derived columns (1/R, 1/T1, 1/T3, T2/T3) in place; any leading axes."""

    def inv(a):
        return np.divide(1.0, a, out=np.zeros_like(a), where=a != 0)

    gp[..., GP_IR], gp[..., GP_IT1], gp[..., GP_IT3] = inv(gp[..., GP_R]), inv(gp[..., GP_T1]), inv(gp[..., GP_T3])
    gp[..., GP_R23] = gp[..., GP_T2] * gp[..., GP_IT3]


def governor_steady_state(gtype: int, gpk: np.ndarray, op: dict, where: str) -> np.ndarray:
    """The governor's states holding its machine's torque ``op["tm0"]``; sets P_ref in ``gpk``. ``InitError`` if
    the valve position needed is outside [VMIN, VMAX]."""
    tm0 = op["tm0"]
    if not gpk[GP_VMIN] <= tm0 <= gpk[GP_VMAX]:
        raise InitError(f"{where}: TGOV1 initial valve position {tm0:.4f} outside [VMIN, VMAX]")
    gpk[GP_PREF] = tm0
    return np.array([tm0, tm0])


def governor_state_names(gtype: int, gpk: np.ndarray, mid: int) -> tuple[list[str], np.ndarray]:
    """Names (``<state>_G<machine>``) and linearisation mask of one governor's states."""
    return [f"{n}_G{mid}" for n in STATE_NAMES], np.ones(NS_GOV, bool)


_ON_MACHINE = {"machine": REF_MACHINE}
#: the family's declaration (:mod:`.family`); TGOV1N's dynamics are TGOV1's from a steady state (module docstring)
FAMILY = Family(
    "governor",
    NS_GOV,
    tables={
        "tgov1": TableSpec(TGOV1_SCHEMA, _ON_MACHINE, GT_TGOV1, governor_row),
        "tgov1n": TableSpec(dict(TGOV1_SCHEMA), _ON_MACHINE, GT_TGOV1, governor_row),
    },
    one_per_machine="governor",
    control=MachineControl(
        "gtype", "gp", NGP, MC_GOV, lambda code: code == GT_TGOV1, derive, governor_steady_state, governor_state_names
    ),  # fmt: skip
)
