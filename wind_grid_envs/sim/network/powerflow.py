"""Newton-Raphson power flow in polar coordinates (dense below 100 buses, sparse from there on).

Mismatch and Jacobian as in Tinney & Hart (1967) / Kundur, Power System Stability and Control, section 6.4:
slack bus fixes |V| and angle, PV buses fix P and |V|, PQ buses fix P and Q. Loads are constant power here; their
voltage dependence only enters the dynamic simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sparse
import scipy.sparse.linalg as sparse_linalg

from ..case import Case
from .network import SPARSE_MIN_BUSES, Branches, build_branches, build_ybus, bus_positions


class PowerFlowError(RuntimeError):
    """The power flow did not converge; the message gives the iteration count and the worst bus."""


@dataclass
class PowerFlowResult:
    v: np.ndarray  # complex bus voltages, pu, bus-table order
    s_gen: np.ndarray  # complex generation per bus (pu, system base)
    s_load: np.ndarray  # complex constant-power load per bus
    ybus: np.ndarray
    branches: Branches
    iterations: int
    mismatch: float
    s_unit: dict = field(default_factory=dict)  # generator id -> its complex output (pu), :func:`dispatch`

    @property
    def vm(self) -> np.ndarray:
        return np.abs(self.v)

    @property
    def va_rad(self) -> np.ndarray:
        return np.angle(self.v)


def solve_power_flow(
    case: Case,
    tol: float = 1e-12,
    max_iter: int = 30,
    extra_pq: dict[int, complex] | None = None,
    extra_pv: dict[int, tuple[float, float]] | None = None,
) -> PowerFlowResult:
    """Solve the case's power flow.

    :param tol: convergence tolerance on the largest P/Q mismatch, pu on the system base. A case whose
        mismatch cannot get below it in floating point (large per-unit powers and admittances, thousands of buses)
        has converged when the mismatch lies within its floating-point floor, :func:`mismatch_floor`, and has
        stopped falling (or ``max_iter`` is reached).
    :param max_iter: Newton iterations before :class:`PowerFlowError` is raised.
    :param extra_pq: constant complex injections (pu) by bus position, e.g. a wind farm's output.
    :param extra_pv: (P injection, |V| set-point) by bus position: voltage-controlled buses such as a STATCOM's.
    """
    pos = bus_positions(case)
    n = len(pos)
    branches = build_branches(case)
    ybus = build_ybus(case, branches)
    s_load = np.zeros(n, dtype=complex)
    if case.has("load"):
        ld = case["load"]
        for i in range(len(ld)):
            s_load[pos[int(ld["bus"][i])]] += complex(ld["p_pu"][i], ld["q_pu"][i])
    gen = case["generator"]
    kind = np.full(n, 3)  # 1 slack, 2 PV, 3 PQ
    p_sched = -s_load.real.copy()
    q_sched = -s_load.imag.copy()
    vm = np.array(case["bus"]["v0_pu"], dtype=float)
    va = np.array(case["bus"]["a0_rad"], dtype=float)
    for i in range(len(gen)):
        k = pos[int(gen["bus"][i])]
        p_sched[k] += gen["p_pu"][i]
        if gen["kind"][i] == "pq":  # a constant injection P + jQ (a converter plant at its set-points)
            q_sched[k] += gen["q_pu"][i]
            continue
        if gen["kind"][i] == "slack":  # a pv generator on the slack bus keeps it the slack bus
            kind[k] = 1
            va[k] = gen["angle_rad"][i]
        else:
            kind[k] = min(kind[k], 2)
        vm[k] = gen["v_pu"][i]
    for k, sk in (extra_pq or {}).items():
        p_sched[k] += sk.real
        q_sched[k] += sk.imag
    for k, (pk, vk) in (extra_pv or {}).items():
        if kind[k] == 1:
            raise PowerFlowError(f"case {case.name!r}: a voltage-controlled device sits on the slack bus")
        kind[k] = 2
        p_sched[k] += pk
        vm[k] = vk
    pv = np.nonzero(kind == 2)[0]
    pq = np.nonzero(kind == 3)[0]
    pvpq = np.concatenate([pv, pq])
    ysparse = sparse.csr_matrix(ybus) if n >= SPARSE_MIN_BUSES else None
    mis = np.inf
    for it in range(max_iter + 1):
        v = vm * np.exp(1j * va)
        s = v * np.conj(ybus @ v if ysparse is None else ysparse @ v)
        dp = p_sched - s.real
        dq = q_sched - s.imag
        f = np.concatenate([dp[pvpq], dq[pq]])
        prev, mis = mis, (float(np.max(np.abs(f))) if f.size else 0.0)
        if not np.isfinite(mis):
            break
        # converged: below the tolerance, or (a tolerance below this case's rounding) within the floating-point
        # floor and no longer falling (Newton's quadratic fall has stopped), or within it after max_iter
        at_floor = mis < 1e-6 and mis <= mismatch_floor(ybus, v) and (mis > 0.5 * prev or it == max_iter)
        if mis < tol or at_floor:
            s_gen = s + s_load
            return PowerFlowResult(v, s_gen, s_load, ybus, branches, it, mis, dispatch(case, pos, s_gen))
        if it == max_iter:
            break
        try:
            dx = _newton_step(ybus, ysparse, v, pvpq, pq, f)
        except np.linalg.LinAlgError as exc:
            raise PowerFlowError(f"case {case.name!r}: singular power-flow Jacobian at iteration {it}") from exc
        va[pvpq] += dx[: len(pvpq)]
        vm[pq] += dx[len(pvpq) :]
    worst = int(np.argmax(np.abs(np.nan_to_num(np.concatenate([dp, dq]), nan=np.inf)))) % n
    floor = mismatch_floor(ybus, v) if np.all(np.isfinite(v)) else float("nan")
    raise PowerFlowError(
        f"case {case.name!r}: power flow did not converge in {max_iter} iterations "
        f"(largest mismatch {mis:.3g} pu at bus {int(case['bus']['id'][worst])}; the tolerance is {tol:.3g} pu and "
        f"this case's floating-point floor {floor:.3g} pu)"
    )


def _newton_step(ybus, ysparse, v, pvpq, pq, f) -> np.ndarray:
    """The Newton correction (d angle at pv and pq buses, d |V| at pq buses) from the Jacobian of dS/dVa and
    dS/dVm (MATPOWER's dSbus_dV formulation): dense below :data:`.network.SPARSE_MIN_BUSES` buses, sparse (scipy
    SuperLU) from there on, where the dense products cost O(n^3) per iteration."""
    vn = v / np.abs(v)
    if ysparse is None:
        ibus = ybus @ v
        dv = np.diag(v)
        dva = 1j * dv @ np.conj(np.diag(ibus) - ybus @ dv)
        dvm = dv @ np.conj(ybus @ np.diag(vn)) + np.conj(np.diag(ibus)) @ np.diag(vn)
        j11 = dva[np.ix_(pvpq, pvpq)].real
        j12 = dvm[np.ix_(pvpq, pq)].real
        j21 = dva[np.ix_(pq, pvpq)].imag
        j22 = dvm[np.ix_(pq, pq)].imag
        return np.linalg.solve(np.block([[j11, j12], [j21, j22]]), f)
    ibus = ysparse @ v
    dv, di = sparse.diags(v), sparse.diags(ibus)
    dva = (1j * dv @ (di - ysparse @ dv).conj()).tocsr()
    dvm = (dv @ (ysparse @ sparse.diags(vn)).conj() + di.conj() @ sparse.diags(vn)).tocsr()
    jac = sparse.bmat(
        [[dva[pvpq][:, pvpq].real, dvm[pvpq][:, pq].real], [dva[pq][:, pvpq].imag, dvm[pq][:, pq].imag]],
        format="csc",
    )
    try:
        dx = sparse_linalg.spsolve(jac, f)
    except RuntimeError as exc:
        raise np.linalg.LinAlgError(str(exc)) from None
    if not np.all(np.isfinite(dx)):
        raise np.linalg.LinAlgError("singular Jacobian")
    return dx


def dispatch(case: Case, pos: dict, s_gen: np.ndarray) -> dict[int, complex]:
    """Each generator's output (pu, system base) from the generation ``s_gen`` at its bus.

    A generator alone on its bus takes the bus's generation. Where several share a bus (each with its own
    machine), a pq generator keeps its P + jQ and a pv generator its P; the slack generator, or else the bus's
    first pv (or first) generator, takes the rest of the bus's P; the reactive power left after the pq generators
    is shared by the voltage-controlling (slack, pv) ones in proportion to their ``q_share`` (the importers give
    the Q range: MATPOWER and PSS/E share a plant's Q at one fraction of each machine's range, the same split when
    the limits are symmetric).
    """
    gen = case["generator"]
    share = gen["q_share"]
    at: dict[int, list[int]] = {}
    for i in range(len(gen)):
        at.setdefault(pos[int(gen["bus"][i])], []).append(i)
    out: dict[int, complex] = {}
    for b, rows in at.items():
        if len(rows) == 1:
            out[int(gen["id"][rows[0]])] = complex(s_gen[b])
            continue
        kinds = [gen["kind"][i] for i in rows]
        bal = next((rows[kinds.index(k)] for k in ("slack", "pv") if k in kinds), rows[0])
        p = {i: float(gen["p_pu"][i]) for i in rows if i != bal}
        p[bal] = float(s_gen[b].real) - sum(p.values())
        q_fixed = {i: float(gen["q_pu"][i]) for i in rows if gen["kind"][i] == "pq" and i != bal}
        ctl = [i for i in rows if gen["kind"][i] != "pq"] or [bal]
        q_rest = float(s_gen[b].imag) - sum(q_fixed.values())
        w = sum(float(share[i]) for i in ctl)
        q = q_fixed | {i: q_rest * float(share[i]) / w for i in ctl}
        for i in rows:
            out[int(gen["id"][i])] = complex(p[i], q.get(i, 0.0))
    return out


def mismatch_floor(ybus: np.ndarray, v: np.ndarray) -> float:
    """The size of the rounding error in a bus's power mismatch at voltages ``v``, pu: 16 machine epsilons of the
    largest sum |V_i| sum_j |Y_ij| |V_j| (the terms of S_i = V_i conj(sum_j Y_ij V_j) cancel to the mismatch, so
    their rounding errors are what is left when Newton's method has converged)."""
    vm = np.abs(v)
    return float(16.0 * np.finfo(float).eps * np.max(vm * (np.abs(ybus) @ vm)))
