"""Open-loop replay of a WECC type-3 plant (:mod:`..models.wecc`): the chain alone, driven by recorded network
voltages (e.g. another simulator's), so its equations are checked without the network's feedback.

The terminal and measured-branch voltages are interpolated linearly between the recorded samples (a jump between
two samples close in time, as at a fault's application, is followed within their interval); each interval is
integrated with ``n_sub`` RK4 steps, with the chain's clamps and discrete memory updated after each, as the
engine does.
"""

from __future__ import annotations

import numpy as np

from ..models import wecc as wecc_model

#: signals returned by :func:`replay` (plant base; ``Iqcmd`` with the PSS/E sign)
SIGNALS = ("Pe", "Qe", "Ipcmd", "Iqcmd", "Ipout", "Iqout", "Pord", "Pref", "wt", "wg", "Tshaft", "Pm", "theta",
           "wref")  # fmt: skip


def replay(p: np.ndarray, x0: np.ndarray, t: np.ndarray, v_term: np.ndarray, v_from: np.ndarray,
           v_to: np.ndarray, n_sub: int = 4) -> dict[str, np.ndarray]:  # fmt: skip
    """Integrate one plant (parameters ``p``, initial state ``x0``, :data:`..models.wecc.NS_WECC` long) through
    the samples ``t`` (s, increasing) of its terminal voltage ``v_term`` and of its REPCA1 branch's end voltages
    ``v_from``, ``v_to`` (complex, system pu). Returns :data:`SIGNALS` at every sample, and ``t``."""
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) < 0):
        raise ValueError("replay: t must be a 1-D increasing array of at least two samples")
    if n_sub < 1:
        raise ValueError(f"replay: n_sub must be >= 1, got {n_sub}")
    volts = np.stack([np.asarray(v, complex) for v in (v_term, v_from, v_to)], axis=1)
    if volts.shape[0] != t.size or not np.all(np.isfinite(volts)):
        raise ValueError("replay: the voltages must be finite and have one sample per time")
    wa = np.array([[0, 1, 2]], np.int64)
    x = np.array(x0, float)
    alg = np.empty(wecc_model.N_ALG)
    out = np.empty((t.size, len(SIGNALS)))

    def inputs(va):
        return wecc_model.plant_inputs(va, wa, 0, p)

    def record(i, va):
        vm, vcomp, pl, ql = inputs(va)
        wecc_model.wecc_algebra(x, 0, p, vm, vcomp, pl, ql, 1.0, alg)
        w = wecc_model
        out[i] = (alg[2], alg[3], alg[4], alg[5], alg[0], alg[1], x[w.WS_PORD], alg[6], x[w.WS_WT], x[w.WS_WG],
                  x[w.WS_TSH], alg[7], x[w.WS_THETA], x[w.WS_WREF])  # fmt: skip

    k = [np.zeros_like(x) for _ in range(4)]
    record(0, volts[0])
    for i in range(t.size - 1):
        h = (t[i + 1] - t[i]) / n_sub
        dv = volts[i + 1] - volts[i]
        for s in range(n_sub):
            a0 = s / n_sub
            for st, (frac, xin) in enumerate(((0.0, None), (0.5, 0), (0.5, 1), (1.0, 2))):
                xs = x if xin is None else x + (1.0 if frac == 1.0 else 0.5) * h * k[xin]
                vm, vcomp, pl, ql = inputs(volts[i] + (a0 + frac / n_sub) * dv)
                wecc_model.wecc_eval(xs, 0, p, vm, vcomp, pl, ql, 1.0, k[st], alg)
            x = x + h / 6.0 * (k[0] + 2.0 * k[1] + 2.0 * k[2] + k[3])
            wecc_model.wecc_clamp(x, 0, p)
            vm, vcomp, pl, ql = inputs(volts[i] + (a0 + 1.0 / n_sub) * dv)
            wecc_model.wecc_algebra(x, 0, p, vm, vcomp, pl, ql, 1.0, alg)
            wecc_model.wecc_update(x, 0, p, h, alg)
        record(i + 1, volts[i + 1])
    res = {name: out[:, c] for c, name in enumerate(SIGNALS)}
    res["t"] = t
    return res
