"""ANDES 2.0 reference for IEEEST MODE 2 (bus frequency deviation): kundur_ieeest with IEEEST_1's MODE set to 2,
so its input is f - 1 of the BusFreq ANDES adds at bus 1 (Tf = 0.02 s, Tw = 0.1 s). Writes into tests/data:

* ``traj_kundur_ieeest_mode2_fault8_h0.002.csv``: the bus-8 fault (1.0-1.1 s, rf = 0, xf = 1e-4 pu; the shipped
  Toggler off), h = 2 ms, 10 s, every 5th step (10 ms; duplicate event instants dropped). Columns: t,
  omega_G1..G4 (pu), f_BusFreq_B1 (pu), sig_IEEEST1 (= f - 1, pu), vsout_IEEEST1 (pu), V_B1..V_B10 (pu);
* ``kundur_ieeest_mode2_eigenvalues.csv``: the state matrix's eigenvalues at the power flow (columns k, real,
  imag).

    python tools/andes_ieeest_mode2_reference.py   # in a venv with andes==2.0.0 (the validation extra; GPL,
                                                   # a reference only: nothing of it is imported by the package)
"""

from __future__ import annotations

from pathlib import Path

import andes
import numpy as np

DATA = Path(__file__).resolve().parent.parent / "tests" / "data"


def _load(fault: bool):
    ss = andes.load(andes.get_case("kundur/kundur_ieeest.xlsx"), no_output=True, default_config=True, setup=False)
    ss.IEEEST.MODE.v[0] = 2
    if fault:
        ss.add("Fault", {"idx": "Fault_bus8", "bus": 8, "tf": 1.0, "tc": 1.1, "xf": 1e-4, "rf": 0.0})
    ss.setup()
    ss.Toggler.u.v[:] = 0
    assert int(ss.IEEEST.MODE.v[0]) == 2
    return ss


def main() -> None:
    andes.config_logger(stream_level=50)
    ss = _load(fault=True)
    ss.TDS.config.tstep = 0.002
    ss.TDS.config.tf = 10.0
    ss.TDS.config.no_tqdm = 1
    ss.PFlow.run()
    ss.TDS.run(no_summary=True)
    ts = ss.dae.ts
    t, keep = np.unique(ts.t, return_index=True)
    sel = keep[::5]
    cols = {"t": ts.t[sel]}
    g = ss.GENROU
    for i in range(4):
        cols[f"omega_G{i + 1}"] = ts.x[sel, g.omega.a[i]]
    cols["f_BusFreq_B1"] = ts.y[sel, ss.BusFreq.f.a[0]]
    cols["sig_IEEEST1"] = ts.y[sel, ss.IEEEST.sig.a[0]]
    cols["vsout_IEEEST1"] = ts.y[sel, ss.IEEEST.vsout.a[0]]
    for i in range(10):
        cols[f"V_B{i + 1}"] = ts.y[sel, ss.Bus.v.a[i]]
    names = list(cols)
    out = DATA / "traj_kundur_ieeest_mode2_fault8_h0.002.csv"
    np.savetxt(out, np.column_stack([cols[n] for n in names]), delimiter=",", header=",".join(names), comments="",
               fmt="%.9g")  # fmt: skip
    print(f"wrote {out} ({len(sel)} rows); BusFreq {ss.BusFreq.idx.v} Tf {ss.BusFreq.Tf.v} Tw {ss.BusFreq.Tw.v}")
    ss = _load(fault=False)
    ss.PFlow.run()
    ss.TDS.init()
    ss.EIG.run()
    mu = np.asarray(ss.EIG.mu)
    mu = mu[np.lexsort((mu.imag, mu.real))]
    out = DATA / "kundur_ieeest_mode2_eigenvalues.csv"
    np.savetxt(out, np.column_stack([np.arange(1, len(mu) + 1), mu.real, mu.imag]), delimiter=",",
               header="k,real,imag", comments="", fmt=["%d", "%.10g", "%.10g"])  # fmt: skip
    print(f"wrote {out} ({len(mu)} eigenvalues); ANDES {andes.__version__}")


if __name__ == "__main__":
    main()
