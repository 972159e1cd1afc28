"""Network admittance matrix and branch flows (positive sequence, system per unit).

Branches are pi sections. A transformer or tapped line carries a complex ratio t = tap * exp(j*phase) on its
from side, with the usual convention (e.g. MATPOWER's manual, eq. 3.2):

    I_f = (y_s + j b/2) / |t|^2 * V_f - y_s / conj(t) * V_t
    I_t = -y_s / t * V_f + (y_s + j b/2) * V_t,        y_s = 1 / (r + j x)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse
import scipy.sparse.linalg as sparse_linalg

from ..case import Case


@dataclass
class Branches:
    """All in-service-able branches of a case (lines then transformers), as arrays over branches."""

    ids: list[str]
    f: np.ndarray  # from-bus position (0-based)
    t: np.ndarray  # to-bus position
    yff: np.ndarray
    yft: np.ndarray
    ytf: np.ndarray
    ytt: np.ndarray
    in_service: np.ndarray  # bool

    def __len__(self) -> int:
        return len(self.ids)

    def index(self, ident: str) -> int:
        try:
            return self.ids.index(ident)
        except ValueError:
            raise KeyError(f"unknown branch {ident!r}; known: {', '.join(self.ids)}") from None


def bus_positions(case: Case) -> dict[int, int]:
    """Map bus id -> 0-based position in the bus table."""
    return {int(b): i for i, b in enumerate(case["bus"]["id"])}


def build_branches(case: Case) -> Branches:
    pos = bus_positions(case)
    ids, f, t, yff, yft, ytf, ytt, ins = [], [], [], [], [], [], [], []
    for name in ("line", "transformer"):
        if not case.has(name):
            continue
        tb = case[name]
        b_col = tb["b_pu"] if "b_pu" in tb.columns else np.zeros(len(tb))
        for i in range(len(tb)):
            ys = 1.0 / complex(tb["r_pu"][i], tb["x_pu"][i])
            ratio = tb["tap"][i] * np.exp(1j * np.deg2rad(tb["phase_deg"][i]))
            bc = 1j * b_col[i] / 2.0
            ids.append(str(tb["id"][i]))
            f.append(pos[int(tb["from_bus"][i])])
            t.append(pos[int(tb["to_bus"][i])])
            yff.append((ys + bc) / abs(ratio) ** 2)
            yft.append(-ys / np.conj(ratio))
            ytf.append(-ys / ratio)
            ytt.append(ys + bc)
            ins.append(bool(tb["in_service"][i]))
    return Branches(
        ids,
        np.array(f, dtype=np.int64),
        np.array(t, dtype=np.int64),
        np.array(yff, dtype=complex),
        np.array(yft, dtype=complex),
        np.array(ytf, dtype=complex),
        np.array(ytt, dtype=complex),
        np.array(ins, dtype=bool),
    )


def build_ybus(case: Case, branches: Branches, in_service: np.ndarray | None = None) -> np.ndarray:
    """Bus admittance matrix of branches and shunts (loads and machines are added by the dynamic model)."""
    n = len(case["bus"])
    y = np.zeros((n, n), dtype=complex)
    on = branches.in_service if in_service is None else in_service
    for k in np.nonzero(on)[0]:
        i, j = branches.f[k], branches.t[k]
        y[i, i] += branches.yff[k]
        y[i, j] += branches.yft[k]
        y[j, i] += branches.ytf[k]
        y[j, j] += branches.ytt[k]
    if case.has("shunt"):
        pos = bus_positions(case)
        sh = case["shunt"]
        for i in range(len(sh)):
            k = pos[int(sh["bus"][i])]
            y[k, k] += complex(sh["g_pu"][i], sh["b_pu"][i])
    return y


def branch_flows(branches: Branches, v: np.ndarray, k: np.ndarray | list[int]):
    """Complex power (S_from, S_to) entering branches ``k`` at each end; ``v`` is (..., n_bus) complex."""
    k = np.asarray(k)
    vf = v[..., branches.f[k]]
    vt = v[..., branches.t[k]]
    i_f = branches.yff[k] * vf + branches.yft[k] * vt
    i_t = branches.ytf[k] * vf + branches.ytt[k] * vt
    return vf * np.conj(i_f), vt * np.conj(i_t)


#: from this many buses on, the network is factorised sparse (SuperLU) rather than inverted dense (LAPACK):
#: measured side by side on this project's machine, the dense inverse is faster on the 39-bus system (0.10 vs
#: 0.33 ms) and slower from the 118-bus one on (0.74 vs 0.56 ms; 300 buses 8.7 vs 1.5 ms; its cost grows as n^3)
SPARSE_MIN_BUSES = 100


def inverse_columns(y: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """The columns ``cols`` of ``inv(y)`` (n, len(cols)): the impedances seen from those buses, which is all the
    engine's network reduction needs. Below :data:`SPARSE_MIN_BUSES` buses a dense inverse; from there on a
    sparse LU factorisation of ``y`` (scipy's SuperLU) solved for the unit vectors of ``cols``, so a topology
    change costs about O(nnz(L + U) len(cols)) instead of O(n^3). Raises ``numpy.linalg.LinAlgError`` if ``y``
    is singular."""
    n = y.shape[0]
    cols = np.asarray(cols, np.int64)
    if n < SPARSE_MIN_BUSES:
        return np.linalg.inv(y)[:, cols]
    try:
        lu = sparse_linalg.splu(sparse.csc_matrix(y))
    except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
        raise np.linalg.LinAlgError(str(exc)) from None
    rhs = np.zeros((n, len(cols)), complex)
    rhs[cols, np.arange(len(cols))] = 1.0
    z = lu.solve(rhs)
    if not np.all(np.isfinite(z)):
        raise np.linalg.LinAlgError("the factorised network gives non-finite impedances")
    return z
