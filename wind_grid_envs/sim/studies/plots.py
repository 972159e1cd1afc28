"""PI-only response figures of the paper's scenarios (matplotlib, PNG), as the PI curves of Figs. 10, 11, 16, 17.

Two-area cases (Figs. 10 and 11): P12 (tie power, area 1 to area 2), G1-G3 rotor-angle difference, wind-farm
voltage, wind-farm active power, DFIG rotor current, STATCOM reactive power. Zhangdong (Figs. 16 and 17): bus-15
voltage and current. Values are in MW, MVAr, pu and degrees.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def _save(fig, path: Path) -> None:
    tmp = path.with_name(path.stem + f".tmp{os.getpid()}" + path.suffix)
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


def scenario_panels(cols: dict, system) -> list[tuple[str, str, np.ndarray]]:
    """(title, unit, values) of every panel the paper shows for this system's scenario."""
    base = system.case.base_mva
    w = system.dfig_ids[0] if system.dfig_ids else None
    panels = []
    if "P_tie_area1to2_total" in cols:
        panels.append(("(a) active power from area 1 to area 2", "MW", cols["P_tie_area1to2_total"] * base))
    pair = system.case.header.get("angle_pair")
    if pair:
        panels.append(
            (f"(b) rotor angle G{pair[0]} - G{pair[1]}", "deg", np.degrees(cols[f"delta_G{pair[0]}_G{pair[1]}_rad"]))
        )
    if w is not None:
        panels.append(("(c) wind-farm voltage", "pu", cols[f"V_W{w}"]))
        panels.append(("(d) wind-farm active power", "MW", cols[f"P_W{w}"] * base))
        panels.append(("(e) DFIG rotor current", "pu", cols[f"Ir_W{w}"]))
    for s in system.statcom_ids:
        panels.append(("(f) STATCOM reactive power", "MVAr", cols[f"Q_S{s}"] * base))
    if not system.statcom_ids and w is not None:  # Zhangdong: Figs. 16 and 17 at the farm's 35 kV bus
        bus = system.case.header.get("farm_bus", 15)
        panels = [
            (f"bus-{bus} voltage (Fig. 16)", "pu", cols[f"V_B{bus}"]),
            (f"bus-{bus} current (Fig. 17)", "pu (100 MVA)", cols[f"I_W{w}"]),
            (f"bus-{bus} active power", "MW", cols[f"P_W{w}"] * base),
            ("DFIG rotor current", "pu", cols[f"Ir_W{w}"]),
        ]
    return panels


def plot_scenario(cols: dict, system, path: str | os.PathLike, title: str | None = None) -> Path:
    """Draw the scenario panels of one PI-only run into ``path`` (PNG, written atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = scenario_panels(cols, system)
    ncol = 2 if len(panels) > 1 else 1
    nrow = (len(panels) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(6 * ncol, 2.6 * nrow), squeeze=False, sharex=True)
    t = cols["t"]
    for ax, (name, unit, y) in zip(axes.flat, panels, strict=False):
        ax.plot(t, y, lw=1.2, label="PI only")
        ax.set_title(name, fontsize=10)
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    for ax in list(axes.flat)[len(panels) :]:
        ax.set_visible(False)
    axes.flat[0].legend(loc="best", fontsize=8)
    fig.suptitle(title or system.case.title, fontsize=11)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _save(fig, path)
    plt.close(fig)
    return path
