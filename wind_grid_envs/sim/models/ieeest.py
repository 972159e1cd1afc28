"""IEEEST: the IEEE standard power-system stabiliser as a device family (case table ``[ieeest]``).

Structure (IEEE Std 421.5-1992, the PSS1A-type stabiliser that PSS/E calls IEEEST; ANDES 2.0 ``IEEEST``, whose
reading of zero time constants this follows):

    u  = the MODE input (below)
    F1 = 1 / (1 + A1 s + A2 s^2)                       second-order low-pass filter
    F2 = (1 + A5 s + A6 s^2) / (1 + A3 s + A4 s^2)     second-order filter
    LL = (1 + T1 s)/(1 + T2 s) * (1 + T3 s)/(1 + T4 s)  two lead-lags
    Vss = clip( KS * T5 s / (1 + T6 s) * LL * F2 * F1 * u, LSMIN, LSMAX )
    Vs  = Vss if VCL < Vt < VCU else 0                 (VCU = 0 / VCL = 0: that bound is off)

MODE: 1 rotor speed deviation w - 1 (pu); 2 the bus frequency deviation f - 1 (pu) of a BusFreq device
(:mod:`.busfreq`; ``busf``, or the one on the sensed bus, which the case gets with the BusFreq defaults if it has
none, as ANDES adds one); 3 the machine's electrical torque on its own base (te Sb/Sn, pu); 4 its accelerating
power tm - tm0 (system base, as ANDES); 5 the bus voltage magnitude (pu). MODE 6 (dV/dt, which ANDES takes as a
finite difference over its step) is not implemented and is refused with a clear error.

A stage whose denominator time constants are all zero is a pass-through (ANDES ``zero_out``): F1 with A1 = A2 = 0,
F2 with A3 = A4 = 0, a lead-lag with T2 = 0 (resp. T4 = 0); with only its s^2 term zero a second-order stage is
first order. A pass-through with a nonzero numerator (an improper stage) is refused. T5 = 0 makes the washout a lag
1/(1 + T6 s) (ANDES ``WashoutOrLag``). Its unused states are masked out of the linearisation.

States (per device, ``NS_IEEEST`` = 7): F1's output and its derivative, F2's two states (x1 = s X, x2 = X with
X = u / (1 + A3 s + A4 s^2)), the two lead-lags' low-pass states, the washout's low-pass state.

The PSS is evaluated before the machines in :func:`..engine.kernel.derivs`: its output enters its machine's
exciter (the exciter's V_S input) through a per-machine scratch array.
"""

from __future__ import annotations

import numpy as np

from ..jit import njit
from .busfreq import busfreq_eval, busfreq_rows, default_busfreq
from .exciters import EP_VREF
from .family import REF_MACHINE, ArraySpec, Family, SystemField, TableSpec
from .governors import mech_torque
from .layout import F_BUSFREQ, MP_TM0, NS_IEEEST, NS_MACH, S_OMEGA, first_state
from .machines import genrou_eval
from .pss import PT_IEEEST
from .schema import FLOAT, INT, REQUIRED, CaseError

# state slots
IS_F1Y, IS_F1X, IS_F2X1, IS_F2X2, IS_LL1, IS_LL2, IS_WO = range(NS_IEEEST)
STATE_NAMES = ("ieeest_f1", "ieeest_f1_dot", "ieeest_f2_x1", "ieeest_f2_x2", "ieeest_ll1", "ieeest_ll2", "ieeest_wo")

# parameter columns (time constants in s, gains in pu); then the derived stage kinds and ratios
(IP_A1, IP_A2, IP_A3, IP_A4, IP_A5, IP_A6, IP_T1, IP_T2, IP_T3, IP_T4, IP_T5, IP_T6, IP_KS, IP_LSMAX, IP_LSMIN,
 IP_VCU, IP_VCL, IP_SNSB, IP_TM0) = range(19)  # fmt: skip
# stage kinds: 0 pass-through, 1 first order, 2 second order (F1, F2); lead-lag / washout on (1) or off (0)
IP_F1K, IP_F2K, IP_LL1K, IP_LL2K, IP_WOK = range(19, 24)
NIP = 24

# integer map per device: machine index, MODE, active-bus index of the voltage it sees, and for MODE 2 the index
# of its BusFreq device in that family (-1 otherwise)
IA_MACHINE, IA_MODE, IA_BUS, IA_BUSF = range(4)
NIA = 4
MODES = (1, 2, 3, 4, 5)
MODE_SPEED, MODE_FREQ, MODE_TE, MODE_PACC, MODE_V = 1, 2, 3, 4, 5


@njit
def ieeest_input(x, om, mode, te_sys, tm_sys, vmag, df, ipj):
    """The MODE input of one IEEEST (``om``: its machine's first state; ``te_sys``, ``tm_sys``: its machine's
    electrical and mechanical torque, system base; ``vmag``: the bus voltage magnitude; ``df``: its BusFreq's
    frequency deviation f - 1, pu)."""
    if mode == MODE_SPEED:
        return x[om + S_OMEGA] - 1.0
    if mode == MODE_FREQ:
        return df
    if mode == MODE_TE:
        return te_sys * ipj[IP_SNSB]
    if mode == MODE_PACC:
        return tm_sys - ipj[IP_TM0]
    return vmag


@njit
def ieeest_eval(x, o, ipj, u, vmag, dx):
    """Output Vs of one IEEEST (states at ``x[o:o + 7]``, parameters ``ipj``) for input ``u`` and bus voltage
    ``vmag``; its state derivatives into ``dx`` if ``dx`` has entries (module docstring)."""
    d = dx.shape[0] > 0
    if d:  # a bypassed stage's states keep a zero derivative (the work arrays are not zeroed)
        for i in range(NS_IEEEST):
            dx[o + i] = 0.0
    # F1: A2 y'' + A1 y' + y = u
    k = ipj[IP_F1K]
    if k == 2.0:
        y1 = x[o + IS_F1Y]
        if d:
            dx[o + IS_F1Y] = x[o + IS_F1X]
            dx[o + IS_F1X] = (u - y1 - ipj[IP_A1] * x[o + IS_F1X]) / ipj[IP_A2]
    elif k == 1.0:
        y1 = x[o + IS_F1Y]
        if d:
            dx[o + IS_F1Y] = (u - y1) / ipj[IP_A1]
    else:
        y1 = u
    # F2: X = y1 / (1 + A3 s + A4 s^2), y2 = (1 + A5 s + A6 s^2) X
    k = ipj[IP_F2K]
    if k == 2.0:
        x1 = x[o + IS_F2X1]
        x2 = x[o + IS_F2X2]
        acc = (y1 - x2 - ipj[IP_A3] * x1) / ipj[IP_A4]  # s^2 X
        y2 = ipj[IP_A6] * acc + ipj[IP_A5] * x1 + x2
        if d:
            dx[o + IS_F2X1] = acc
            dx[o + IS_F2X2] = x1
    elif k == 1.0:
        x2 = x[o + IS_F2X2]
        sx = (y1 - x2) / ipj[IP_A3]
        y2 = ipj[IP_A5] * sx + x2
        if d:
            dx[o + IS_F2X2] = sx
    else:
        y2 = y1
    # the two lead-lags
    if ipj[IP_LL1K] == 1.0:
        s1 = x[o + IS_LL1]
        y3 = ipj[IP_T1] / ipj[IP_T2] * (y2 - s1) + s1
        if d:
            dx[o + IS_LL1] = (y2 - s1) / ipj[IP_T2]
    else:
        y3 = y2
    if ipj[IP_LL2K] == 1.0:
        s2 = x[o + IS_LL2]
        y4 = ipj[IP_T3] / ipj[IP_T4] * (y3 - s2) + s2
        if d:
            dx[o + IS_LL2] = (y3 - s2) / ipj[IP_T4]
    else:
        y4 = y3
    vks = ipj[IP_KS] * y4
    # washout T5 s / (1 + T6 s) (T6 x' = u - x, y = T5 (u - x) / T6), or the lag 1 / (1 + T6 s) when T5 = 0
    w = x[o + IS_WO]
    if d:
        dx[o + IS_WO] = (vks - w) / ipj[IP_T6]
    y5 = ipj[IP_T5] * (vks - w) / ipj[IP_T6] if ipj[IP_WOK] == 1.0 else w
    vss = min(max(y5, ipj[IP_LSMIN]), ipj[IP_LSMAX])
    if ipj[IP_VCL] < vmag < ipj[IP_VCU]:
        return vss
    return 0.0


@njit
def ieeest_device(x, o, j, ieeest_a, ieeestp, mtype, gtype, mp, gp, gen_a, va, trig, buf, dx, fam, mctl, busfreq_a,
                  bfp):  # fmt: skip
    """Input u and output Vs of IEEEST ``j`` (its states at ``x[o:o + 7]``; ``ieeest_a``, ``ieeestp``: the
    family's maps and parameters) with the network solved (``va``, the machines' ``trig``); its derivatives into
    ``dx`` if ``dx`` has entries. MODE 2's frequency is its BusFreq's output (``busfreq_a``, ``busfreq_params``: that
    family's buses and parameters; :func:`.busfreq.busfreq_eval`, which writes no derivative here: the BusFreq
    pass does), MODE 3's electrical torque its machine's (:func:`.machines.genrou_eval`, which ``buf`` receives;
    it does not depend on the field voltage), MODE 4's mechanical torque its governor's (``fam``, ``mctl``: the
    family table and the machines' control map)."""
    k = ieeest_a[j, IA_MACHINE]
    om = k * NS_MACH
    mode = ieeest_a[j, IA_MODE]
    te = 0.0
    tm = 0.0
    df = 0.0
    if mode == MODE_FREQ:
        jf = ieeest_a[j, IA_BUSF]
        df = busfreq_eval(x, first_state(fam, F_BUSFREQ, jf), bfp[jf], va[busfreq_a[jf]], buf[:0])
    elif mode == MODE_TE:
        ng = gen_a.shape[0]
        genrou_eval(x, om, k, mtype[k], mp, va[gen_a[k]], 0.0, trig[k], trig[ng + k], buf)
        te = buf[4]
    elif mode == MODE_PACC:
        tm = mech_torque(x, om, k, mp, gtype, gp, fam, mctl)
    vmag = abs(va[ieeest_a[j, IA_BUS]])
    u = ieeest_input(x, om, mode, te, tm, vmag, df, ieeestp[j])
    return u, ieeest_eval(x, o, ieeestp[j], u, vmag, dx)


# -- case table and assembly ---------------------------------------------------------------------------------------
#: the case file's [ieeest] table (IEEE 421.5-1992 / PSS/E IEEEST; time constants in s, KS and the limits in pu)
TABLE_SCHEMA = {
    "id": (INT, REQUIRED, "any"),
    "machine": (INT, REQUIRED, "any"),
    "MODE": (INT, REQUIRED, "any"),
    "bus": (INT, 0, "any"),  # MODE 5: the bus whose voltage it measures (0: its machine's); also the VCU/VCL test
    "A1": (FLOAT, 0.0, "nonneg"),
    "A2": (FLOAT, 0.0, "nonneg"),  # s^2 (A2, A4, A6 multiply s^2)
    "A3": (FLOAT, 0.0, "nonneg"),
    "A4": (FLOAT, 0.0, "nonneg"),
    "A5": (FLOAT, 0.0, "nonneg"),
    "A6": (FLOAT, 0.0, "nonneg"),
    "T1": (FLOAT, 0.0, "nonneg"),
    "T2": (FLOAT, 0.0, "nonneg"),
    "T3": (FLOAT, 0.0, "nonneg"),
    "T4": (FLOAT, 0.0, "nonneg"),
    "T5": (FLOAT, REQUIRED, "nonneg"),
    "T6": (FLOAT, REQUIRED, "pos"),
    "KS": (FLOAT, REQUIRED, "any"),
    "LSMAX": (FLOAT, REQUIRED, "any"),
    "LSMIN": (FLOAT, REQUIRED, "any"),
    "VCU": (FLOAT, 0.0, "nonneg"),
    "VCL": (FLOAT, 0.0, "nonneg"),
    "busf": (INT, 0, "any"),  # MODE 2: the [busfreq] id it reads (0: the one on its bus, added if there is none)
}


#: a row's parameters in the PSS/E IEEEST order (its CONs; the table's own order after id, machine, MODE, bus)
PSSE_PARAMS = tuple(c for c in TABLE_SCHEMA if c not in ("id", "machine", "MODE", "bus", "busf"))


def _stage_kinds(r: dict, where: str) -> tuple[float, float, float, float, float]:
    """The kind of each stage from its time constants (module docstring); ``CaseError`` for an improper one."""

    def proper(ok: bool, what: str):
        if not ok:
            raise CaseError(f"{where}: {what} (an improper stage; ANDES and PSS/E need the denominator)")

    f1 = 2.0 if r["A2"] > 0 else (1.0 if r["A1"] > 0 else 0.0)
    if r["A4"] > 0:
        f2 = 2.0
    elif r["A3"] > 0:
        proper(r["A6"] == 0, "F2 has A6 > 0 with A4 = 0")
        f2 = 1.0
    else:
        proper(r["A5"] == 0 and r["A6"] == 0, "F2 has a numerator (A5, A6) with A3 = A4 = 0")
        f2 = 0.0
    proper(r["T2"] > 0 or r["T1"] == 0, "lead-lag 1 has T1 > 0 with T2 = 0")
    proper(r["T4"] > 0 or r["T3"] == 0, "lead-lag 2 has T3 > 0 with T4 = 0")
    return f1, f2, float(r["T2"] > 0), float(r["T4"] > 0), float(r["T5"] > 0)


def ieeest_arrays(case, machine_ids: list[int], machine_bus, sn_mva: dict, bus_pos: dict, busfreqs: list):
    """The [ieeest] rows in id order: (ids, integer maps (n, NIA), parameters (n, NIP), the BusFreq rows).
    ``busfreqs``: the case's BusFreq rows (:func:`.busfreq.busfreq_rows`). In the maps the bus is a bus position
    until the system maps it, and a MODE-2 device's BusFreq is its index in the returned rows (-1 for other MODEs):
    ``busf``'s, or the one on its sensed bus; if there is none there, a row with the default filters is appended
    (ANDES adds one too), its id after the others'. ``sn_mva``: each machine id's rating (for MODE 3's base)."""
    busfreqs = list(busfreqs)
    n_case = len(busfreqs)  # ``busf`` names one of the case's own
    if not case.has("ieeest"):
        return [], np.zeros((0, NIA), np.int64), np.zeros((0, NIP)), busfreqs
    tb = case["ieeest"]
    order = np.argsort(np.asarray(tb["id"]), kind="stable")
    ids, ia, ip = [], np.zeros((len(tb), NIA), np.int64), np.zeros((len(tb), NIP))
    seen = set()  # machine indices with a stabiliser
    for n, i in enumerate(order):
        r = tb.row(int(i))
        where = f"case {case.name!r}: ieeest {int(r['id'])}"
        mid = int(r["machine"])  # an existing machine: synchronous.machine_parameters checked every control's
        mode = int(r["MODE"])
        if mode not in MODES:
            raise CaseError(f"{where}: MODE {mode} is not supported (1 speed, 2 bus frequency, 3 electrical torque, "
                            "4 accelerating power, 5 bus voltage; 6, dV/dt, is not implemented)")  # fmt: skip
        k = machine_ids.index(mid)
        bus = int(r["bus"])
        if bus and bus not in bus_pos:
            raise CaseError(f"{where}: bus {bus} does not exist")
        ids.append(int(r["id"]))
        sensed = bus_pos[bus] if bus else machine_bus[k]
        jf = -1
        if mode == MODE_FREQ:
            busf = int(r["busf"])
            if busf:
                jf = next((q for q in range(n_case) if busfreqs[q][0] == busf), -1)
                if jf < 0:
                    raise CaseError(f"{where}: busf {busf} is not a [busfreq] id")
            else:
                jf = next((q for q, f in enumerate(busfreqs) if f[1] == sensed), -1)
                if jf < 0:
                    busfreqs.append(default_busfreq(max([f[0] for f in busfreqs] + [0]) + 1, sensed))
                    jf = len(busfreqs) - 1
        ia[n] = (k, mode, sensed, jf)
        for col, c in (("A1", IP_A1), ("A2", IP_A2), ("A3", IP_A3), ("A4", IP_A4), ("A5", IP_A5), ("A6", IP_A6),
                       ("T1", IP_T1), ("T2", IP_T2), ("T3", IP_T3), ("T4", IP_T4), ("T5", IP_T5), ("T6", IP_T6),
                       ("KS", IP_KS), ("LSMAX", IP_LSMAX), ("LSMIN", IP_LSMIN)):  # fmt: skip
            ip[n, c] = r[col]
        ip[n, IP_VCU] = r["VCU"] if r["VCU"] != 0 else 999.0  # ANDES: a zero bound is off
        ip[n, IP_VCL] = r["VCL"] if r["VCL"] != 0 else -999.0
        ip[n, IP_SNSB] = case.base_mva / sn_mva[mid]
        ip[n, IP_F1K], ip[n, IP_F2K], ip[n, IP_LL1K], ip[n, IP_LL2K], ip[n, IP_WOK] = _stage_kinds(r, where)
        if k in seen:
            raise CaseError(f"{where}: machine {mid} has two IEEEST stabilisers")
        seen.add(k)
    return ids, ia, ip, busfreqs


def ieeest_steady_state(ipj: np.ndarray, u0: float) -> tuple[np.ndarray, np.ndarray]:
    """States (NS_IEEEST,) at the steady state with input ``u0`` (every stage's output equals its input, the
    washout's is 0) and which of them are used."""
    x = np.zeros(NS_IEEEST)
    used = np.zeros(NS_IEEEST, bool)
    if ipj[IP_F1K] >= 1:
        x[IS_F1Y], used[IS_F1Y] = u0, True
        used[IS_F1X] = ipj[IP_F1K] == 2
    if ipj[IP_F2K] >= 1:
        x[IS_F2X2], used[IS_F2X2] = u0, True
        used[IS_F2X1] = ipj[IP_F2K] == 2
    if ipj[IP_LL1K]:
        x[IS_LL1], used[IS_LL1] = u0, True
    if ipj[IP_LL2K]:
        x[IS_LL2], used[IS_LL2] = u0, True
    x[IS_WO], used[IS_WO] = ipj[IP_KS] * u0, True
    return x, used


#: the family's declaration (:mod:`.family`): a row marks its machine's PSS code as IEEEST (``System.ptype``), and
#: a machine has one PSS, of this family or the lead-lag one ("PSS")
def _assembly_buses(ctx) -> None:
    """``build_system``'s step (:attr:`.family.Family.buses`): the stabilisers' maps and parameters
    (:func:`ieeest_arrays`, which adds a MODE-2 device's BusFreq to ``ctx.busfreq_rows`` for the BusFreq
    family's step); their sensed buses are active."""
    ms = ctx.machines
    sn_mva = {int(r[0]): float(r[2]["sn_mva"]) for r in ms.rows}
    rows = busfreq_rows(ctx.case, ctx.bus_pos)
    ids, ia, ip, ctx.busfreq_rows = ieeest_arrays(ctx.case, ms.ids, ms.machine_bus, sn_mva, ctx.bus_pos, rows)
    ctx.arrays.update(ieeest_ids=ids, ieeest_a=ia, ieeestp=ip)
    ctx.need_buses(ia[:, IA_BUS])


def _assembly_states(ctx) -> None:
    """Each stabiliser's sensed bus as an active-bus position, its states at its input's steady-state value; a PSS
    whose steady-state output is not zero (a lag in place of the washout) has it taken off its exciter's
    reference, so the machine's operating point holds."""
    ms, ia, ip = ctx.machines, ctx.arrays["ieeest_a"], ctx.arrays["ieeestp"]
    ia[:, IA_BUS] = ctx.active_index(ia[:, IA_BUS])
    for j, pid in enumerate(ctx.arrays["ieeest_ids"]):
        k, mode, ab = (int(ia[j, c]) for c in (IA_MACHINE, IA_MODE, IA_BUS))
        ipj = ip[j]
        ipj[IP_TM0] = ms.machine_params[k, MP_TM0]
        if mode == MODE_TE:
            u0 = ms.machine_params[k, MP_TM0] * ipj[IP_SNSB]  # te = tm at the steady state
        elif mode == MODE_V:
            u0 = float(abs(ctx.pf.v[ctx.active[ab]]))
        else:
            u0 = 0.0
        xs, used = ieeest_steady_state(ipj, u0)
        if not ipj[IP_WOK]:
            vs0 = min(max(xs[IS_WO], ipj[IP_LSMIN]), ipj[IP_LSMAX])
            ms.exciter_params[k, EP_VREF] -= vs0
        ctx.add_states(xs, [f"{n}_PSS{pid}" for n in STATE_NAMES], used)


FAMILY = Family(
    "ieeest",
    NS_IEEEST,
    tables={"ieeest": TableSpec(TABLE_SCHEMA, {"machine": REF_MACHINE}, marks=("ptype", PT_IEEEST))},
    one_per_machine="PSS",
    buses=_assembly_buses,
    states=_assembly_states,
    arrays=(
        ArraySpec(
            "ieeest_a", "i", "shared", 2, "each IEEEST's machine, MODE, active bus and BusFreq (n, NIA)", columns=NIA
        ),  # fmt: skip
        ArraySpec("ieeestp", "f", "system", 2, "IEEEST parameters (n, NIP)", columns=NIP),
    ),
    fields=(SystemField("ieeest_ids", list, "the stabilisers' case ids"),),
)
