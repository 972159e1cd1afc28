"""The WECC second-generation generic type-3 wind plant: REGCA1 + REECA1 + REPCA1 + WTDTA1 + WTARA1 +
WTPTA1 + WTTQA1, one module per block, assembled into one device of the engine's device table (:mod:`.chain`).

Sources: WECC Renewable Energy Modeling Task Force, "WECC Second Generation Wind Turbine Models" (2014), and the
PSS/E 34 Model Library's REGCA1, REECA1, REPCA1, WTDTA1, WTARA1, WTPTA1, WTTQA1. Where the specification leaves
a choice open (the order of limits and freezes, the hold timers), the blocks follow ANDES 2.0's reading, the
reference the chain is validated against (tests/test_wecc.py; each module's docstring names its departures).
Units: per unit on the plant's MVA base (``sn_mva``) and its terminal voltage; time in s; pitch in degrees; PSS/E
signs (a positive reactive current injects Q).
"""

from .chain import *  # noqa: F403
from .chain import (  # noqa: F401  (named for readers and linters)
    LINEARISATION_KINK_TOL,
    PARAM_COLUMNS,
    PARAM_DEFAULTS,
    TABLE_MODEL,
    TABLE_SCHEMAS,
    WSIG_I,
    WSIG_IPCMD,
    WSIG_IQCMD,
    WSIG_PE,
    WSIG_QE,
    WSIG_V,
    WSIG_WG,
    chain_parameters,
    linearisation_parameters,
    plant_tables,
    wecc_algebra,
    wecc_clamp,
    wecc_eval,
    wecc_parameters,
    wecc_signal,
    wecc_steady_state,
    wecc_update,
)
from .indices import *  # noqa: F403
from .indices import NS_WECC, NWP
from .regca1 import lvg_gain, lvpl_limit, regca1_currents, wecc_current_jac  # noqa: F401
from .repca1 import plant_inputs  # noqa: F401
from .wttqa1 import speed_curve  # noqa: F401


def _check_plants(case) -> None:
    """Each REGCA1 is its [generator]'s converter (on the generator's bus, the generator without a synchronous
    machine), one plant per bus, and every chain complete (:func:`plant_tables`)."""
    from ..schema import CaseError

    if case.has("regca1"):
        reg, gen = case["regca1"], case["generator"]
        gen_bus = {int(g): int(b) for g, b in zip(gen["id"], gen["bus"], strict=True)}
        mach_gens = {int(g) for t in ("genrou", "gencls") if case.has(t) for g in case[t]["gen"]}
        for i in range(len(reg)):
            g, b = int(reg["gen"][i]), int(reg["bus"][i])
            if gen_bus.get(g) != b:
                raise CaseError(f"case {case.name!r}: table [regca1] row {i}: gen {g} is not a [generator] on bus {b}")
            if g in mach_gens:
                raise CaseError(f"case {case.name!r}: table [regca1] row {i}: generator {g} also has a synchronous "
                                "machine")  # fmt: skip
        for i in range(len(reg)):
            for k in range(i):
                if reg["bus"][i] == reg["bus"][k]:
                    raise CaseError(f"case {case.name!r}: table [regca1] rows {k} and {i}: two plants on bus "
                                    f"{reg['bus'][i]}")  # fmt: skip
    plant_tables(case)


def _family():
    import numpy as np

    from ..family import REF_BRANCH, REF_BUS, ArraySpec, Family, SystemField, TableSpec

    refs = {"regca1": {"bus": REF_BUS}, "repca1": {"line": REF_BRANCH}}
    arrays = (
        ArraySpec(
            "wecc_a",
            "i",
            "shared",
            2,
            "each plant's active buses: terminal, measured branch's two ends (n, 3)",
            columns=3,
        ),  # fmt: skip
        ArraySpec(
            "wecc_params", "f", "system", 2, "WECC plant parameters and set points (n, NWP), plant base", columns=NWP
        ),  # fmt: skip
    )
    fields = (
        SystemField("wecc_ids", list, "the plants' REGCA1 ids"),
        SystemField("wecc_bus", lambda: np.zeros(0, np.int64), "each plant's terminal bus position"),
    )
    from .assembly import assembly_buses, assembly_states

    return Family("wecc", NS_WECC, tables={t: TableSpec(s, refs.get(t, {})) for t, s in TABLE_SCHEMAS.items()},
                  check=_check_plants, arrays=arrays, buses=assembly_buses, states=assembly_states,
                  fields=fields)  # fmt: skip


#: the family's declaration (:mod:`..family`): the seven WECC tables make one plant (a device) per REGCA1 row
FAMILY = _family()
