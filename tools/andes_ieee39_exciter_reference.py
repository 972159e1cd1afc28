"""Extract ANDES 2.0's IEEEX1 and IEEEST internals on the 39-bus bus-16 fault (h = 2 ms) into
``tests/data/andes_ieee39_fault16_controls.csv``: the evidence for how ANDES's IEEEX1 limits its regulator.

    python tools/andes_ieee39_exciter_reference.py   # in a venv with andes (the optional, GPL, reference only)

Columns, 0.9-3.0 s, every ANDES step (duplicate event instants dropped): t, then for G6 and G7 the regulator
output LA_y (pu), the exciter voltage vp (pu), the sensed voltage LS_y (pu) and the IEEEST output vsout (pu).
"""

from __future__ import annotations

from pathlib import Path

import andes
import numpy as np

OUT = Path(__file__).resolve().parent.parent / "tests" / "data" / "andes_ieee39_fault16_controls.csv"


def main() -> None:
    andes.config_logger(stream_level=50)
    ss = andes.load(andes.get_case("ieee39/ieee39_full.xlsx"), no_output=True, default_config=True, setup=False)
    ss.add("Fault", {"idx": "F1", "bus": 16, "tf": 1.0, "tc": 1.1, "xf": 1e-4, "rf": 0.0})
    ss.setup()
    ss.Toggler.u.v[:] = 0
    ss.TDS.config.tstep = 0.002
    ss.TDS.config.tf = 3.0
    ss.TDS.config.no_tqdm = 1
    ss.PFlow.run()
    ss.TDS.run(no_summary=True)
    ts, e, p = ss.dae.ts, ss.IEEEX1, ss.IEEEST
    t, keep = np.unique(ts.t, return_index=True)
    sel = keep[(t >= 0.9 - 1e-9)]
    cols = {"t": ts.t[sel]}
    for k in (5, 6):
        cols[f"LA_y_G{k + 1}"] = ts.x[sel, e.LA_y.a[k]]
        cols[f"vp_G{k + 1}"] = ts.x[sel, e.vp.a[k]]
        cols[f"LS_y_G{k + 1}"] = ts.x[sel, e.LS_y.a[k]]
        cols[f"vsout_G{k + 1}"] = ts.y[sel, p.vsout.a[k]]
    names = list(cols)
    np.savetxt(OUT, np.column_stack([cols[n] for n in names]), delimiter=",", header=",".join(names), comments="",
               fmt="%.9g")  # fmt: skip
    print(f"wrote {OUT} ({len(sel)} rows); ANDES {andes.__version__}")


if __name__ == "__main__":
    main()
