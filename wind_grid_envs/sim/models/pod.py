"""POD: a power-oscillation damper as a compiled device on a converter's supplementary input (case table
``[pod_leadlag]``).

Structure: the lead-lag stabiliser of Kundur (1994) section 12.5 / Example 12.6 (the machine PSS of
:mod:`wind_grid_envs.sim.models.pss`), on a measured deviation instead of the rotor speed:

    y = clip( K * sTW/(1 + sTW) * (1 + sT1)/(1 + sT2) * (1 + sT3)/(1 + sT4) * (u - u0), -limit, +limit )

with the gain first, then the washout and the two lead-lags (states ``pod_w``, ``pod_ll1``, ``pod_ll2``, each
stage's low-pass state, as the PSS; a stage with T_num = T_den = 0 is bypassed and its state masked). ``u0`` is
the input at the pre-disturbance steady state, so every state starts at 0 (washout output 0). ``y`` adds to the
target's supplementary input: the farm's Delta Q_ref (pu of the farm rating, added to Qs0) or the STATCOM's
Delta V_ref (pu, added to Vs0), on top of whatever the env or :meth:`Simulation.set_inputs` applies. Several
PODs onto one input add, each limited on its own (as ``agents.POD``'s channels).

Inputs (``input`` column) and their units, the units of ``agents.POD``'s observation signals, so its settings
(``agents/pod_settings.toml``) carry over unchanged (gain K in pu of the output per pu of the input):

| input | signal | unit |
|---|---|---|
| ``p_tie`` | tie power from area ``tie_from_area``, at the from-area end (the envs' P12) | pu on ``input_base_mva`` |
| ``v_bus`` | voltage magnitude of bus ``input_id`` | pu |
| ``p_farm`` | electrical active power of farm ``input_id`` (stator + grid side) | pu of the farm rating |

The tie power is computed inside the derivative function from the bus voltages at the circuit ends (the measured
buses are made "active" buses, solved with the machines) and the circuit's pi-model admittances,
P = Re(V_m conj(y_mm V_m + y_mo V_o)); a circuit out of service in a topology (a trip) drops out of the sum.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..jit import njit
from .dfig import dfig_eval
from .family import ArraySpec, Family, SystemField, TableSpec
from .layout import (
    DS_PE,
    NDP,
    NPODA,
    NPODP,
    NS_DFIG,
    NS_POD,
    PA_IN,
    PA_IN_IDX,
    PA_NTIE,
    PA_OUT,
    PA_OUT_IDX,
    PA_TIE0,
    PD_IT2,
    PD_IT4,
    PD_ITW,
    PD_K,
    PD_LIMIT,
    PD_R12,
    PD_R34,
    PD_SCALE,
    PD_T1,
    PD_T2,
    PD_T3,
    PD_T4,
    PD_TIE0,
    PD_TW,
    PD_U0,
    PI_FARM_P,
    PI_TIE_P,
    PI_VBUS,
    PO_FARM_DQ,
    PO_STATCOM_DV,
    POD_MAX_TIE,
    POD_STATE_NAMES,
    S_POD_L1,
    S_POD_L2,
    S_POD_W,
)
from .schema import FLOAT, INT, REQUIRED, STR, CaseError

if TYPE_CHECKING:
    from ..case import Case

TABLE = "pod_leadlag"
#: input names of the case table -> kind
INPUTS = {"p_tie": PI_TIE_P, "v_bus": PI_VBUS, "p_farm": PI_FARM_P}
#: output names of the case table -> target kind
OUTPUTS = {"dq_ref": PO_FARM_DQ, "dv_ref": PO_STATCOM_DV}


# -- compiled ---------------------------------------------------------------------------------------------------
@njit
def pod_input(x, va, i, pod_a, podp, dp, dfig_a, o_dfig, buf, nodx):
    """Input signal of POD ``i`` in its units (see the module table), before subtracting u0.

    ``va``: active-bus voltages of the network solution at ``x``; ``podp``: the POD parameters of the network
    in force (n_pod, NPODP); ``o_dfig``: the farms' first state (the family table's); ``buf``/``nodx``: a signal
    buffer and an empty derivative array for the farm."""
    kind = pod_a[i, PA_IN]
    if kind == PI_TIE_P:
        p = 0.0
        for c in range(pod_a[i, PA_NTIE]):
            vm = va[pod_a[i, PA_TIE0 + 2 * c]]
            vo = va[pod_a[i, PA_TIE0 + 2 * c + 1]]
            q = PD_TIE0 + 4 * c
            i_m = complex(podp[i, q], podp[i, q + 1]) * vm + complex(podp[i, q + 2], podp[i, q + 3]) * vo
            p += (vm * i_m.conjugate()).real
        return p * podp[i, PD_SCALE]
    if kind == PI_VBUS:
        return abs(va[pod_a[i, PA_IN_IDX]])
    j = pod_a[i, PA_IN_IDX]
    dfig_eval(x, o_dfig + j * NS_DFIG, j, dp, va[dfig_a[j]], nodx, buf, 0.0)
    return buf[DS_PE]


@njit
def pod_eval(x, o, i, podp, u, dx):
    """Output of POD ``i`` (states at ``x[o:o + 3]``) for input deviation ``u``, limited; its state derivatives
    into ``dx`` if ``dx`` has entries. Gain, washout, two lead-lags (Kundur 1994, Example 12.6), as the PSS."""
    y1 = podp[i, PD_K] * u - x[o + S_POD_W]
    y2 = podp[i, PD_R12] * (y1 - x[o + S_POD_L1]) + x[o + S_POD_L1]
    y3 = podp[i, PD_R34] * (y2 - x[o + S_POD_L2]) + x[o + S_POD_L2]
    if dx.shape[0] > 0:
        dx[o + S_POD_W] = y1 * podp[i, PD_ITW]
        dx[o + S_POD_L1] = (y1 - x[o + S_POD_L1]) * podp[i, PD_IT2]
        dx[o + S_POD_L2] = (y2 - x[o + S_POD_L2]) * podp[i, PD_IT4]
    lim = podp[i, PD_LIMIT]
    return min(max(y3, -lim), lim)


@njit
def pod_inputs(x, va, pod_a, podp, dp, dfig_a, o_dfig):
    """Every POD's input (before subtracting u0) at state ``x`` with active-bus voltages ``va`` (``o_dfig``: the
    farms' first state)."""
    out = np.empty(pod_a.shape[0])
    buf = np.empty(16)
    nodx = np.empty(0)
    for i in range(pod_a.shape[0]):
        out[i] = pod_input(x, va, i, pod_a, podp, dp, dfig_a, o_dfig, buf, nodx)
    return out


# -- case table and assembly ---------------------------------------------------------------------------------------
#: the case file's [pod_leadlag] table: the PSS structure of Kundur (1994) Example 12.6 on a
#: measured deviation; K in pu of the output per pu of the input, limit in pu of the output
TABLE_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "input": (STR, REQUIRED, "any"),  # p_tie, v_bus, p_farm
    "input_id": (INT, 0, "any"),  # bus id (v_bus), farm id (p_farm), 0 (p_tie)
    "input_base_mva": (FLOAT, 0.0, "nonneg"),  # power base of a p_tie input; 0 for the others
    "output": (STR, REQUIRED, "any"),  # dq_ref (a farm's), dv_ref (a STATCOM's)
    "output_id": (INT, REQUIRED, "any"),
    "K": (FLOAT, REQUIRED, "any"),
    "TW": (FLOAT, REQUIRED, "pos"),
    "T1": (FLOAT, REQUIRED, "nonneg"),
    "T2": (FLOAT, REQUIRED, "nonneg"),
    "T3": (FLOAT, REQUIRED, "nonneg"),
    "T4": (FLOAT, REQUIRED, "nonneg"),
    "limit_pu": (FLOAT, REQUIRED, "pos"),
}


def check_table(case: Case) -> None:
    """Reference and consistency checks of ``[pod_leadlag]`` (types and signs are the schema's); every error
    names the row and the column."""
    if not case.has(TABLE):
        return
    tb = case[TABLE]
    bus_ids = set(case["bus"]["id"].tolist())
    farm_ids = set(case["dfig"]["id"].tolist()) if case.has("dfig") else set()
    stat_ids = set(case["statcom"]["id"].tolist()) if case.has("statcom") else set()
    for i in range(len(tb)):
        r = tb.row(i)

        def err(col, msg, i=i, r=r):
            return CaseError(f"case {case.name!r}: table [{TABLE}] row {i} ({r['id']}) column {col!r}: {msg}")

        if r["input"] not in INPUTS:
            raise err("input", f"unknown input signal {r['input']!r}; known: {sorted(INPUTS)}")
        if r["output"] not in OUTPUTS:
            raise err("output", f"unknown output {r['output']!r}; known: {sorted(OUTPUTS)}")
        if r["input"] == "p_tie":
            if not r["input_base_mva"] > 0:
                raise err("input_base_mva", "a p_tie input needs its power base (MVA) > 0")
            if r["input_id"] != 0:
                raise err("input_id", "not used by a p_tie input (the tie is the case's); leave it 0")
        else:
            if r["input_base_mva"] != 0:
                raise err("input_base_mva", f"used by p_tie inputs only (a {r['input']} input has its own unit)")
            ids, what = (bus_ids, "bus") if r["input"] == "v_bus" else (farm_ids, "[dfig] farm")
            if int(r["input_id"]) not in ids:
                raise err("input_id", f"{r['input_id']} is not a {what} id")
        ids, what = (farm_ids, "[dfig] farm") if r["output"] == "dq_ref" else (stat_ids, "[statcom]")
        if int(r["output_id"]) not in ids:
            raise err("output_id", f"{r['output_id']} is not a {what} id")
        for tn, td in (("T1", "T2"), ("T3", "T4")):
            if r[td] == 0 and r[tn] != 0:
                raise err(td, f"must be > 0 for a lead-lag ({tn} = {r[tn]}); {tn} = {td} = 0 bypasses the stage")


def pod_buses(case: Case, bus_pos: dict, branches, tie: list[int]) -> list[int]:
    """Bus positions the PODs measure (they must be active buses): the tie circuits' ends, the v_bus buses."""
    if not case.has(TABLE):
        return []
    out: list[int] = []
    tb = case[TABLE]
    for i in range(len(tb)):
        if tb["input"][i] == "p_tie":
            for k in tie:
                out += [int(branches.f[k]), int(branches.t[k])]
        elif tb["input"][i] == "v_bus":
            out.append(bus_pos[int(tb["input_id"][i])])
    return out


def pod_arrays(case: Case, active: list[int], dfig_ids: list[int], statcom_ids: list[int], dfig_a: np.ndarray,
               branches, tie: list[int]) -> tuple:  # fmt: skip
    """(ids, pod_a (n_pod, NPODA) int64, podp (n_pod, NPODP) with every circuit as in the case file, tie
    (n_pod, POD_MAX_TIE) branch index of each tie term, -1 for none). u0 (``PD_U0``) is filled by the system build."""
    n = len(case[TABLE]) if case.has(TABLE) else 0
    pod_a = np.zeros((n, NPODA), np.int64)
    podp = np.zeros((n, NPODP))
    tie_k = np.full((n, POD_MAX_TIE), -1, np.int64)
    if n == 0:
        return [], pod_a, podp, tie_k
    tb = case[TABLE]
    fa = int(case.header.get("tie_from_area", 1))
    area = case["bus"]["area"]
    bus_pos = {int(b): i for i, b in enumerate(case["bus"]["id"])}
    for i in range(n):
        r = tb.row(i)
        where = f"case {case.name!r}: table [{TABLE}] row {i} ({r['id']})"
        kind = INPUTS[r["input"]]
        pod_a[i, PA_IN] = kind
        if kind == PI_TIE_P:
            if not tie:
                raise CaseError(f"{where} column 'input': p_tie, but the case has no tie circuits between areas")
            if len(tie) > POD_MAX_TIE:
                raise CaseError(f"{where} column 'input': p_tie sums at most {POD_MAX_TIE} tie circuits, the case "
                                f"has {len(tie)}")  # fmt: skip
            pod_a[i, PA_NTIE] = len(tie)
            for c, k in enumerate(tie):
                from_in_a = area[branches.f[k]] == fa
                m, other = (branches.f[k], branches.t[k]) if from_in_a else (branches.t[k], branches.f[k])
                pod_a[i, PA_TIE0 + 2 * c] = active.index(int(m))
                pod_a[i, PA_TIE0 + 2 * c + 1] = active.index(int(other))
                y_mm, y_mo = (branches.yff[k], branches.yft[k]) if from_in_a else (branches.ytt[k], branches.ytf[k])
                q = PD_TIE0 + 4 * c
                podp[i, q : q + 4] = y_mm.real, y_mm.imag, y_mo.real, y_mo.imag
                tie_k[i, c] = k
            podp[i, PD_SCALE] = case.base_mva / r["input_base_mva"]
        elif kind == PI_VBUS:
            pod_a[i, PA_IN_IDX] = active.index(bus_pos[int(r["input_id"])])
            podp[i, PD_SCALE] = 1.0
        else:
            pod_a[i, PA_IN_IDX] = dfig_ids.index(int(r["input_id"]))
            podp[i, PD_SCALE] = 1.0
        pod_a[i, PA_OUT] = OUTPUTS[r["output"]]
        pod_a[i, PA_OUT_IDX] = (dfig_ids if r["output"] == "dq_ref" else statcom_ids).index(int(r["output_id"]))
        podp[i, PD_K], podp[i, PD_TW], podp[i, PD_LIMIT] = r["K"], r["TW"], r["limit_pu"]
        podp[i, PD_T1], podp[i, PD_T2], podp[i, PD_T3], podp[i, PD_T4] = r["T1"], r["T2"], r["T3"], r["T4"]
    derive(podp)
    with_tie = topology_params(podp, tie_k, branches.in_service.astype(bool))
    return [int(v) for v in tb["id"]], pod_a, with_tie, tie_k


def derive(podp: np.ndarray) -> None:
    """Fill the derived columns (1/TW, 1/T2, 1/T4, T1/T2, T3/T4; a bypassed stage gets 0 and 1) in place."""
    podp[..., PD_ITW] = 1.0 / podp[..., PD_TW]
    for tn, td, it, r in ((PD_T1, PD_T2, PD_IT2, PD_R12), (PD_T3, PD_T4, PD_IT4, PD_R34)):
        den = podp[..., td]
        on = den > 0
        podp[..., it] = np.divide(1.0, den, out=np.zeros_like(den), where=on)
        podp[..., r] = np.where(on, np.divide(podp[..., tn], den, out=np.ones_like(den), where=on), 1.0)


def topology_params(podp: np.ndarray, tie_k: np.ndarray, branch_on: np.ndarray) -> np.ndarray:
    """``podp`` for one network: the admittances of tie circuits that are out (``branch_on`` False) zeroed."""
    out = podp.copy()
    for i in range(tie_k.shape[0]):
        for c in range(tie_k.shape[1]):
            k = tie_k[i, c]
            if k >= 0 and not branch_on[k]:
                out[i, PD_TIE0 + 4 * c : PD_TIE0 + 4 * c + 4] = 0.0
    return out


def uses_stage(podp_row: np.ndarray) -> tuple[bool, bool]:
    """Whether the first and the second lead-lag stage are in use (not bypassed)."""
    return bool(podp_row[PD_T2] > 0), bool(podp_row[PD_T4] > 0)


__all__ = ["INPUTS", "OUTPUTS", "TABLE", "check_table", "derive", "pod_arrays", "pod_buses", "pod_eval",
           "pod_input", "pod_inputs", "topology_params", "uses_stage", "PD_U0"]  # fmt: skip


def _assembly_buses(ctx) -> None:
    """``build_system``'s step (:attr:`.family.Family.buses`): the buses the PODs measure are active."""
    ctx.need_buses(pod_buses(ctx.case, ctx.bus_pos, ctx.pf.branches, ctx.tie))


def _assembly_states(ctx) -> None:
    """The PODs' maps and parameters (:func:`pod_arrays`) and their states (washout output 0 at the steady
    state; a bypassed stage's state stays 0, unused)."""
    a = ctx.arrays
    ids, pod_a, podp, pod_tie = pod_arrays(ctx.case, ctx.active, a["dfig_ids"], a["statcom_ids"], a["dfig_a"],
                                           ctx.pf.branches, ctx.tie)  # fmt: skip
    a.update(pod_ids=ids, pod_a=pod_a, podp=podp, pod_tie=pod_tie)
    for i, pid in enumerate(ids):
        ll1, ll2 = uses_stage(podp[i])
        ctx.add_states(np.zeros(NS_POD), [f"{n}_P{pid}" for n in POD_STATE_NAMES], np.array([True, ll1, ll2]))


def _assembly_finish(system, ctx) -> None:
    """Each POD's input at the steady state (``PD_U0``), from the network solved at x0."""
    if not system.pod_ids:
        return
    va = system.network_solution(system.x0)
    nd = len(system.dfig_ids)
    system.podp[:, PD_U0] = pod_inputs(system.x0, va, system.pod_a, system.podp,
                                       np.ascontiguousarray(system.dfig_params.reshape(nd, NDP)), system.dfig_a,
                                       system.dfig_offset(0))  # fmt: skip


#: the family's declaration (:mod:`.family`); its input and output ids name buses, farms or STATCOMs by the row's
#: kinds, so :func:`check_table` checks them
FAMILY = Family(
    "pod",
    NS_POD,
    tables={TABLE: TableSpec(TABLE_SCHEMA)},
    check=check_table,
    buses=_assembly_buses,
    states=_assembly_states,
    finish=_assembly_finish,
    arrays=(
        ArraySpec("pod_a", "i", "shared", 2, "each POD's input and output map (n_pod, NPODA; PA_*)", columns=NPODA),
        ArraySpec(
            "podp",
            "f",
            "network",
            3,
            "POD parameters per network (n_topology, n_pod, NPODP; System.podp: the pre-disturbance network's)",
            columns=NPODP,
        ),  # fmt: skip
    ),
    fields=(
        SystemField("pod_ids", list, "the PODs' case ids"),
        SystemField("pod_tie", lambda: np.zeros((0, POD_MAX_TIE), np.int64), "each POD tie term's branch (-1 none)"),
    ),
)
