"""Assembly of a case into engine arrays, and the steady-state initialisation from the power flow.

``build_system`` runs named steps: the converters' tables and the power flow with their set-points
(:mod:`.models.converter_tables`), the synchronous machines and their controls (:mod:`.models.synchronous`), the
loads and the tie; then every device family's own steps in registry order (:class:`Assembly`: its tables and
buses, the active buses, its maps, parameters and initial states, and what needs the assembled system); the base
network and a check that the initial state is an equilibrium.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, make_dataclass

import numpy as np

from .case import Case, CaseError, load_case
from .engine import kernel
from .engine.arena import pack_system
from .models import machines
from .models import pod as pod_model
from .models.converter_tables import device_tables
from .models.dfig import cp_optimum, dfig_steady_state
from .models.layout import (
    DP_C1,
    DP_C6,
    DP_KOPT,
    DP_OMB_R,
    DP_PMAX,
    DP_QREF,
    DP_SRATIO,
    DP_VW,
    DP_YIM,
    DP_YRE,
    DS_PE,
    DS_QE,
    F_BUSFREQ,
    F_DFIG,
    F_EXCITER,
    F_GOVERNOR,
    F_IEEEST,
    F_MACHINE,
    F_POD,
    F_PSS,
    F_STATCOM,
    F_WECC,
    LP_PI,
    LP_PP,
    LP_QI,
    LP_QP,
    LP_V0,
    LP_VBRK,
    MC_EXC,
    MC_GOV,
    MC_PSS,
    NLP,
    SP_DROOP,
    SP_SRATIO,
    SP_VREF0,
    first_state,
)
from .models.registry import FAMILIES, family_table
from .models.statcom import statcom_steady_state
from .models.synchronous import (
    InitError,
    MachineSet,
    control_widths,
    machine_parameters,
    machine_state_names,
    machine_steady_state,
)
from .network.events import compile_events
from .network.network import Branches, bus_positions, inverse_columns
from .network.powerflow import PowerFlowResult, solve_power_flow


@dataclass(kw_only=True)
class SystemCore:
    """What every system has, whatever its families: the case, its power flow and network, the machines' ids and
    buses, the active buses, the loads, the base network, the initial state. :class:`System` adds each device
    family's fields from its declaration."""

    case: Case
    pf: PowerFlowResult
    branches: Branches
    bus_ids: list[int]
    bus_pos: dict[int, int]
    machine_ids: list[int]
    machine_bus: np.ndarray  # bus position of each machine
    active_bus: np.ndarray  # bus positions
    nl_a: np.ndarray  # active-bus index of each voltage-dependent load
    nlp: np.ndarray  # their parameters (n, layout.NLP)
    y_base: np.ndarray  # dynamic Y (branches + shunts + impedance loads + machine Norton admittances)
    x0: np.ndarray
    va0: np.ndarray
    state_names: list[str] = field(default_factory=list)
    state_mask: np.ndarray | None = None
    tie_branches: list[int] = field(default_factory=list)

    def pod_params(self, branch_on: np.ndarray) -> np.ndarray:
        """The POD parameters (n_pod, NPODP) in a network with branch statuses ``branch_on`` (a circuit that is
        out drops out of a tie-power input)."""
        return pod_model.topology_params(self.podp, self.pod_tie, np.asarray(branch_on, bool))

    @property
    def scenario_events(self) -> list:
        """The disturbance the case file declares ([event] table): the paper's scenario for the wind cases."""
        from .network.events import events_from_case

        return events_from_case(self.case)

    @property
    def fam(self) -> np.ndarray:
        """The family table (:func:`.models.layout.family_table`): each device family's count, first state and
        states per device."""
        n_ctl = (self.mctl >= 0).sum(axis=0)
        w = control_widths({"etype": self.etype, "ptype": self.ptype, "gtype": self.gtype})
        return family_table({F_MACHINE: len(self.machine_ids), F_EXCITER: n_ctl[MC_EXC], F_PSS: n_ctl[MC_PSS],
                             F_GOVERNOR: n_ctl[MC_GOV], F_DFIG: len(self.dfig_ids), F_STATCOM: len(self.statcom_ids),
                             F_POD: len(self.pod_ids), F_WECC: len(self.wecc_ids), F_IEEEST: len(self.ieeest_ids),
                             F_BUSFREQ: len(self.busfreq_ids)},
                            {F_EXCITER: w["exciter"], F_PSS: w["pss"], F_GOVERNOR: w["governor"]})  # fmt: skip

    def dfig_offset(self, j: int) -> int:
        return int(first_state(self.fam, F_DFIG, j))

    def statcom_offset(self, j: int) -> int:
        return int(first_state(self.fam, F_STATCOM, j))

    def pod_offset(self, i: int) -> int:
        return int(first_state(self.fam, F_POD, i))

    def wecc_offset(self, j: int) -> int:
        return int(first_state(self.fam, F_WECC, j))

    def ieeest_offset(self, j: int) -> int:
        return int(first_state(self.fam, F_IEEEST, j))

    def busfreq_offset(self, j: int) -> int:
        return int(first_state(self.fam, F_BUSFREQ, j))

    @property
    def n_states(self) -> int:
        return self.x0.shape[0]

    def y_with(self, faults: Sequence, branch_on: np.ndarray, gen_on: np.ndarray | None = None) -> np.ndarray:
        """Dynamic admittance matrix for a topology: branch statuses, fault shunts and tripped machines (their
        Norton admittance out) applied."""
        y = self.y_base.copy()
        if gen_on is not None:
            for k in np.nonzero(~np.asarray(gen_on, bool))[0]:
                b = self.machine_bus[k]
                y[b, b] -= machines.machine_y(int(k), self.mtype[k], self.machine_params)
        br = self.branches
        for k in range(len(br)):
            if br.in_service[k] and not branch_on[k]:
                sign = -1.0
            elif not br.in_service[k] and branch_on[k]:
                sign = 1.0
            else:
                continue
            i, j = br.f[k], br.t[k]
            y[i, i] += sign * br.yff[k]
            y[i, j] += sign * br.yft[k]
            y[j, i] += sign * br.ytf[k]
            y[j, j] += sign * br.ytt[k]
        for pos, f in faults:
            vn = float(self.case["bus"]["vn_kv"][pos])
            if f.kind == "1phg":
                z2, z0 = self.sequence_impedances(pos)
                y[pos, pos] += 1.0 / (z2 + z0 + 3.0 * f.impedance_pu(vn, self.case.base_mva))
            else:
                y[pos, pos] += f.admittance_pu(vn, self.case.base_mva)
        return y

    def sequence_impedances(self, pos: int) -> tuple[complex, complex]:
        """Negative- and zero-sequence Thevenin impedances (Z2, Z0) at bus position ``pos``, pu.

        Z2: the pre-disturbance positive-sequence dynamic network (machines behind x''d, farms behind X',
        impedance loads), the usual approximation Z2 = Z1'' (Kundur 1994, section 13.4; Grainger & Stevenson
        1994, ch. 12). Z0: lines with z0 = k z1 and b0 = kb b1 (case header ``zero_seq_line_ratio`` k, default 3,
        ``zero_seq_charging_ratio`` kb, default 0.6), every transformer YNd grounded on its higher-voltage side
        (a shunt of its leakage impedance there), machines and loads without a zero-sequence path. A bus with no
        path to ground gets Z0 of 1e6 pu (no fault current).
        """
        cache = self.__dict__.setdefault("_seq_cache", {})
        if pos in cache:
            return cache[pos]
        z2 = inverse_columns(self.y_base, [pos])[pos, 0]
        k = float(self.case.header.get("zero_seq_line_ratio", 3.0))
        kb = float(self.case.header.get("zero_seq_charging_ratio", 0.6))
        n = len(self.bus_ids)
        y0 = np.zeros((n, n), complex)
        vn = self.case["bus"]["vn_kv"]
        for t in ("line", "transformer"):
            if not self.case.has(t):
                continue
            tb = self.case[t]
            for i in range(len(tb)):
                if not tb["in_service"][i]:
                    continue
                a, b = self.bus_pos[int(tb["from_bus"][i])], self.bus_pos[int(tb["to_bus"][i])]
                z1 = complex(tb["r_pu"][i], tb["x_pu"][i])
                if t == "line":
                    ys = 1.0 / (k * z1)
                    bc = 1j * kb * tb["b_pu"][i] / 2
                    y0[a, a] += ys + bc
                    y0[b, b] += ys + bc
                    y0[a, b] -= ys
                    y0[b, a] -= ys
                else:
                    hv = a if vn[a] >= vn[b] else b
                    y0[hv, hv] += 1.0 / z1
        y0[np.diag_indices(n)] += 1e-6
        z0 = inverse_columns(y0, [pos])[pos, 0]
        cache[pos] = (complex(z2), complex(z0))
        return cache[pos]

    def topology_matrices(self, events: Sequence) -> tuple:
        """(times, topo_after, Zaa list, Z[:, active] list) for an event list."""
        times, after, topos = compile_events(events, self.bus_pos, self.branches.ids, self.branches.in_service,
                                             self.machine_ids)  # fmt: skip
        zaa, zba = [], []
        for faults, on, gen_on in topos:
            y = self.y_with(faults, on, gen_on)
            try:
                z = inverse_columns(y, self.active_bus)  # dense below 100 buses, sparse LU above
            except np.linalg.LinAlgError:
                raise InitError("a topology of the event list leaves the network singular (an island?)") from None
            zba.append(z)
            zaa.append(z[self.active_bus])
        return times, after, zaa, zba

    def derivs(self, x: np.ndarray, zaa: np.ndarray | None = None, podp: np.ndarray | None = None,
               va: np.ndarray | None = None, gen_on: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
        """dx/dt at state ``x`` in the pre-disturbance topology (or the given ``zaa``, POD parameters ``podp`` and
        machine connections ``gen_on`` of another one); ``va`` (active-bus voltages), if given, is the warm start
        and receives the solution."""
        if zaa is None:
            zaa = self._zaa0
        if podp is None:
            podp = self.podp
        a = pack_system(self, zaa, podp, gen_on=gen_on)
        dx, ok = kernel.eval_derivs(x, a.tab, a.fpar, a.cpar, a.ipar, self.va0.copy() if va is None else va)
        if not ok:
            raise InitError("network solution failed")
        return dx

    def network_solution(self, x: np.ndarray) -> np.ndarray:
        """Active-bus voltages of the network solved at state ``x`` (pre-disturbance topology)."""
        va = self.va0.copy()
        self.derivs(x, va=va)
        return va


def _family_fields() -> list[tuple]:
    """Every family's ``System`` fields, from the registry: its declared arrays (those ``System`` holds) and its
    other fields, each with its empty default."""
    out = []
    for f in FAMILIES:
        out += [(a.name, np.ndarray, field(default_factory=a.empty)) for a in f.arrays if a.in_system]
        out += [(fl.name, object, field(default_factory=fl.default)) for fl in f.fields]
    return out


System = make_dataclass(  # the arena and the simulation take its arrays by the same names
    "System",
    _family_fields(),
    bases=(SystemCore,),
    kw_only=True,
    namespace={
        "__module__": __name__,
        "__doc__": """One case, assembled and initialised: engine arrays for a single system (batch axis added
    later), built by keyword. Its fields are :class:`SystemCore`'s and every device family's, as the family declares
    them (``Family.arrays``: the machines' codes and parameters ``mtype``, ``machine_params``, the exciters'
    ``etype``, ``exciter_params``, the farms' ``dfig_params``, ``dfig_a``, ...; ``Family.fields``: their case ids
    and buses, ``dfig_ids``, ``dfig_bus``, ...).

    Attributes a user or an env may read: ``machine_ids``, ``machine_bus``, ``bus_ids``, ``x0`` (initial state),
    ``pf`` (power-flow result), ``active_bus`` (bus positions the engine solves directly).""",
    },
)


@dataclass
class Assembly:
    """What ``build_system`` has assembled so far, for the device families' steps (``Family.buses``, ``states``,
    ``finish``; every family's run in registry order): the case, its buses, the power flow with the converters'
    set points and their steady states, the machines, the loads' buses and the tie; what the families set."""

    case: Case
    bus_pos: dict
    pf: PowerFlowResult
    machines: MachineSet
    farms: list
    stats: list
    dfig_params: np.ndarray
    statcom_params: np.ndarray
    x_farm: list
    x_stat: list
    nl_bus: list
    tie: list
    #: the System fields the families have set
    arrays: dict = field(default_factory=dict)
    #: the buses the network solution must see, after the machines' and the loads', in the families' order
    requested: list = field(default_factory=list)
    #: the active buses (bus positions), fixed between the families' two steps
    active: list = field(default_factory=list)
    x0: list = field(default_factory=list)
    names: list = field(default_factory=list)
    mask: list = field(default_factory=list)
    #: the BusFreq rows, the case's and those a MODE-2 IEEEST adds (its step runs before BusFreq's)
    busfreq_rows: list | None = None

    def need_buses(self, buses) -> None:
        """Ask for ``buses`` (bus positions) among the active buses."""
        self.requested += [int(b) for b in buses]

    def active_index(self, buses) -> np.ndarray:
        """Each of ``buses``' (bus positions) position among the active buses."""
        return np.array([self.active.index(int(b)) for b in buses], np.int64)

    def add_states(self, x, names, mask) -> None:
        """Append one device's initial states, their names and which are used."""
        self.x0.append(np.asarray(x, float))
        self.names += list(names)
        self.mask.append(np.asarray(mask, bool))


def power_flow(case: Case | str, variant: str | None = None) -> PowerFlowResult:
    """The case's power flow as the dynamics start from it, without initialising any dynamic model: the
    network's, with the wind farms' and STATCOMs' steady-state injections where the case has them
    (:func:`_device_power_flow`); the machines and their controls are not touched, so a control whose limits the
    dispatch violates does not stop it."""
    if isinstance(case, str):
        case = load_case(case, variant=variant)
    farms, stats, dp, sp = device_tables(case)
    pf, _, _ = _device_power_flow(case, bus_positions(case), farms, stats, dp, sp)
    return pf


def build_system(case: Case | str, variant: str | None = None) -> System:
    """Assemble and initialise ``case`` (a :class:`Case` or a case name): the converters' tables and the power
    flow with their set points, the machines and their controls, the loads and the tie; then every device
    family's steps in registry order (:attr:`.models.family.Family.buses`: its tables and the buses it needs
    active; the active buses; ``states``: its maps, parameters and initial states; ``finish``); the base network,
    and a check that x0 is an equilibrium."""
    if isinstance(case, str):
        case = load_case(case, variant=variant)
    bus_pos = bus_positions(case)
    farms, stats, dp, sp = device_tables(case)
    pf, x_farm, x_stat = _device_power_flow(case, bus_pos, farms, stats, dp, sp)
    gen = case["generator"]
    gen_bus = {int(gen["id"][i]): bus_pos[int(gen["bus"][i])] for i in range(len(gen))}
    ms = machine_parameters(case, gen_bus)
    y_load, nl_bus, nlp = _loads(case, pf, bus_pos)
    ctx = Assembly(case, bus_pos, pf, ms, farms, stats, dp, sp, x_farm, x_stat, nl_bus, _tie_branches(case, pf))
    device_families = [f for f in FAMILIES if f.name != "machine"]  # the machines' and their controls' come first
    for f in device_families:
        if f.buses is not None:
            f.buses(ctx)
    ctx.active = _active_buses(ms.machine_bus, nl_bus, ctx.requested)
    active_bus = np.array(ctx.active, np.int64)
    x_machines = machine_steady_state(case, ms, pf)  # first: it settles which states a model uses (ESST3A's loop)
    names, mask = machine_state_names(ms)
    ctx.add_states(x_machines, names, mask)
    for f in device_families:
        if f.states is not None:
            f.states(ctx)
    y_base = _base_network(pf, y_load, ms, ctx.arrays.get("dfig_bus", ()), dp)
    system = System(
        case=case,
        pf=pf,
        branches=pf.branches,
        bus_ids=[int(b) for b in case["bus"]["id"]],
        bus_pos=bus_pos,
        machine_ids=ms.ids,
        machine_bus=ms.machine_bus,
        mtype=ms.mtype,
        etype=ms.etype,
        ptype=ms.ptype,
        gtype=ms.gtype,
        machine_params=ms.machine_params,
        exciter_params=ms.exciter_params,
        pss_params=ms.pss_params,
        governor_params=ms.governor_params,
        mctl=ms.mctl,
        active_bus=active_bus,
        gen_a=ctx.active_index(ms.machine_bus),
        nl_a=ctx.active_index(nl_bus),
        nlp=nlp,
        y_base=y_base,
        x0=np.concatenate(ctx.x0),
        va0=pf.v[active_bus].astype(complex),
        state_names=ctx.names,
        state_mask=np.concatenate(ctx.mask),
        tie_branches=ctx.tie,
        **ctx.arrays,
    )
    _, _, zaa, _ = system.topology_matrices([])
    system._zaa0 = zaa[0]
    for f in device_families:
        if f.finish is not None:
            f.finish(system, ctx)
    _check_equilibrium(case, system)
    return system


def _loads(case: Case, pf, bus_pos) -> tuple[np.ndarray, list[int], np.ndarray]:
    """Loads: their constant-impedance part as a shunt admittance per bus (system pu, into the base network), the
    rest (constant current and power, ZIP) as one voltage-dependent injection per bus: (Y per bus, the buses of
    the injections, their parameters (n, NLP))."""
    n = len(case["bus"]["id"])
    y_load = np.zeros(n, complex)
    nl_bus, nl_par = [], []
    v_brk = case_header_value(case, "load_v_brk_pu", 0.5)
    if isinstance(v_brk, bool) or not isinstance(v_brk, (int, float)) or not 0.0 < v_brk <= 1.0:
        raise CaseError(f"case {case.name!r}: [case] load_v_brk_pu must be in (0, 1], got {v_brk!r}")
    v_brk = float(v_brk)
    if case.has("load"):
        ld = case["load"]
        for i in range(len(ld)):
            b = bus_pos[int(ld["bus"][i])]
            v0 = abs(pf.v[b])
            p, q = ld["p_pu"][i], ld["q_pu"][i]
            y_load[b] += complex(ld["p_z"][i] * p, -ld["q_z"][i] * q) / v0**2
            if ld["p_i"][i] or ld["q_i"][i] or ld["p_p"][i] or ld["q_p"][i]:
                if b not in nl_bus:  # one voltage-dependent injection per bus, summing its load rows
                    nl_bus.append(b)
                    nl_par.append(np.zeros(NLP))
                lp = nl_par[nl_bus.index(b)]
                lp[LP_PI] += ld["p_i"][i] * p
                lp[LP_QI] += ld["q_i"][i] * q
                lp[LP_PP] += ld["p_p"][i] * p
                lp[LP_QP] += ld["q_p"][i] * q
                lp[LP_V0], lp[LP_VBRK] = v0, v_brk
    return y_load, nl_bus, np.array(nl_par, dtype=float).reshape(len(nl_par), NLP)


def _tie_branches(case: Case, pf) -> list[int]:
    """The tie: branches whose ends lie in the header's two areas (``tie_from_area``, ``tie_to_area``), measured at
    the from-area end."""
    tie = []
    fa = int(case_header_value(case, "tie_from_area", 1))
    ta = int(case_header_value(case, "tie_to_area", 2))
    area = case["bus"]["area"]
    for k in range(len(pf.branches)):
        af, at = area[pf.branches.f[k]], area[pf.branches.t[k]]
        if (af, at) in ((fa, ta), (ta, fa)):
            tie.append(k)
    return tie


def _active_buses(machine_bus, nl_bus, requested) -> list[int]:
    """The buses the network solution sees directly: machines, voltage-dependent loads, then the buses the device
    families asked for (converters, measured buses), each once, in that order."""
    active: list[int] = []
    for b in list(machine_bus) + list(nl_bus) + list(requested):
        if b not in active:
            active.append(int(b))
    return active


def _base_network(pf, y_load, ms: MachineSet, dfig_bus, dp) -> np.ndarray:
    """The pre-disturbance bus admittance matrix with the loads' impedance part and every machine's and farm's
    Norton admittance in it (the engine's linear network)."""
    n = len(y_load)
    y_base = pf.ybus.copy()
    y_base[np.diag_indices(n)] += y_load
    for k in range(len(ms.ids)):
        b = ms.machine_bus[k]
        y_base[b, b] += machines.machine_y(k, ms.mtype[k], ms.machine_params)
    for j, b in enumerate(dfig_bus):
        y_base[b, b] += complex(dp[j, DP_YRE], dp[j, DP_YIM]) * dp[j, DP_SRATIO]
    return y_base


def _check_equilibrium(case: Case, system: System) -> None:
    """``InitError`` naming the state whose derivative at x0 is largest, if it exceeds 1e-8."""
    dx = system.derivs(system.x0)
    worst = int(np.argmax(np.abs(dx)))
    if abs(dx[worst]) > 1e-8:
        raise InitError(
            f"case {case.name!r}: initial state is not an equilibrium: "
            f"d{system.state_names[worst]}/dt = {dx[worst]:.3g}"
        )


def _device_power_flow(case, bus_pos, farms, stats, dp, sp):
    """Power flow consistent with the devices' own steady states.

    A farm injects the P_e and Q_e of its MPPT steady state at the power-flow voltage; a STATCOM bus is voltage
    controlled at V = Vs0 - X_droop i_q (its droop characteristic with the reference at Vs0). Iterates the power
    flow and the device steady states to a fixed point; a STATCOM whose plain iteration contracts slowly or
    diverges (X_droop near or above the bus's Thevenin reactance on the STATCOM's base) takes secant steps on its
    voltage instead.
    """
    if not farms and not stats:
        return solve_power_flow(case), [], []
    dfig_bus = [bus_pos[int(r["bus"])] for r, _ in farms]
    stat_bus = [bus_pos[int(r["bus"])] for r, _ in stats]
    pq_farm = [0j] * len(farms)
    for j in range(len(farms)):  # lossless MPPT guess
        lam, _ = cp_optimum(tuple(dp[j, DP_C1 : DP_C6 + 1]))
        wr = lam * dp[j, DP_VW] / dp[j, DP_OMB_R]
        pq_farm[j] = complex(min(dp[j, DP_KOPT] * wr**3, dp[j, DP_PMAX]), dp[j, DP_QREF])
    vset = [sp[j, SP_VREF0] for j in range(len(stats))]
    x_farm, x_stat = [], []
    farm_q_sys = [0.0] * len(stats)  # farm reactive injection sharing each STATCOM's bus
    v_hist = [None] * len(stats)  # each STATCOM's previous voltage set-point and its fixed-point residual
    for _ in range(50):
        extra_pq: dict[int, complex] = {}
        for j, b in enumerate(dfig_bus):
            extra_pq[b] = extra_pq.get(b, 0j) + pq_farm[j] * dp[j, DP_SRATIO]
        extra_pv: dict[int, tuple[float, float]] = {}
        for j, b in enumerate(stat_bus):
            p_b = extra_pq.pop(b, 0j)
            if b in extra_pv:
                raise CaseError(f"case {case.name!r}: two STATCOMs on one bus")
            extra_pv[b] = (p_b.real, vset[j])
            farm_q_sys[j] = p_b.imag
        pf = solve_power_flow(case, extra_pq=extra_pq, extra_pv=extra_pv)
        change = 0.0
        x_farm = []
        for j, b in enumerate(dfig_bus):
            x, sig = dfig_steady_state(dp[j], pf.v[b], f"case {case.name!r}: wind farm {int(farms[j][0]['id'])}")
            new = complex(sig[DS_PE], sig[DS_QE])
            change = max(change, abs(new - pq_farm[j]))
            pq_farm[j] = new
            x_farm.append(x)
        x_stat = []
        for j, b in enumerate(stat_bus):
            q_sys = pf.s_gen[b].imag - farm_q_sys[j]
            q_own = q_sys / sp[j, SP_SRATIO]
            vm = abs(pf.v[b])
            new_v = sp[j, SP_VREF0] - sp[j, SP_DROOP] * q_own / vm
            res = new_v - vset[j]
            change = max(change, abs(res))
            prev, v_hist[j] = v_hist[j], (vset[j], res)
            if prev is not None and abs(res) > 0.5 * abs(prev[1]) and res != prev[1] and vset[j] != prev[0]:
                # the plain step contracts slowly or diverges: the droop over the grid's Thevenin reactance (STATCOM
                # base) is near or above 1, a STATCOM small for its bus's short-circuit power; a secant step on
                # V - (Vs0 - X_droop i_q(V)) instead
                new_v = vset[j] - res * (vset[j] - prev[0]) / (res - prev[1])
            vset[j] = new_v
            x_stat.append(
                statcom_steady_state(
                    sp[j], pf.v[b], q_own, f"case {case.name!r}: STATCOM {int(stats[j][0]['id'])}", False
                )
            )
        if change < 1e-12:
            for j, b in enumerate(stat_bus):
                q_own = (pf.s_gen[b].imag - farm_q_sys[j]) / sp[j, SP_SRATIO]
                statcom_steady_state(sp[j], pf.v[b], q_own, f"case {case.name!r}: STATCOM {int(stats[j][0]['id'])}")
            return pf, x_farm, x_stat
    raise InitError(f"case {case.name!r}: power flow and device steady states did not converge together")


def case_header_value(case: Case, key: str, default):
    """A scalar from the case's [case] header (e.g. ``tie_from_area``), or ``default``."""
    return case.header.get(key, default)
