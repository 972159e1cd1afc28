"""The converter devices of a case: their rows and parameter vectors (:func:`device_tables`). Each family's
table schema, parameter assembly and steady state live in its module with its equations (:mod:`.dfig`,
:mod:`.statcom`); the names are re-exported here.
"""

from __future__ import annotations

import numpy as np

from ..case import Case, CaseError
from .converter_control import DeviceInitError
from .dfig import cp_optimum, dfig_parameters, dfig_steady_state, mppt_speed_range
from .layout import NDP, NSP
from .statcom import statcom_parameters, statcom_steady_state


def device_tables(case: Case):
    """Rows and parameter vectors of the case's farms and STATCOMs (empty arrays if none)."""
    farms, stats = [], []
    if case.has("dfig"):
        tb = case["dfig"]
        for i in range(len(tb)):
            row = tb.row(i)
            t = case.param_sets["dfig_types"][row["type"]]
            lo, hi = mppt_speed_range(t)
            if not lo <= row["wind_ms"] <= hi:
                raise CaseError(
                    f"case {case.name!r}: [dfig] row {i} wind_ms = {row['wind_ms']} m/s is outside the supported "
                    f"below-rated range [{lo:.2f}, {hi:.2f}] m/s"
                )
            vbus = float(case["bus"]["vn_kv"][case["bus"].index_of(int(row["bus"]))])
            if abs(vbus - t["vn_kv"]) > 1e-9 * t["vn_kv"]:
                raise CaseError(
                    f"case {case.name!r}: [dfig] row {i}: bus {int(row['bus'])} is at {vbus} kV but the turbine type "
                    f"{row['type']!r} has vn_kv = {t['vn_kv']} (connect the farm behind its collector transformer)"
                )
            farms.append((row, dfig_parameters(row, t, case.base_mva, case.freq_hz)))
    if case.has("statcom"):
        tb = case["statcom"]
        for i in range(len(tb)):
            row = tb.row(i)
            t = case.param_sets["statcom_types"][row["type"]]
            stats.append((row, statcom_parameters(row, t, case.base_mva, case.freq_hz)))
    dp = np.array([f[1] for f in farms], float).reshape(len(farms), NDP)
    sp = np.array([s[1] for s in stats], float).reshape(len(stats), NSP)
    return farms, stats, dp, sp


__all__ = [
    "DeviceInitError", "cp_optimum", "device_tables", "dfig_parameters", "dfig_steady_state", "mppt_speed_range",
    "statcom_parameters", "statcom_steady_state",
]  # fmt: skip
