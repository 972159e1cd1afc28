"""The governor family: TGOV1, TGOV1N and IEEEG1 (case tables ``[tgov1]``, ``[tgov1n]``, ``[ieeeg1]``; one device
per machine that has one).

TGOV1 (PSS/E; ANDES 2.0 ``TGOV1``): valve position from the droop, a lag 1/(1 + s T1) with the anti-windup limits
VMIN <= valve <= VMAX, then the turbine's lead-lag (1 + s T2)/(1 + s T3) and the damping Dt (omega - omega_ref):

    Tm = (1 + s T2)/(1 + s T3) * lag( P_ref - (omega - omega_ref)/R ) - Dt (omega - omega_ref)

TGOV1N (ANDES 2.0) sums P_ref after the droop gain; from a steady state with P_ref set to hold it (as here)
its dynamics are TGOV1's, so both tables give the code ``GT_TGOV1``. Power-valued data (VMAX, VMIN, Dt) are
converted from the machine base to the system base, R by S_b / S_n.

IEEEG1 (the IEEE type 1 steam turbine-governor, PSS/E IEEEG1; ANDES 2.0 ``IEEEG1``), on its machine ``syn`` and
optionally a second machine ``syn2`` (a cross-compound unit):

    LL  = K (1 + s T2)/(1 + s T1) (omega_ref - omega_syn)
    dP/dt = clip((LL + P0 - P) / T3, UC, UO),   P non-windup in [PMIN, PMAX]   (the valve, gate power)
    four steam stages in series, y4 = P/(1 + s T4), y5 = y4/(1 + s T5), y6 = y5/(1 + s T6), y7 = y6/(1 + s T7)
    Tm_syn = K1 y4 + K3 y5 + K5 y6 + K7 y7,   Tm_syn2 = K2 y4 + K4 y5 + K6 y6 + K8 y7

with the K1..K8 divided by their sum, a zero stage time constant a pass-through, P0 the unit's initial power
(tm0 of syn plus syn2's). K, PMAX and PMIN are on the unit's rating Tn (0: the sum of its machines' ratings) and
converted to the system base by Tn / S_b; UO and UC are in system-base pu/s, not converted (as ANDES reads them:
its rate limits act at exactly +-UO on the system base). The second machine gets the code ``GT_IEEEG1_LP``: its
torque is the unit's low-pressure output, it has no states of its own and no other governor.

Parameters in the machine-indexed rows ``governor_params`` (NGP columns), states (``NS_GOV``): TGOV1's valve lag and
lead-lag; IEEEG1's lead-lag, valve and four stages.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..jit import njit
from .blocks import anti_windup, reciprocal
from .family import REF_MACHINE, ArraySpec, Family, MachineControl, TableSpec
from .layout import MC_GOV, MP_TM0, S_OMEGA, control_state
from .schema import FLOAT, INT, REQUIRED, CaseError, InitError

#: model codes (``System.gtype``; 0: no governor, the mechanical torque is the constant tm0; GT_IEEEG1_LP: the
#: second machine of an IEEEG1 unit, driven by its low-pressure output)
GT_NONE, GT_TGOV1, GT_IEEEG1, GT_IEEEG1_LP = 0, 1, 2, 3
#: state slots: TGOV1's valve lag (anti-windup), lead-lag
GV_LAG, GV_LL = 0, 1
#: IEEEG1's lead-lag, valve (non-windup), the four stages
G1_LL, G1_P, G1_L4, G1_L5, G1_L6, G1_L7 = range(6)
#: states per device: the widest model's; a system's governors take the width of the widest model it has
#: (``MODEL_WIDTH``; the family table's width column), so TGOV1 alone keeps its two slots
NS_GOV = 6
MODEL_WIDTH = {GT_TGOV1: 2, GT_IEEEG1: 6}
#: parameter columns (machine-indexed rows ``System.governor_params``, system base)
GP_R, GP_VMAX, GP_VMIN, GP_T1, GP_T2, GP_T3, GP_DT, GP_PREF, GP_WREF = range(9)
#: derived: 1/R, 1/T1, 1/T3, T2/T3
GP_IR, GP_IT1, GP_IT3, GP_R23 = range(9, 13)
#: IEEEG1 (its PMAX, PMIN in VMAX, VMIN, P0 in PREF, omega_ref0 in WREF, T1..T3 as TGOV1's): the gain on the
#: system base, the rate limits, the stage time constants, the normalised splits K1..K8, the second machine's index
#: (-1 none); on a GT_IEEEG1_LP machine, the index of the unit's machine; derived T2/T1, 1/T4..1/T7
GP_K, GP_UO, GP_UC, GP_T4, GP_T5, GP_T6, GP_T7 = range(13, 20)
GP_K1 = 20  # K1..K8 at GP_K1 .. GP_K1 + 7
GP_SYN2, GP_UNIT, GP_R21, GP_IT4 = 28, 29, 30, 31  # 1/T4..1/T7 at GP_IT4 .. GP_IT4 + 3
NGP = 35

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
#: [ieeeg1] (PSS/E IEEEG1 / ANDES 2.0 IEEEG1: K, PMAX, PMIN in pu of the unit rating Tn; UO, UC in system-base
#: pu/s; time constants in s; syn2 = 0: no second machine; Tn = 0: the sum of its machines' ratings)
IEEEG1_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "syn2": (INT, 0, "any"),
    "Tn": (FLOAT, 0.0, "nonneg"),
    "wref0": (FLOAT, 1.0, "pos"),
    "K": (FLOAT, REQUIRED, "nonneg"),
    "T1": (FLOAT, REQUIRED, "nonneg"),
    "T2": (FLOAT, REQUIRED, "nonneg"),
    "T3": (FLOAT, REQUIRED, "pos"),
    "UO": (FLOAT, REQUIRED, "any"),
    "UC": (FLOAT, REQUIRED, "any"),
    "PMAX": (FLOAT, REQUIRED, "any"),
    "PMIN": (FLOAT, REQUIRED, "any"),
    "T4": (FLOAT, REQUIRED, "nonneg"),
    "K1": (FLOAT, REQUIRED, "nonneg"),
    "K2": (FLOAT, 0.0, "nonneg"),
    "T5": (FLOAT, REQUIRED, "nonneg"),
    "K3": (FLOAT, REQUIRED, "nonneg"),
    "K4": (FLOAT, 0.0, "nonneg"),
    "T6": (FLOAT, REQUIRED, "nonneg"),
    "K5": (FLOAT, REQUIRED, "nonneg"),
    "K6": (FLOAT, 0.0, "nonneg"),
    "T7": (FLOAT, REQUIRED, "nonneg"),
    "K7": (FLOAT, REQUIRED, "nonneg"),
    "K8": (FLOAT, 0.0, "nonneg"),
}
STATE_NAMES = ("gov_lag", "gov_ll")
IEEEG1_STATE_NAMES = ("ieeeg1_ll", "ieeeg1_p", "ieeeg1_l4", "ieeeg1_l5", "ieeeg1_l6", "ieeeg1_l7")


@njit
def _ieeeg1_stages(x, og, u, gp):
    """The valve and the four stage outputs of unit ``u``'s IEEEG1 (states at ``og``); a stage with a zero time
    constant passes its input."""
    p = x[og + G1_P]
    y4 = x[og + G1_L4] if gp[u, GP_IT4] != 0.0 else p
    y5 = x[og + G1_L5] if gp[u, GP_IT4 + 1] != 0.0 else y4
    y6 = x[og + G1_L6] if gp[u, GP_IT4 + 2] != 0.0 else y5
    y7 = x[og + G1_L7] if gp[u, GP_IT4 + 3] != 0.0 else y6
    return p, y4, y5, y6, y7


@njit
def mech_torque(x, om, k, mp, gtype, gp, fam, mctl):
    """Mechanical torque tm of machine ``k`` (its states at ``om``; ``gtype`` every machine's governor code,
    ``fam``, ``mctl`` the family table and control map): TGOV1's lead-lag output minus Dt * (omega - omega_ref);
    IEEEG1's high-pressure output on its machine, its low-pressure output on its second machine; or the constant
    tm0 without a governor."""
    g = gtype[k]
    if g == GT_TGOV1:
        og = control_state(fam, mctl, k, MC_GOV)
        lag = x[og + GV_LAG]
        ll = gp[k, GP_R23] * (lag - x[og + GV_LL]) + x[og + GV_LL]
        return ll - gp[k, GP_DT] * (x[om + S_OMEGA] - gp[k, GP_WREF])
    if g == GT_IEEEG1 or g == GT_IEEEG1_LP:
        u = k if g == GT_IEEEG1 else int(gp[k, GP_UNIT])
        _, y4, y5, y6, y7 = _ieeeg1_stages(x, control_state(fam, mctl, u, MC_GOV), u, gp)
        c = GP_K1 if g == GT_IEEEG1 else GP_K1 + 1  # K1, K3, K5, K7 or K2, K4, K6, K8
        return gp[u, c] * y4 + gp[u, c + 2] * y5 + gp[u, c + 4] * y6 + gp[u, c + 6] * y7
    return mp[k, MP_TM0]


@njit
def governor_eval(x, om, og, k, gtype, gp, dx, width):
    """Derivatives of machine ``k``'s governor (states at ``og``, its machine's at ``om``; ``width``: the system's
    governor width, the slots a model does not use get zero)."""
    g = gtype[k]
    if g == GT_TGOV1:
        pd = gp[k, GP_PREF] - (x[om + S_OMEGA] - gp[k, GP_WREF]) * gp[k, GP_IR]
        lag = x[og + GV_LAG]
        dx[og + GV_LAG] = anti_windup(lag, (pd - lag) * gp[k, GP_IT1], gp[k, GP_VMIN], gp[k, GP_VMAX])
        dx[og + GV_LL] = (lag - x[og + GV_LL]) * gp[k, GP_IT3]
        for s in range(GV_LL + 1, width):
            dx[og + s] = 0.0
    elif g == GT_IEEEG1:
        wd = gp[k, GP_WREF] - x[om + S_OMEGA]
        ll_x = x[og + G1_LL]
        if gp[k, GP_IT1] != 0.0:
            ll = gp[k, GP_K] * (gp[k, GP_R21] * (wd - ll_x) + ll_x)
            dx[og + G1_LL] = (wd - ll_x) * gp[k, GP_IT1]
        else:  # T1 = 0: a plain gain
            ll = gp[k, GP_K] * wd
            dx[og + G1_LL] = 0.0
        p, y4, y5, y6, _ = _ieeeg1_stages(x, og, k, gp)
        rate = min(max((ll + gp[k, GP_PREF] - p) * gp[k, GP_IT3], gp[k, GP_UC]), gp[k, GP_UO])
        dx[og + G1_P] = anti_windup(p, rate, gp[k, GP_VMIN], gp[k, GP_VMAX])
        dx[og + G1_L4] = (p - x[og + G1_L4]) * gp[k, GP_IT4]
        dx[og + G1_L5] = (y4 - x[og + G1_L5]) * gp[k, GP_IT4 + 1]
        dx[og + G1_L6] = (y5 - x[og + G1_L6]) * gp[k, GP_IT4 + 2]
        dx[og + G1_L7] = (y6 - x[og + G1_L7]) * gp[k, GP_IT4 + 3]


@njit
def governor_clamp(x, og, k, gtype, gp):
    """Hold the non-windup state inside its limits after an update: TGOV1's valve lag in [VMIN, VMAX], IEEEG1's
    valve in [PMIN, PMAX]."""
    g = gtype[k]
    if g == GT_TGOV1:
        x[og + GV_LAG] = min(max(x[og + GV_LAG], gp[k, GP_VMIN]), gp[k, GP_VMAX])
    elif g == GT_IEEEG1:
        x[og + G1_P] = min(max(x[og + G1_P], gp[k, GP_VMIN]), gp[k, GP_VMAX])


def governor_row(r: dict, k: int, ps: float, gtype: np.ndarray, gp: np.ndarray, ctx: dict) -> None:
    """Machine ``k``'s TGOV1 from its row ``r`` (``ps``: machine base / system base) into its row."""
    gp[k, GP_R] = r["R"] / ps
    gp[k, GP_VMAX], gp[k, GP_VMIN], gp[k, GP_DT] = r["VMAX"] * ps, r["VMIN"] * ps, r["Dt"] * ps
    gp[k, GP_T1], gp[k, GP_T2], gp[k, GP_T3] = r["T1"], r["T2"], r["T3"]
    gp[k, GP_WREF] = 1.0


def ieeeg1_row(r: dict, k: int, ps: float, gtype: np.ndarray, gp: np.ndarray, ctx: dict) -> None:
    """Machine ``k``'s IEEEG1 from its row ``r`` (``ctx``: the machines' positions and ratings, the system base);
    marks its second machine ``GT_IEEEG1_LP``."""
    syn2 = int(r["syn2"])
    k2 = ctx["index"][syn2] if syn2 else -1
    tn = r["Tn"] if r["Tn"] > 0 else ctx["sn_mva"][int(r["machine"])] + (ctx["sn_mva"][syn2] if syn2 else 0.0)
    scale = tn / ctx["base_mva"]
    gp[k, GP_K], gp[k, GP_VMAX], gp[k, GP_VMIN] = r["K"] * scale, r["PMAX"] * scale, r["PMIN"] * scale
    gp[k, GP_UO], gp[k, GP_UC], gp[k, GP_WREF] = r["UO"], r["UC"], r["wref0"]
    gp[k, GP_T1], gp[k, GP_T2], gp[k, GP_T3] = r["T1"], r["T2"], r["T3"]
    gp[k, GP_T4 : GP_T7 + 1] = r["T4"], r["T5"], r["T6"], r["T7"]
    ks = np.array([r[f"K{i}"] for i in range(1, 9)])
    if not ks.sum() > 0:
        raise CaseError(f"IEEEG1 {r['id']}: the splits K1..K8 sum to zero")
    gp[k, GP_K1 : GP_K1 + 8] = ks / ks.sum()
    gp[k, GP_SYN2] = k2
    if k2 >= 0:
        gtype[k2] = GT_IEEEG1_LP
        gp[k2, GP_UNIT] = k


def derive(gtype: np.ndarray, gp: np.ndarray) -> None:
    """Fill the derived columns (1/R, 1/T1, 1/T3, T2/T3, T2/T1, 1/T4..1/T7) in place; any leading axes."""
    gp[..., GP_IR], gp[..., GP_IT1], gp[..., GP_IT3] = (
        reciprocal(gp[..., GP_R]),
        reciprocal(gp[..., GP_T1]),
        reciprocal(gp[..., GP_T3]),
    )
    gp[..., GP_R23] = gp[..., GP_T2] * gp[..., GP_IT3]
    gp[..., GP_R21] = gp[..., GP_T2] * gp[..., GP_IT1]
    for i in range(4):
        gp[..., GP_IT4 + i] = reciprocal(gp[..., GP_T4 + i])


#: a limit the initial value lies beyond by at most this much (pu of the machine base) is moved onto it, so the
#: device starts at its limit (the power flow sits on it: a unit dispatched at its minimum, P/MBASE = VMIN up to
#: the stator losses), with a warning; further beyond, the case cannot initialise (InitError, with the amount)
INIT_LIMIT_TOL_PU = 1e-3


def within_limits(gpk: np.ndarray, lo: int, hi: int, value: float, op: dict, what: str, names: tuple) -> None:
    """Check ``value`` (system base) against the limits ``gpk[lo]``, ``gpk[hi]``; one it exceeds by at most
    :data:`INIT_LIMIT_TOL_PU` (on the machine base, ``op["ps"]`` = Sn / S_base) is moved onto it (warned)."""
    ps = op.get("ps", 1.0)
    for idx, name, beyond in ((lo, names[0], gpk[lo] - value), (hi, names[1], value - gpk[hi])):
        if beyond <= 0:
            continue
        gap = beyond / ps
        if gap > INIT_LIMIT_TOL_PU:
            raise InitError(f"{what} {value / ps:.6f} pu (machine base) is {gap:.3g} pu beyond {name} "
                            f"{gpk[idx] / ps:.6f}: the power flow's dispatch is outside the unit's limits")  # fmt: skip
        warnings.warn(f"{what} {value / ps:.9f} pu is {gap:.3g} pu beyond {name} {gpk[idx] / ps:.9f} (within "
                      f"{INIT_LIMIT_TOL_PU:g} pu): it starts at its limit, moved onto it", stacklevel=4)  # fmt: skip
        gpk[idx] = value


def governor_steady_state(gtype: int, gpk: np.ndarray, op: dict, where: str) -> np.ndarray:
    """The governor's states holding its machine's torque ``op["tm0"]`` (an IEEEG1: its unit's power, with its
    second machine's ``op["tm0_of"]``); sets P_ref in ``gpk``. ``InitError`` if the valve position needed is
    outside its limits, or an IEEEG1's splits do not hold both machines' torques."""
    tm0 = op["tm0"]
    x = np.zeros(NS_GOV)
    if gtype == GT_IEEEG1:
        k2 = int(gpk[GP_SYN2])
        p0 = tm0 + (op["tm0_of"][k2] if k2 >= 0 else 0.0)
        within_limits(gpk, GP_VMIN, GP_VMAX, p0, op, f"{where}: IEEEG1 initial power", ("PMIN", "PMAX"))
        hp = gpk[GP_K1] + gpk[GP_K1 + 2] + gpk[GP_K1 + 4] + gpk[GP_K1 + 6]
        if abs(hp * p0 - tm0) > 1e-9 * max(1.0, abs(p0)):
            raise InitError(f"{where}: IEEEG1 high-pressure share {hp:.4f} of the unit's {p0:.4f} pu is not its "
                            f"machine's torque {tm0:.4f} (the splits K1..K8 must match the dispatch)")  # fmt: skip
        gpk[GP_PREF] = p0
        x[G1_P] = p0
        for i, s in enumerate((G1_L4, G1_L5, G1_L6, G1_L7)):
            x[s] = p0 if gpk[GP_T4 + i] > 0 else 0.0
        return x
    within_limits(gpk, GP_VMIN, GP_VMAX, tm0, op, f"{where}: TGOV1 initial valve position", ("VMIN", "VMAX"))
    gpk[GP_PREF] = tm0
    x[GV_LAG], x[GV_LL] = tm0, tm0
    return x


def governor_state_names(gtype: int, gpk: np.ndarray, mid: int) -> tuple[list[str], np.ndarray]:
    """Names (``<state>_G<machine>``) and linearisation mask of one governor's ``NS_GOV`` slots."""
    mask = np.zeros(NS_GOV, bool)
    if gtype == GT_IEEEG1:
        labels = IEEEG1_STATE_NAMES
        mask[[G1_P, *(s for i, s in enumerate((G1_L4, G1_L5, G1_L6, G1_L7)) if gpk[GP_T4 + i] > 0)]] = True
        mask[G1_LL] = gpk[GP_T1] > 0
    else:
        labels = STATE_NAMES
        mask[[GV_LAG, GV_LL]] = True
    return [f"{labels[s] if s < len(labels) else f'gov_unused{s}'}_G{mid}" for s in range(NS_GOV)], mask


def _check_units(case) -> None:
    """An IEEEG1's second machine is another machine, with no governor of its own and in no other unit."""
    if not case.has("ieeeg1"):
        return
    governed = {int(m) for t in FAMILY.tables if case.has(t) for m in case[t]["machine"]}
    second: set[int] = set()
    tb = case["ieeeg1"]
    for i in range(len(tb)):
        m, m2 = int(tb["machine"][i]), int(tb["syn2"][i])
        if not m2:
            continue
        if m2 == m or m2 in governed or m2 in second:
            raise CaseError(f"case {case.name!r}: table [ieeeg1] row {i} ({tb['id'][i]}): syn2 {m2} must be another "
                            "machine, without a governor of its own and in no other unit")  # fmt: skip
        second.add(m2)


_ON_MACHINE = {"machine": REF_MACHINE}
#: the family's declaration (:mod:`.family`); TGOV1N's dynamics are TGOV1's from a steady state (module docstring)
FAMILY = Family(
    "governor",
    NS_GOV,
    tables={
        "tgov1": TableSpec(TGOV1_SCHEMA, _ON_MACHINE, GT_TGOV1, governor_row),
        "tgov1n": TableSpec(dict(TGOV1_SCHEMA), _ON_MACHINE, GT_TGOV1, governor_row),
        "ieeeg1": TableSpec(IEEEG1_SCHEMA, _ON_MACHINE | {"syn2": REF_MACHINE + "?"}, GT_IEEEG1, ieeeg1_row),
    },
    one_per_machine="governor",
    check=_check_units,
    control=MachineControl(
        "gtype",
        "governor_params",
        NGP,
        MC_GOV,
        lambda code: code in (GT_TGOV1, GT_IEEEG1),
        derive,
        governor_steady_state,
        governor_state_names,
        MODEL_WIDTH,
    ),  # fmt: skip
    arrays=(
        ArraySpec("gtype", "i", "shared", 1, "each machine's governor code (GT_*, 0 none)"),
        ArraySpec("governor_params", "f", "system", 2, "governor parameters (ng, NGP), system base", columns=NGP),
    ),
)
