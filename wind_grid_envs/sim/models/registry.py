"""The device-family registry: every family's declaration (:class:`.family.Family`), in state order.

Everything that enumerates the families is derived from :data:`FAMILIES`: the case tables and parameter sets the
loader accepts and their reference checks (:mod:`..case`), the "one device per machine" rules, each family's
state width and the family table (:func:`family_table`), the machines' control families (:mod:`.synchronous`),
the arena's blocks and the batch's structure (:mod:`..engine.arena`, :mod:`..engine.simulation`), ``System``'s
family fields and ``build_system``'s device steps (:mod:`..system`). Adding a model to a family is its family
module alone; adding a family is its module, its name in :data:`.layout.FAMILY_ORDER`, one line here and its
compiled pass in :func:`..engine.kernel.derivs` (its ``System`` fields, arena blocks and build steps come from its
declaration).
"""

from __future__ import annotations

import numpy as np

from . import busfreq, dfig, ieeest, pod, statcom, synchronous, wecc
from .family import Family, TableSpec
from .layout import FAMILY_ORDER, N_FAMILIES

#: every family's declaration, by family number (:data:`.layout.FAMILY_ORDER`)
FAMILIES: tuple[Family, ...] = (
    synchronous.FAMILY,
    *synchronous.CONTROL_FAMILIES,  # exciter, pss, governor
    dfig.FAMILY,
    statcom.FAMILY,
    pod.FAMILY,
    wecc.FAMILY,
    ieeest.FAMILY,
    busfreq.FAMILY,
)
if tuple(f.name for f in FAMILIES) != FAMILY_ORDER:  # pragma: no cover (a registry edit that breaks the order)
    raise ImportError(f"registry order {[f.name for f in FAMILIES]} differs from layout.FAMILY_ORDER {FAMILY_ORDER}")
#: every family's states per device, by family number
FAMILY_WIDTHS: tuple[int, ...] = tuple(f.width for f in FAMILIES)
#: every device table of a case: table name -> (its family, its spec)
DEVICE_TABLES: dict[str, tuple[Family, TableSpec]] = {}
for _f in FAMILIES:
    for _t, _spec in _f.tables.items():
        if _t in DEVICE_TABLES:  # pragma: no cover
            raise ImportError(f"table [{_t}] is declared by families {DEVICE_TABLES[_t][0].name} and {_f.name}")
        DEVICE_TABLES[_t] = (_f, _spec)
#: the parameter-set kinds of the families: kind -> spec (name -> check)
PARAM_SETS: dict[str, dict[str, str]] = {k: dict(v) for f in FAMILIES for k, v in f.param_sets.items()}
#: the "one device per machine" rule groups: group -> the tables whose rows count
ONE_PER_MACHINE: dict[str, list[str]] = {}
for _f in FAMILIES:
    if _f.one_per_machine:
        ONE_PER_MACHINE.setdefault(_f.one_per_machine, []).extend(_f.tables)


def family_table(counts: dict[int, int], widths: dict[int, int] | None = None) -> np.ndarray:
    """The family table (N_FAMILIES, 3) int64 of a system: each family's device count, first state and width.

    ``counts``: devices per family number (a family left out has none); ``widths``: a family's width in this
    system where it is not the family's own (:attr:`.family.MachineControl.model_width`). Each family's states
    are contiguous, in family-number order; every compiled pass takes a device's states at
    ``FT_STATE0 + j * FT_WIDTH`` of its family's row."""
    tab = np.zeros((N_FAMILIES, 3), np.int64)
    o = 0
    for f in range(N_FAMILIES):
        n = int(counts.get(f, 0))
        w = (widths or {}).get(f, FAMILY_WIDTHS[f])
        tab[f] = (n, o, w)
        o += n * w
    return tab
