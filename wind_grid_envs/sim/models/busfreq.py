"""BusFreq: bus frequency measurement as a device family (case table ``[busfreq]``).

As ANDES 2.0 ``BusFreq`` (the usual RMS-simulator estimate, e.g. PSS/E's FRQTPA-like angle washout): the bus
voltage angle theta (rad, in the synchronous frame) through a low-pass filter and a washout that differentiates it,

    L  = (theta - theta0) / (1 + Tf s)
    df = 1/w_n * s / (1 + Tw s) * L        (pu of the nominal frequency; w_n = 2 pi f_n)
    f  = 1 + df

with states L and the washout's low-pass state (both 0 at the steady state). Tf = 0 makes L the angle itself.
The angle is unwrapped against L (its branch nearest the filter state), so it stays continuous through many turns
(a long frequency excursion). It feeds no other device: it is a measurement, read by the envs and the CLI.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from .family import REF_BUS, ArraySpec, Family, SystemField, TableSpec
from .layout import NS_BUSFREQ
from .schema import FLOAT, INT, REQUIRED, CaseError

BF_L, BF_W = range(NS_BUSFREQ)
STATE_NAMES = ("busfreq_lag", "busfreq_wo")
# parameters: Tf, Tw (s), 1/w_n (s/rad), the steady-state angle theta0 (rad)
BP_TF, BP_TW, BP_IWN, BP_A0 = range(4)
NBP = 4


@njit
def busfreq_eval(x, o, bpj, v, dx):
    """Frequency deviation df (pu) of one BusFreq (states ``x[o:o + 2]``) at bus voltage ``v`` (complex); its
    state derivatives into ``dx`` if ``dx`` has entries."""
    lag = x[o + BF_L]
    u = math.atan2(v.imag, v.real) - bpj[BP_A0]
    u -= 2.0 * math.pi * math.floor((u - lag + math.pi) / (2.0 * math.pi))  # the branch nearest the filter state
    if bpj[BP_TF] > 0.0:
        if dx.shape[0] > 0:
            dx[o + BF_L] = (u - lag) / bpj[BP_TF]
    else:
        lag = u
        if dx.shape[0] > 0:
            dx[o + BF_L] = 0.0
    w = x[o + BF_W]
    if dx.shape[0] > 0:
        dx[o + BF_W] = (lag - w) / bpj[BP_TW]
    return bpj[BP_IWN] * (lag - w) / bpj[BP_TW]


#: the case file's [busfreq] table
TABLE_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "bus": (INT, REQUIRED, "any"),
    "Tf": (FLOAT, 0.02, "nonneg"),
    "Tw": (FLOAT, 0.1, "pos"),
}


def busfreq_rows(case, bus_pos: dict) -> list[tuple[int, int, float, float]]:
    """The [busfreq] rows in id order: (id, bus position, Tf, Tw)."""
    if not case.has("busfreq"):
        return []
    tb = case["busfreq"]
    rows = []
    for i in np.argsort(np.asarray(tb["id"]), kind="stable"):
        r = tb.row(int(i))
        if int(r["bus"]) not in bus_pos:
            raise CaseError(f"case {case.name!r}: busfreq {int(r['id'])}: bus {int(r['bus'])} does not exist")
        rows.append((int(r["id"]), bus_pos[int(r["bus"])], float(r["Tf"]), float(r["Tw"])))
    return rows


def default_busfreq(fid: int, pos: int) -> tuple[int, int, float, float]:
    """A BusFreq row with the table's default filters (ANDES's), as :func:`busfreq_rows` gives them."""
    return (int(fid), int(pos), TABLE_SCHEMA["Tf"][1], TABLE_SCHEMA["Tw"][1])


def busfreq_arrays(case, rows, pf_v: np.ndarray):
    """(ids, bus positions, parameters (n, NBP)) of the BusFreq ``rows`` (:func:`busfreq_rows`, plus the ones a
    MODE-2 IEEEST adds: :func:`.ieeest.ieeest_arrays`) at the power flow's angles."""
    iwn = 1.0 / (2.0 * math.pi * case.freq_hz)
    bp = np.array([(tf, tw, iwn, float(np.angle(pf_v[b]))) for _, b, tf, tw in rows]).reshape(len(rows), NBP)
    return [r[0] for r in rows], [r[1] for r in rows], bp


def busfreq_state_mask(bpj: np.ndarray) -> np.ndarray:
    """Which of its two states a BusFreq uses (the lag only with Tf > 0)."""
    return np.array([bpj[BP_TF] > 0, True])


def _assembly_buses(ctx) -> None:
    """``build_system``'s step (:attr:`.family.Family.buses`): the BusFreq rows (the case's, and those a MODE-2
    IEEEST added before, ``ctx.busfreq_rows``: IEEEST comes first in the registry), their parameters at the power
    flow's angles; their buses are active."""
    rows = ctx.busfreq_rows if ctx.busfreq_rows is not None else busfreq_rows(ctx.case, ctx.bus_pos)
    ids, buses, bfp = busfreq_arrays(ctx.case, rows, ctx.pf.v)
    ctx.arrays.update(busfreq_ids=ids, busfreq_params=bfp)
    ctx.busfreq_bus = buses
    ctx.need_buses(buses)


def _assembly_states(ctx) -> None:
    """The BusFreqs' active-bus positions and their initial states (zero: no frequency deviation)."""
    ctx.arrays["busfreq_a"] = ctx.active_index(ctx.busfreq_bus)
    for j, fid in enumerate(ctx.arrays["busfreq_ids"]):
        ctx.add_states(np.zeros(NS_BUSFREQ), [f"{n}_F{fid}" for n in STATE_NAMES],
                       busfreq_state_mask(ctx.arrays["busfreq_params"][j]))  # fmt: skip


#: the family's declaration (:mod:`.family`)
FAMILY = Family(
    "busfreq",
    NS_BUSFREQ,
    tables={"busfreq": TableSpec(TABLE_SCHEMA, {"bus": REF_BUS})},
    buses=_assembly_buses,
    states=_assembly_states,
    arrays=(
        ArraySpec("busfreq_a", "i", "shared", 1, "each BusFreq's active-bus position"),
        ArraySpec("busfreq_params", "f", "system", 2, "BusFreq parameters (n, NBP)", columns=NBP),
    ),
    fields=(SystemField("busfreq_ids", list, "the BusFreqs' case ids (the case's, then those MODE-2 IEEESTs add)"),),
)
