"""``build_system``'s steps for the WECC plants (:attr:`..family.Family.buses`, ``states``): each plant's
buses, parameters and initial states from its seven tables and the power flow."""

from __future__ import annotations

import numpy as np

from ..schema import CaseError, InitError
from .chain import chain_parameters, plant_tables, wecc_steady_state
from .indices import NWP, STATE_MASK, STATE_NAMES, WP_SRATIO


def plant_buses(case, plants, bus_pos, pf, nl_bus) -> tuple[list[int], list[tuple[int, int]], list[complex]]:
    """Bus positions of each WECC plant's terminal and of its REPCA1 branch's from and to ends, and that branch's
    series impedance r + jx (system pu, from its [line] or [transformer] row: REPCA1 measures through it)."""
    buses, line_ends, z_lines = [], [], []
    for chain in plants:
        b = bus_pos[int(chain["regca1"]["bus"])]
        if b in nl_bus:
            raise CaseError(f"case {case.name!r}: REGCA1 {chain['regca1']['id']} shares bus "
                            f"{chain['regca1']['bus']} with a voltage-dependent load (not supported)")  # fmt: skip
        name = str(chain["repca1"]["line"])
        k = pf.branches.index(name)
        tb = next(t for t in ("line", "transformer") if case.has(t) and name in {str(i) for i in case[t]["id"]})
        row = case[tb].row(case[tb].index_of(name))
        buses.append(b)
        line_ends.append((int(pf.branches.f[k]), int(pf.branches.t[k])))
        z_lines.append(complex(row["r_pu"], row["x_pu"]))
    return buses, line_ends, z_lines


def assembly_buses(ctx) -> None:
    """The plants' tables and buses: each terminal, then each measured branch's two ends, are active."""
    plants = plant_tables(ctx.case)
    bus, line, z = plant_buses(ctx.case, plants, ctx.bus_pos, ctx.pf, ctx.nl_bus)
    ctx.wecc = (plants, bus, line, z)
    ctx.arrays["wecc_bus"] = np.array(bus, np.int64)
    ctx.need_buses(list(bus) + [b for ends in line for b in ends])


def assembly_states(ctx) -> None:
    """The plants' parameters and states (after the PODs'): each at its generator's power-flow injection, the
    measured branch's current from its series impedance (as REPCA1 measures it); their active-bus map."""
    case, pf = ctx.case, ctx.pf
    plants, wecc_bus, wecc_line, z_lines = ctx.wecc
    wp = np.zeros((len(plants), NWP))
    ids = []
    for j, chain in enumerate(plants):
        rid = int(chain["regca1"]["id"])
        where = f"case {case.name!r}: WECC plant (REGCA1 {rid})"
        z_line = z_lines[j]
        try:
            p = chain_parameters(chain, case.base_mva, z_line, where)
            b = wecc_bus[j]
            f, t = wecc_line[j]
            v1 = pf.v[f]
            i_line = (v1 - pf.v[t]) / z_line
            x = wecc_steady_state(
                p, pf.s_unit[int(chain["regca1"]["gen"])] / p[WP_SRATIO], complex(pf.v[b]), i_line, v1, where
            )
        except ValueError as e:
            raise InitError(str(e)) from None
        wp[j] = p
        ids.append(rid)
        ctx.add_states(x, [f"{n}_R{rid}" for n in STATE_NAMES], STATE_MASK)
    wecc_a = np.array([[ctx.active.index(b), ctx.active.index(f), ctx.active.index(t)]
                       for b, (f, t) in zip(wecc_bus, wecc_line, strict=True)], np.int64).reshape(-1, 3)  # fmt: skip
    ctx.arrays.update(wecc_ids=ids, wecc_params=wp, wecc_a=wecc_a)
