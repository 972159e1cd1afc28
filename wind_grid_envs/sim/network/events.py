"""Disturbances at exact times: bus faults through an impedance, line trips and recloses, generator trips.

A fault is a shunt admittance 1 / (r + j x) at the bus from ``t_on_s`` to ``t_off_s`` (clearing without tripping).
Impedances may be given in pu on the system base or in ohms, converted on the bus base Z_b = V_n^2 / S_base.
Event lists are compiled into a sequence of network topologies, each factorised once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


class EventError(ValueError):
    """A disturbance names something that does not exist or has inconsistent times."""


def _finite(name: str, v: float) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
        raise EventError(f"{name} must be a finite number, got {v!r}")
    return float(v)


@dataclass(frozen=True)
class BusFault:
    """Three-phase bus fault: shunt ``r + j x`` at ``bus`` on during [t_on_s, t_off_s).

    :param bus: bus id.
    :param t_on_s: application time, s.
    :param t_off_s: clearing time, s (``inf`` for a permanent fault).
    :param r: fault resistance, in ``unit``.
    :param x: fault reactance, in ``unit``.
    :param unit: ``"pu"`` (system base) or ``"ohm"``.
    :param kind: ``"3ph"`` (three-phase, shunt r + jx) or ``"1phg"`` (single phase to ground, represented in the
        positive-sequence network by the shunt Z2 + Z0 + 3 (r + jx), with Z2 and Z0 the negative- and
        zero-sequence Thevenin impedances at the bus; see :meth:`System.sequence_impedances`).
    """

    bus: int
    t_on_s: float
    t_off_s: float
    r: float = 0.0
    x: float = 1e-4
    unit: str = "pu"
    kind: str = "3ph"

    def __post_init__(self):
        _finite("fault t_on_s", self.t_on_s)
        if not (isinstance(self.t_off_s, (int, float)) and (self.t_off_s == math.inf or math.isfinite(self.t_off_s))):
            raise EventError(f"fault t_off_s must be a number or inf, got {self.t_off_s!r}")
        _finite("fault r", self.r)
        _finite("fault x", self.x)
        if self.t_on_s < 0:
            raise EventError(f"fault t_on_s must be >= 0, got {self.t_on_s}")
        if self.t_off_s <= self.t_on_s:
            raise EventError(f"fault t_off_s ({self.t_off_s}) must be after t_on_s ({self.t_on_s})")
        if self.kind not in ("3ph", "1phg"):
            raise EventError(f"fault kind must be '3ph' or '1phg', got {self.kind!r}")
        if self.r < 0 or self.x < 0 or (self.kind == "3ph" and self.r == 0 and self.x == 0):
            raise EventError(f"fault impedance must be non-negative and non-zero, got r={self.r}, x={self.x}")
        if self.unit not in ("pu", "ohm"):
            raise EventError(f"fault unit must be 'pu' or 'ohm', got {self.unit!r}")

    def impedance_pu(self, vn_kv: float, base_mva: float) -> complex:
        """The fault impedance r + jx in pu of the system base (ohms converted on the bus base V_n^2 / S_base)."""
        z = complex(self.r, self.x)
        if self.unit == "ohm":
            z = z / (vn_kv**2 / base_mva)
        return z

    def admittance_pu(self, vn_kv: float, base_mva: float) -> complex:
        """Three-phase fault shunt admittance 1 / (r + jx), pu."""
        return 1.0 / self.impedance_pu(vn_kv, base_mva)


@dataclass(frozen=True)
class LineTrip:
    """Open branch ``line`` (a line or transformer id) at ``t_s``."""

    line: str
    t_s: float

    def __post_init__(self):
        _finite("trip t_s", self.t_s)
        if self.t_s < 0:
            raise EventError(f"trip t_s must be >= 0, got {self.t_s}")


@dataclass(frozen=True)
class LineClose:
    """Close (reclose) branch ``line`` at ``t_s``."""

    line: str
    t_s: float

    def __post_init__(self):
        _finite("reclose t_s", self.t_s)
        if self.t_s < 0:
            raise EventError(f"reclose t_s must be >= 0, got {self.t_s}")


@dataclass(frozen=True)
class GenTrip:
    """Disconnect synchronous machine ``machine`` (its id, or its ANDES name ``GENROU_<id>``) at ``t_s``: its
    Norton source and admittance leave the network and its states (and its controls') freeze, as ANDES does
    for a device switched off (u = 0)."""

    machine: int | str
    t_s: float

    def __post_init__(self):
        _finite("generator trip t_s", self.t_s)
        if self.t_s < 0:
            raise EventError(f"generator trip t_s must be >= 0, got {self.t_s}")

    def machine_id(self) -> int:
        m = self.machine
        bad = EventError(f"generator trip: {m!r} is not a machine id or GENROU_<id>/GENCLS_<id>")
        if isinstance(m, str):
            head, _, tail = m.rpartition("_")
            if head not in ("", "GENROU", "GENCLS"):  # WIND_2 is not machine 2
                raise bad
            try:
                return int(tail if head else m)
            except ValueError:
                raise bad from None
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)):
            raise bad
        return int(m)


Event = BusFault | LineTrip | LineClose | GenTrip


def event_start(ev) -> float:
    """When event ``ev`` acts first, s: a fault's ``t_on_s``, a switching's ``t_s``."""
    return float(ev.t_on_s if isinstance(ev, BusFault) else ev.t_s)


def compile_events(events, bus_pos: dict[int, int], branch_ids: list[str], branch_on0: np.ndarray,
                   machine_ids: list[int] | None = None):  # fmt: skip
    """Turn events into switching instants and the topology in force after each.

    :returns: ``(times, topo_after, topologies)`` where each topology is ``(fault_shunts, branch_on, gen_on)``:
        ``fault_shunts`` a tuple of ``(bus_position, BusFault)``, ``branch_on`` a bool array over branches and
        ``gen_on`` one over ``machine_ids`` (all on without generator trips).
    """
    machine_ids = list(machine_ids or [])
    switches: list[tuple[float, int, str, object]] = []
    for ev in events:
        if isinstance(ev, BusFault):
            if int(ev.bus) not in bus_pos:
                raise EventError(f"fault on bus {ev.bus}, which does not exist; buses: {sorted(bus_pos)}")
            switches.append((float(ev.t_on_s), 0, "fault_on", ev))
            if math.isfinite(ev.t_off_s):
                switches.append((float(ev.t_off_s), 1, "fault_off", ev))
        elif isinstance(ev, (LineTrip, LineClose)):
            if ev.line not in branch_ids:
                raise EventError(f"event on line {ev.line!r}, which does not exist; lines: {', '.join(branch_ids)}")
            switches.append((float(ev.t_s), 2, "trip" if isinstance(ev, LineTrip) else "close", ev))
        elif isinstance(ev, GenTrip):
            if ev.machine_id() not in machine_ids:
                raise EventError(f"generator trip of machine {ev.machine!r}, which does not exist; machines: "
                                 f"{', '.join(f'GENROU_{m}' for m in machine_ids)}")  # fmt: skip
            switches.append((float(ev.t_s), 2, "gen_trip", ev))
        else:
            raise EventError(f"unknown event {ev!r}")
    switches.sort(key=lambda s: (s[0], s[1]))
    seen: dict = {}  # (time, line) -> the switching there: a line tripped and closed at one instant is ambiguous
    for t, _, kind, ev in switches:
        if kind in ("trip", "close"):
            other = seen.setdefault((t, ev.line), kind)
            if other != kind:
                raise EventError(f"line {ev.line!r} is both tripped and closed at t = {t:g} s")
    faults: list = []
    on = branch_on0.copy()
    gen_on = np.ones(len(machine_ids), bool)
    topologies = [((), on.copy(), gen_on.copy())]
    times: list[float] = []
    topo_after: list[int] = []
    i = 0
    while i < len(switches):
        t = switches[i][0]
        while i < len(switches) and switches[i][0] == t:
            _, _, kind, ev = switches[i]
            if kind == "fault_on":
                faults.append(ev)
            elif kind == "fault_off":
                faults.remove(ev)
            elif kind == "gen_trip":
                gen_on[machine_ids.index(ev.machine_id())] = False
            else:
                on[branch_ids.index(ev.line)] = kind == "close"
            i += 1
        topologies.append((tuple((bus_pos[int(f.bus)], f) for f in faults), on.copy(), gen_on.copy()))
        times.append(t)
        topo_after.append(len(topologies) - 1)
    return times, topo_after, topologies


def parse_fault_spec(spec: str) -> BusFault:
    """Parse ``BUS:T_ON:T_OFF[:R:X[:UNIT[:KIND]]]``: impedance in pu or ``ohm``, kind ``3ph`` or ``1phg``."""
    parts = spec.split(":")
    if len(parts) not in (3, 5, 6, 7):
        raise EventError(f"fault spec {spec!r}: expected BUS:T_ON:T_OFF[:R:X[:UNIT[:KIND]]]")
    try:
        bus = int(parts[0])
        nums = [float(p) for p in parts[1:5]]
    except ValueError as exc:
        raise EventError(f"fault spec {spec!r}: {exc}") from None
    unit = parts[5] if len(parts) >= 6 else "pu"
    kind = parts[6] if len(parts) == 7 else "3ph"
    if len(parts) == 3:
        return BusFault(bus, nums[0], nums[1])
    return BusFault(bus, nums[0], nums[1], nums[2], nums[3], unit, kind)


def _name_and_time(spec: str, what: str, form: str) -> tuple[str, float]:
    """``NAME:T`` split at its last colon; ``EventError`` saying ``what`` spec and its ``form`` otherwise."""
    name, sep, t = spec.rpartition(":")
    if not sep or not name:
        raise EventError(f"{what} spec {spec!r}: expected {form}")
    try:
        return name, float(t)
    except ValueError:
        raise EventError(f"{what} spec {spec!r}: time {t!r} is not a number") from None


def parse_trip_spec(spec: str, close: bool = False):
    """Parse ``LINE:T`` for a trip (or a reclose with ``close=True``)."""
    line, ts = _name_and_time(spec, "line event", "LINE:T")
    return LineClose(line, ts) if close else LineTrip(line, ts)


def parse_gen_trip_spec(spec: str) -> GenTrip:
    """Parse ``MACHINE:T`` (a machine id or ``GENROU_<id>``) for a generator trip."""
    ev = GenTrip(*_name_and_time(spec, "generator trip", "MACHINE:T (e.g. GENROU_3:1.0)"))
    ev.machine_id()
    return ev


def events_from_case(case) -> list:
    """The disturbance a case file declares in its optional [event] table (the paper's scenario)."""
    if not case.has("event"):
        return []
    tb = case["event"]
    out = []
    for i in range(len(tb)):
        r = tb.row(i)
        kind = r["kind"]
        where = f"case {case.name!r}: [event] row {i} ({r['id']})"
        try:
            if kind in ("fault", "fault_1phg"):
                ph = "1phg" if kind == "fault_1phg" else "3ph"
                out.append(BusFault(int(r["bus"]), r["t_s"], r["t_off_s"], r["r"], r["x"], r["unit"], ph))
            elif kind == "trip":
                out.append(LineTrip(r["line"], r["t_s"]))
            elif kind == "close":
                out.append(LineClose(r["line"], r["t_s"]))
            else:
                raise EventError(f"kind must be 'fault', 'fault_1phg', 'trip' or 'close', got {kind!r}")
        except EventError as exc:
            raise EventError(f"{where}: {exc}") from None
    return out
