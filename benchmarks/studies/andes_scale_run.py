"""One ANDES 2.0 run of the scale benchmark (:mod:`benchmarks.studies.perf_scale`), in ANDES's own interpreter.

ANDES is GPL: this script only drives it as an external program (it is run as a subprocess by a Python that has
the ``validation`` extra, or ``--andes-python``), and the project never imports it. Input: a JSON job on the
command line (the file, its DYR file, the GENCLS machines to add for a MATPOWER case, the fault bus, the end
time, the step, the machine whose speed is sampled); output: one JSON line with the wall times (load and power
flow, TDS initialisation, TDS run) and the sampled speed.
"""

from __future__ import annotations

import json
import sys
import time

import andes
import numpy as np


def main(job: dict) -> dict:
    andes.config_logger(stream_level=40)
    t0 = time.perf_counter()
    kw = {"setup": False, "no_output": True, "default_config": True}
    if job.get("dyr"):
        kw["addfile"] = job["dyr"]
    ss = andes.load(job["file"], **kw)
    gens = []
    for model in (ss.PV, ss.Slack):
        gens += [(int(b), i, float(u)) for i, b, u in zip(model.idx.v, model.bus.v, model.u.v, strict=True)]
    order = sorted((g for g in gens if g[2] > 0), key=lambda g: (g[0], str(g[1])))
    by_bus: dict[int, list] = {}
    for b, i, _ in order:
        by_bus.setdefault(b, []).append(i)
    for m in job.get("gencls", []):  # a MATPOWER case: the project's default machines, same data
        gen_idx = by_bus[m["bus"]][m["nth"]]
        ss.add("GENCLS", {"idx": f"GC{m['id']}", "bus": m["bus"], "gen": gen_idx, "Sn": m["Sn"], "Vn": m["Vn"],
                          "M": m["M"], "D": m["D"], "ra": m["ra"], "xd1": m["xd1"]})  # fmt: skip
    ss.add("Fault", {"bus": job["bus"], "tf": 1.0, "tc": 1.1, "rf": 0.0, "xf": 1e-4})
    ss.setup()
    ok = ss.PFlow.run()
    t1 = time.perf_counter()
    ss.TDS.config.tf = job["tf"]
    ss.TDS.config.no_tqdm = 1
    if job.get("h"):
        ss.TDS.config.tstep = job["h"]
        ss.TDS.config.fixt = 1
        ss.TDS.config.shrinkt = 0
    ss.TDS.init()
    t2 = time.perf_counter()
    ss.TDS.run(no_summary=True)
    t3 = time.perf_counter()
    out = {"pflow_ok": bool(ok), "t_end": float(ss.dae.t), "load_pflow_s": t1 - t0, "tds_init_s": t2 - t1,
           "tds_run_s": t3 - t2,
           "buses": int(ss.Bus.n), "steps": int(ss.dae.ts.t.shape[0]) if ss.dae.ts.t is not None else 0,
           "h": float(ss.TDS.config.tstep), "models": {k: int(v.n) for k, v in ss.models.items() if v.n}}  # fmt: skip
    bus = job.get("sample_bus")
    if bus is not None:  # the speed of the first synchronous machine on that bus
        syn = next(m for m in (ss.GENROU, ss.GENCLS) if m.n and bus in list(m.bus.v))
        k = list(syn.bus.v).index(bus)
        t = np.asarray(ss.dae.ts.t)
        w = np.asarray(ss.dae.ts.x[:, syn.omega.a[k]])
        out["omega"] = np.interp(np.asarray(job["t_eval"]), t, w).tolist()
    return out


if __name__ == "__main__":
    print(json.dumps(main(json.loads(sys.argv[1]))))
