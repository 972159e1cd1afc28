"""Scenarios of the environments: the paper's fixed disturbances and a randomised training distribution with a
fixed, documented held-out test split.

A :class:`Scenario` names a case, its operating point (wind speed, load level) and a disturbance. Systems are
built once per operating point and cached, so sampling a scenario at reset costs no power flow after the first
time (the random distributions use a small grid of operating points for exactly this reason).
"""

from __future__ import annotations

import copy
import itertools
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np

from ..sim import BusFault, LineTrip, build_system, load_case
from ..sim.system import System


@dataclass(frozen=True)
class Scenario:
    """One episode's plant and disturbance.

    :param case: case name.
    :param wind_ms: wind speed of every farm, m/s (None: the case file's).
    :param load_level: factor on every load's P and Q and on the PV units' dispatch (the slack balances).
    :param fault_bus: faulted bus id (None: the case file's own [event] table).
    :param fault_kind: ``"3ph"`` or ``"1phg"``.
    :param t_fault_s: fault time, s.
    :param duration_s: fault duration, s.
    :param trip: branch id opened when the fault clears ("" for clearing without a trip).
    :param r_ohm: fault resistance, ohm.
    :param variant: a variant of the case file (e.g. ``"pod"``: the plant with the POD device), None: the base case.
    """

    case: str
    wind_ms: float | None = None
    load_level: float = 1.0
    fault_bus: int | None = None
    fault_kind: str = "3ph"
    t_fault_s: float = 1.0
    duration_s: float = 0.1
    trip: str = ""
    r_ohm: float = 0.01
    name: str = field(default="", compare=False)
    variant: str | None = None

    def system(self) -> System:
        return _system(self.case, self.wind_ms, self.load_level, self.variant)

    def events(self) -> list:
        if self.fault_bus is None:
            return self.system().scenario_events
        ev: list = [
            BusFault(
                self.fault_bus,
                self.t_fault_s,
                self.t_fault_s + self.duration_s,
                self.r_ohm,
                0.0,
                "ohm",
                self.fault_kind,
            )  # fmt: skip
        ]
        if self.trip:
            ev.append(LineTrip(self.trip, self.t_fault_s + self.duration_s))
        return ev

    @property
    def t_clear_s(self) -> float:
        if self.fault_bus is None:
            ev = self.system().scenario_events
            return float(ev[0].t_off_s)
        return self.t_fault_s + self.duration_s


@lru_cache(maxsize=64)
def _system(case: str, wind_ms: float | None, load_level: float, variant: str | None = None) -> System:
    c = load_case(case, variant=variant)
    if wind_ms is None and load_level == 1.0:
        return build_system(c)
    c = copy.deepcopy(c)
    if wind_ms is not None and c.has("dfig"):
        c["dfig"].columns["wind_ms"][:] = float(wind_ms)
    if load_level != 1.0 and c.has("load"):
        c["load"].columns["p_pu"][:] *= load_level
        c["load"].columns["q_pu"][:] *= load_level
        pv = c["generator"]["kind"] == "pv"
        c["generator"].columns["p_pu"][pv] *= load_level  # the PV units follow the load; the slack balances
    return build_system(c)


#: the paper's scenarios (their disturbance comes from the case files)
PAPER_SCENARIOS = {
    "two_area_1": Scenario("two_area_wind_s1", name="Scenario I: three-phase fault at B9, 5.0-5.1 s"),
    "two_area_2": Scenario("two_area_wind_s2", name="Scenario II: three-phase fault near B8, 1.5-1.6 s"),
    "two_area_wecc": Scenario("two_area_wecc", name="Scenario I, the farm a WECC type-3 plant: fault at B9, 5.0-5.1 s"),
    "zhangdong": Scenario("zhangdong", name="Zhangdong: single-phase fault at Ping'an, 30.0-30.15 s, trip 12-13"),
    "ieee39_wind": Scenario(
        "ieee39",
        fault_bus=16,
        t_fault_s=1.0,
        duration_s=0.1,
        r_ohm=0.01,
        variant="wind",
        name="IEEE 39-bus with three DFIG farms: three-phase fault at bus 16, 1.0-1.1 s",
    ),
}


@dataclass(frozen=True)
class Distribution:
    """A finite randomised scenario family, split into train and a fixed held-out test list.

    Every combination of the axes is a scenario; the ``test`` combinations are listed explicitly and are never
    returned by :meth:`sample` with ``split="train"``.
    """

    case: str
    fault_buses: tuple[int, ...]
    fault_kinds: tuple[str, ...]
    durations_s: tuple[float, ...]
    trips: dict  # fault bus -> branch ids that may be tripped at clearing ("" = none)
    winds_ms: tuple[float, ...]
    load_levels: tuple[float, ...]
    t_fault_s: float
    test: tuple[tuple, ...]  # (bus, kind, duration, trip, wind, load)
    variant: str | None = None  # of the case file (e.g. the 39-bus "wind")

    def all(self) -> list[tuple]:
        out = []
        for bus, kind, dur, wind, load in itertools.product(
            self.fault_buses, self.fault_kinds, self.durations_s, self.winds_ms, self.load_levels
        ):
            for trip in self.trips.get(bus, ("",)):
                out.append((bus, kind, dur, trip, wind, load))
        return out

    @cached_property
    def _splits(self) -> dict[str, tuple[tuple, ...]]:
        test = set(self.test)
        return {"test": tuple(self.test), "train": tuple(c for c in self.all() if c not in test)}

    def split(self, which: str) -> tuple[tuple, ...]:
        """The combinations of a split, in a fixed order (computed once: a random env asks at every reset)."""
        if which not in ("train", "test"):
            raise ValueError(f"split must be 'train' or 'test', got {which!r}")
        return self._splits[which]

    def scenario(self, combo: tuple) -> Scenario:
        bus, kind, dur, trip, wind, load = combo
        return Scenario(self.case, wind, load, bus, kind, self.t_fault_s, dur, trip,
                        name=f"{kind} fault at bus {bus} for {dur * 1e3:.0f} ms, trip '{trip}', {wind} m/s, "
                        f"load x{load}", variant=self.variant)  # fmt: skip

    def sample(self, rng: np.random.Generator, split: str = "train") -> Scenario:
        combos = self.split(split)
        return self.scenario(combos[int(rng.integers(len(combos)))])

    def scenario_at(self, index: int, split: str = "test") -> Scenario:
        """The ``index``-th scenario of ``split`` (a fixed, ordered evaluation)."""
        combos = self.split(split)
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not 0 <= index < len(combos):
            n = len(combos)
            raise ValueError(f"scenario_index must be an integer in [0, {n}) for the {split} split, got {index!r}")
        return self.scenario(combos[int(index)])


TWO_AREA_RANDOM = Distribution(
    case="two_area_wind_s1",
    fault_buses=(5, 6, 7, 8, 9, 10),
    fault_kinds=("3ph", "1phg"),
    durations_s=(0.05, 0.08, 0.1, 0.12),
    trips={7: ("", "L7-8a"), 8: ("", "L8-9a"), 9: ("", "L8-9a")},
    winds_ms=(10.0, 10.5, 11.0, 11.5, 12.0),
    load_levels=(0.97, 1.0, 1.03),
    t_fault_s=1.0,
    test=(
        (9, "3ph", 0.1, "", 11.0, 1.0),
        (8, "3ph", 0.12, "L8-9a", 10.0, 1.03),
        (7, "1phg", 0.08, "", 12.0, 0.97),
        (10, "3ph", 0.05, "", 10.5, 1.0),
        (6, "1phg", 0.12, "", 11.0, 1.03),
        (5, "3ph", 0.08, "", 10.0, 0.97),
        (9, "1phg", 0.1, "L8-9a", 12.0, 1.0),
        (7, "3ph", 0.1, "L7-8a", 11.5, 1.03),
    ),
)

ZHANGDONG_RANDOM = Distribution(
    case="zhangdong",
    fault_buses=(3, 4, 10, 11, 12, 13, 14),
    fault_kinds=("3ph", "1phg"),
    durations_s=(0.05, 0.1, 0.15),
    trips={13: ("", "L12-13a"), 12: ("", "L12-13a"), 14: ("", "L13-14a")},
    winds_ms=(9.0, 10.0, 11.0, 12.0),
    load_levels=(0.97, 1.0, 1.03),
    t_fault_s=1.0,
    test=(
        (13, "1phg", 0.15, "L12-13a", 11.0, 1.0),
        (12, "3ph", 0.1, "", 10.0, 1.03),
        (14, "1phg", 0.05, "L13-14a", 12.0, 0.97),
        (10, "3ph", 0.15, "", 9.0, 1.0),
        (3, "1phg", 0.1, "", 11.0, 1.03),
        (11, "3ph", 0.05, "", 12.0, 1.0),
    ),
)


#: the 39-bus farms' training distribution: three-phase faults across both areas (1phg would need the 39-bus
#: sequence data, which the case does not carry), cleared or with a trip, at three winds and load levels
IEEE39_WIND_RANDOM = Distribution(
    case="ieee39",
    variant="wind",
    fault_buses=(3, 4, 14, 15, 16, 17, 21, 26),
    fault_kinds=("3ph",),
    durations_s=(0.05, 0.08, 0.1),
    trips={4: ("", "Line_7"), 14: ("", "Line_19"), 16: ("", "Line_23"), 17: ("", "Line_25"), 26: ("", "Line_32")},
    winds_ms=(10.0, 11.0, 12.0),
    load_levels=(0.97, 1.0, 1.03),
    t_fault_s=1.0,
    test=(
        (16, "3ph", 0.1, "", 11.0, 1.0),
        (16, "3ph", 0.08, "Line_23", 10.0, 1.03),
        (26, "3ph", 0.1, "Line_32", 12.0, 1.0),
        (4, "3ph", 0.05, "", 11.0, 0.97),
        (14, "3ph", 0.1, "Line_19", 11.0, 1.0),
        (21, "3ph", 0.08, "", 12.0, 1.03),
        (3, "3ph", 0.1, "", 10.0, 1.0),
        (17, "3ph", 0.05, "Line_25", 11.0, 0.97),
    ),
)


__all__ = ["IEEE39_WIND_RANDOM", "PAPER_SCENARIOS", "TWO_AREA_RANDOM", "ZHANGDONG_RANDOM", "Distribution",
           "Scenario"]  # fmt: skip
