"""What a device family declares: its case tables, their references and rules, its model codes and state width,
and, for a machine's controls, the functions that assemble, initialise and name its devices.

Each family module exports one :class:`Family` as ``FAMILY``; :mod:`.registry` lists them in state order, and
everything that used to enumerate the families by hand is derived from that list: the case schema and its
reference checks (:mod:`..case`), the family numbers and the family table (:mod:`.registry`), the machine
controls' parameter assembly, steady state and state names (:mod:`.synchronous`). The compiled derivative
passes stay written out per family in :func:`..engine.kernel.derivs` (a single loop over the table with a
branch per family measured 15 % slower per evaluation).

This module imports no family, so a family module may import it without a circle.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

#: what a reference column names: a bus id, a [generator] id, a synchronous machine ([genrou]/[gencls] id), a
#: branch ([line]/[transformer] id); a key of the case's parameter sets names a set of that kind
REF_BUS, REF_GENERATOR, REF_MACHINE, REF_BRANCH = "bus", "generator", "machine", "branch"
#: the numpy type of each array kind of :class:`ArraySpec` (and of the arena's stores)
KIND_DTYPES = {"i": np.int64, "f": np.float64, "c": np.complex128}


class ArraySpec(NamedTuple):
    """One array a family's devices are held in: an attribute of :class:`..system.System` and of the
    simulation, and a block of the engine's arena (:mod:`..engine.arena`) the compiled passes view by its id.

    :param name: the attribute and block name.
    :param kind: "i" int64, "f" float64, "c" complex128.
    :param source: "shared" (one copy for a batch: model codes, bus positions), "system" (one per system of a
        batch: parameters) or "network" (one per system and network, built for each event list).
    :param ndim: dimensions per system (a "network" array's first is the network).
    :param meaning: what it holds, with its shape and units.
    :param columns: a 2-D array's columns per device (its empty default in a system without the family).
    :param in_system: whether ``System`` holds it (a per-network array the simulation builds from its events may
        have no ``System`` field; ``System.podp`` is the pre-disturbance network's, without the network axis).
    """

    name: str
    kind: str
    source: str
    ndim: int
    meaning: str
    columns: int = 0
    in_system: bool = True

    def empty(self) -> np.ndarray:
        """The ``System`` field's value in a system without the family's devices."""
        dims = self.ndim - (self.source == "network")
        shape = (0,) if dims == 1 else (0, self.columns) if dims == 2 else (0, 0, self.columns)
        return np.zeros(shape, KIND_DTYPES[self.kind])


class SystemField(NamedTuple):
    """A ``System`` field of a family that no compiled pass reads (its devices' case ids, their buses):
    ``default()`` its value in a system without the family's devices."""

    name: str
    default: Callable
    meaning: str


@dataclass(frozen=True)
class TableSpec:
    """One case table of a family.

    :param schema: column -> (type, default or REQUIRED, check) (:mod:`.schema`).
    :param refs: column -> what its values name (``REF_*``, or a parameter-set kind such as ``"dfig_types"``);
        the case loader checks each value exists. A kind ending in ``?`` is optional: the value 0 names nothing.
    :param code: the model code a row gives its device (the family's code array), -1 for a family with one model.
    :param assemble: a machine control's row assembly, ``assemble(row, k, ps, codes, params, ctx)``: machine
        ``k``'s device from its ``row`` (``ps``: machine base / system base; ``ctx``: ``index`` machine id ->
        position, ``sn_mva`` machine id -> rating, ``base_mva``) into the family's parameter rows (the loop sets
        its code; a device driving a second machine may mark that machine's code).
    :param marks: (``System`` code attribute, code): the code a row sets on its machine in a control family that
        does not hold the device (an IEEEST row marks its machine's PSS code).
    """

    schema: Mapping[str, tuple]
    refs: Mapping[str, str] = field(default_factory=dict)
    code: int = -1
    assemble: Callable | None = None
    marks: tuple = ()


@dataclass(frozen=True)
class MachineControl:
    """How a machine's control family (exciter, PSS, governor) is held: one device per machine that has one,
    its parameters in machine-indexed rows.

    :param codes: the :class:`..system.System` attribute of its model codes (ng,), 0 for none.
    :param params: the attribute of its parameter rows (ng, n_params), system base.
    :param n_params: columns of a parameter row.
    :param column: its column of the per-machine control map ``mctl`` (the device's index in its family, -1 none).
    :param has_device: which codes own states in the family (a code may mark a machine served by another family,
        as IEEEST marks its machine's PSS).
    :param derive: ``derive(codes, params)``: fill the derived parameter columns in place (any leading axes).
    :param steady_state: ``steady_state(code, params_row, op, where) -> states``, ``op`` the machine's operating
        point (``vf0``, ``tm0``, ``vt``): the device's states holding it there; sets its references in its row.
    :param state_names: ``state_names(code, params_row, machine_id) -> (names, mask)`` of its ``width`` slots.
    :param model_width: states each model code uses (the family's width in a system is the largest its models
        there use, so a system without the family's widest model carries no unused slots); None: the family's.
    """

    codes: str
    params: str
    n_params: int
    column: int
    has_device: Callable[[int], bool]
    derive: Callable
    steady_state: Callable
    state_names: Callable
    model_width: Mapping[int, int] | None = None


@dataclass(frozen=True)
class Family:
    """A device family: its name, states per device, case tables and rules.

    :param name: the family's name (its row of the registry).
    :param width: states per device (slots a model does not use stay zero and are masked).
    :param tables: table name -> :class:`TableSpec`.
    :param one_per_machine: a rule group: a machine may appear in at most one row across the tables of every
        family of that group ("exciter", "PSS", "governor"); empty: no such rule.
    :param param_sets: parameter-set kind -> its spec (name -> check), e.g. ``dfig_types``.
    :param check: ``check(case)``: the family's own consistency checks beyond references (``CaseError``).
    :param control: set for a machine's control family.
    :param arrays: the arrays its devices are held in (:class:`ArraySpec`), in the engine's arena in this order.
    :param buses: ``buses(ctx)``, its first step in ``system.build_system`` (which runs every family's steps in
        registry order on its assembly context ``ctx``, :class:`..system.Assembly`): read its tables, set the
        arrays it can (``ctx.arrays``) and ask for the buses the network solution must see (``ctx.need_buses``).
    :param states: ``states(ctx)``, its second step, once the active buses are fixed (``ctx.active``): its index
        maps, its parameters and its devices' initial states (``ctx.add_states``), in the state vector's order.
    :param finish: ``finish(system, ctx)``, its last step, on the assembled system (what needs a network solution).
    :param fields: its other ``System`` fields (:class:`SystemField`); with ``arrays`` they are ``System``'s family
        fields (:mod:`..system` derives the dataclass from the registry).
    """

    name: str
    width: int
    tables: Mapping[str, TableSpec] = field(default_factory=dict)
    one_per_machine: str = ""
    param_sets: Mapping[str, Mapping[str, str]] = field(default_factory=dict)
    check: Callable | None = None
    control: MachineControl | None = None
    arrays: tuple[ArraySpec, ...] = ()
    buses: Callable | None = None
    states: Callable | None = None
    finish: Callable | None = None
    fields: tuple[SystemField, ...] = ()
