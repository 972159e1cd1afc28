"""Linearisation around the operating point and modal analysis.

The network is eliminated algebraically, so the state matrix is A = df/dx of the reduced ODE x' = f(x). It is
formed by central differences (relative step ``eps``); unused state slots are masked out. For each eigenvalue
lambda = sigma + j omega: f = |omega| / 2 pi, damping ratio zeta = -sigma / |lambda|, and participation factors
p_ki = |w_ik v_ki| normalised to sum 1 over states (Kundur 1994, section 12.2.6; Perez-Arriaga et al. 1982),
with V the right and W = V^-1 the left eigenvectors.

:func:`linearise` adds the input and output matrices of the supplementary inputs (paper Fig. 6: Delta Q_ref of
each farm, Delta V_ref of each STATCOM) and of any measured signal (a :meth:`Simulation.measurement_plan` spec),
by the same central differences: x' = A dx + B du, dy = C dx + D du around the operating point. Their residues
R_i = C v_i w_i B are what the residue method of damping-controller design works with (Pagola, Perez-Arriaga &
Verghese 1989; Rogers 2000, "Power System Oscillations", ch. 10; Kundur 1994, section 12.5).
"""

from __future__ import annotations

import copy
import csv
import os
from dataclasses import dataclass

import numpy as np

from ..engine import kernel
from ..engine.arena import pack_system
from ..models import wecc as wecc_model
from ..models.layout import DP_DQREF, NS_MACH, S_OMEGA, SP_DVREF
from ..system import InitError, System


@dataclass
class Modes:
    """Eigen-analysis of one system."""

    eigenvalues: np.ndarray  # complex (n,)
    right: np.ndarray  # (n, n) columns
    left: np.ndarray  # (n, n) rows
    participation: np.ndarray  # (n_states, n_modes)
    state_names: list[str]
    a_matrix: np.ndarray
    machine_ids: list[int]
    omega_index: list[int]  # positions of each machine's speed among the reduced states

    @property
    def freq_hz(self) -> np.ndarray:
        return np.abs(self.eigenvalues.imag) / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        lam = self.eigenvalues
        mag = np.abs(lam)
        return np.where(mag > 0, -lam.real / np.where(mag > 0, mag, 1.0), 1.0)

    def oscillatory(self, fmin_hz: float = 0.0) -> np.ndarray:
        """Indices of modes with positive imaginary part above ``fmin_hz``, by frequency."""
        idx = np.nonzero((self.eigenvalues.imag > 1e-6) & (self.freq_hz > fmin_hz))[0]
        return idx[np.argsort(self.freq_hz[idx])]

    def electromechanical(self, threshold: float = 0.3) -> np.ndarray:
        """Oscillatory modes whose participation in rotor angles and speeds exceeds ``threshold``."""
        idx = self.oscillatory(0.1)
        em = [i for i in idx if self.rotor_participation(i) > threshold]
        return np.array(em, dtype=int)

    def inter_area(self, machine_a: int, machine_b: int) -> int:
        """Index of the inter-area mode between machines ``machine_a`` and ``machine_b`` (ids): the lowest-frequency
        electromechanical mode in which their speeds swing in opposition (phase difference above 90 degrees).

        :raises ValueError: if no electromechanical mode has them in opposition.
        """
        ka, kb = self.machine_ids.index(machine_a), self.machine_ids.index(machine_b)
        for i in self.electromechanical():  # ordered by frequency
            shape = self.speed_shape(i)
            if (shape[ka] * np.conj(shape[kb])).real < 0:
                return int(i)
        raise ValueError(f"no electromechanical mode with G{machine_a} and G{machine_b} in opposition")

    def rotor_participation(self, mode: int) -> float:
        p = self.participation[:, mode]
        return float(sum(p[i] for i, n in enumerate(self.state_names) if n.startswith(("delta_", "omega_"))))

    def speed_shape(self, mode: int) -> np.ndarray:
        """Speed components of the right eigenvector, normalised to the largest (complex, per machine)."""
        v = self.right[self.omega_index, mode]
        return v / v[np.argmax(np.abs(v))]

    def top_participants(self, mode: int, n: int = 3) -> list[tuple[str, float]]:
        p = self.participation[:, mode]
        order = np.argsort(-p)[:n]
        return [(self.state_names[i], float(p[i])) for i in order]

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write every mode (same layout as the ANDES reference eigenvalue file), atomically."""
        tmp = f"{os.fspath(path)}.tmp{os.getpid()}"
        order = np.lexsort((self.eigenvalues.imag, self.eigenvalues.real))
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            head = ["k", "real", "imag", "freq_hz", "damping_ratio", "top_participants"]
            for mid in self.machine_ids:
                head += [f"omega_shape_G{mid}_mag", f"omega_shape_G{mid}_deg"]
            head.append("pf_delta_omega_sum")
            w.writerow(head)
            for k, i in enumerate(order, start=1):
                lam = self.eigenvalues[i]
                tops = "; ".join(f"{n}={p:.3f}" for n, p in self.top_participants(i))
                row = [
                    k,
                    f"{lam.real:.10g}",
                    f"{lam.imag:.10g}",
                    f"{self.freq_hz[i]:.6g}",
                    f"{self.damping_ratio[i]:.6g}",
                    tops,
                ]
                if abs(lam.imag) > 1e-6:
                    for c in self.speed_shape(i):
                        row += [f"{abs(c):.4g}", f"{np.degrees(np.angle(c)):.2f}"]
                else:
                    row += ["0", "0"] * len(self.machine_ids)
                row.append(f"{self.rotor_participation(i):.4g}")
                w.writerow(row)
        os.replace(tmp, path)


def _for_linearisation(system: System) -> System:
    """``system`` with its WECC plants' limits engaged at the operating point kept engaged under the small
    perturbations of the differences (:func:`..models.wecc.linearisation_parameters`); the same object if it has
    none."""
    if not system.wecc_ids:
        return system
    lin = copy.copy(system)
    lin.wecc_params = wecc_model.linearisation_parameters(system.wecc_params)
    return lin


def state_matrix(system: System, eps: float = 1e-6, zaa: np.ndarray | None = None, podp: np.ndarray | None = None,
                 gen_on: np.ndarray | None = None) -> tuple[np.ndarray, list[int]]:  # fmt: skip
    """A = df/dx at ``system.x0`` over the used states, by central differences, in the network ``zaa`` (default:
    the pre-disturbance one; ``gen_on``: its machines' connections, a tripped machine's states frozen). Returns
    (A, used indices)."""
    system = _for_linearisation(system)
    x0 = system.x0
    used = [int(i) for i in np.nonzero(system.state_mask)[0]]
    n = len(used)
    a = np.empty((n, n))
    for j, col in enumerate(used):
        step = eps * max(1.0, abs(x0[col]))
        xp = x0.copy()
        xm = x0.copy()
        xp[col] += step
        xm[col] -= step
        a[:, j] = (system.derivs(xp, zaa, podp, gen_on=gen_on)[used]
                   - system.derivs(xm, zaa, podp, gen_on=gen_on)[used]) / (2 * step)  # fmt: skip
    return a, used


def modal_analysis(system: System, eps: float = 1e-6) -> Modes:
    """Eigenvalues, eigenvectors and participation factors of ``system`` at its initial operating point."""
    a, used = state_matrix(system, eps)
    lam, v = np.linalg.eig(a)
    w = np.linalg.inv(v)
    p = np.abs(w.T * v)
    p = p / p.sum(axis=0, keepdims=True)
    names = [system.state_names[i] for i in used]
    omega_idx = [used.index(k * NS_MACH + S_OMEGA) for k in range(len(system.machine_ids))]
    return Modes(lam, v, w, p, names, a, list(system.machine_ids), omega_idx)


@dataclass
class LinearModel:
    """The linearisation of one system at its operating point: dx' = A dx + B du, dy = C dx + D du.

    ``dx`` is the deviation of the used states (``state_index`` into the engine's state vector, ``state_names``)
    from ``x0``; ``du`` of the supplementary inputs (``input_names``: ``dq_ref_W<id>`` in pu of the farm rating,
    ``dv_ref_S<id>`` in pu); ``dy`` of the measured signals (``output_names``, in the units of the measurement
    kinds, see :func:`kernel.measure`) from ``y0``. Time in s. In a network after a disturbance (``topology`` >
    0) x0 is no equilibrium: dx' = A dx + B du + f0, and ``y0`` are the outputs at x0 in that network.
    """

    a: np.ndarray  # (n, n)
    b: np.ndarray  # (n, m)
    c: np.ndarray  # (p, n)
    d: np.ndarray  # (p, m)
    x0: np.ndarray  # full engine state at the operating point
    y0: np.ndarray  # (p,) outputs at the operating point
    state_index: list[int]
    state_names: list[str]
    input_names: list[str]
    output_names: list[str]
    #: dx/dt at x0 in the linearised network (zero in the pre-disturbance one, whose equilibrium x0 is), the
    #: affine term of dx' = A dx + B du + f0 in a network after a disturbance
    f0: np.ndarray | None = None
    #: the network: 0 the pre-disturbance one, k the one in force after the k-th switching instant of the events
    topology: int = 0

    def residues(self) -> tuple[np.ndarray, np.ndarray]:
        """(eigenvalues (n,), residues (n, p, m)): R_i = C v_i w_i B of every mode i, the transfer function being
        G(s) = sum_i R_i / (s - lambda_i) + D (Kundur 1994, eq. 12.124; Rogers 2000, section 10.3)."""
        lam, v = np.linalg.eig(self.a)
        w = np.linalg.inv(v)
        r = np.einsum("pi,iq->ipq", self.c @ v, w @ self.b)
        return lam, r

    def transfer(self, s: complex) -> np.ndarray:
        """G(s) = C (sI - A)^-1 B + D, (p, m)."""
        n = self.a.shape[0]
        return self.c @ np.linalg.solve(s * np.eye(n) - self.a, self.b) + self.d


def input_names(system: System) -> list[str]:
    """Names of the supplementary inputs of ``system`` in :func:`linearise`'s order: every farm's Delta Q_ref,
    every WECC plant's Delta Q_ref (added to REECA1's Q reference), then every STATCOM's Delta V_ref."""
    return ([f"dq_ref_W{i}" for i in system.dfig_ids] + [f"dq_ref_R{i}" for i in system.wecc_ids]
            + [f"dv_ref_S{i}" for i in system.statcom_ids])  # fmt: skip


def _derivs_with_inputs(system: System, x: np.ndarray, dp: np.ndarray, sp: np.ndarray, wp: np.ndarray, zaa=None,
                        podp=None, gen_on=None) -> np.ndarray:  # fmt: skip
    zaa = system._zaa0 if zaa is None else zaa
    podp = system.podp if podp is None else podp
    a = pack_system(system, zaa, podp, dp, sp, wp, gen_on)
    dx, ok = kernel.eval_derivs(x, a.tab, a.fpar, a.cpar, a.ipar, system.va0.copy())
    if not ok:
        raise InitError("network solution failed")
    return dx


def _perturbed_inputs(system: System, k: int, value: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Copies of the farm, STATCOM and WECC plant parameter rows with input ``k`` (of :func:`input_names`) at
    ``value``: (dp, sp, wp)."""
    nd, nw = len(system.dfig_ids), len(system.wecc_ids)
    dp = np.ascontiguousarray(system.dfig_params.reshape(nd, -1) if nd else system.dfig_params).copy()
    sp = np.ascontiguousarray(
        system.statcom_params.reshape(len(system.statcom_ids), -1) if system.statcom_ids else system.statcom_params
    )
    sp = sp.copy()
    wp = np.array(system.wecc_params, float)
    if k < nd:
        dp[k, DP_DQREF] = value
    elif k < nd + nw:
        wp[k - nd, wecc_model.WP_DQREF] = value
    else:
        sp[k - nd - nw, SP_DVREF] = value
    return dp, sp, wp


def input_matrix(system: System, eps: float = 1e-6, zaa: np.ndarray | None = None,
                 podp: np.ndarray | None = None, gen_on: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """B = df/du at the operating point over the used states (rows as :func:`state_matrix`), one column per
    supplementary input (:func:`input_names`), by central differences with step ``eps`` (pu); in the network
    ``zaa`` (default: the pre-disturbance one)."""
    system = _for_linearisation(system)
    used = [int(i) for i in np.nonzero(system.state_mask)[0]]
    names = input_names(system)
    b = np.empty((len(used), len(names)))
    for k in range(len(names)):
        fp = _derivs_with_inputs(system, system.x0, *_perturbed_inputs(system, k, eps), zaa, podp, gen_on)
        fm = _derivs_with_inputs(system, system.x0, *_perturbed_inputs(system, k, -eps), zaa, podp, gen_on)
        b[:, k] = (fp[used] - fm[used]) / (2 * eps)
    return b


def output_matrices(system: System, spec, eps: float = 1e-6, events=(),
                    topology: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """(y0, C, D) of the measurements ``spec`` (rows (kind, a, b, column) as :meth:`Simulation.measurement_plan`)
    at the operating point: C = dy/dx over the used states, D = dy/du over :func:`input_names`, by central
    differences (relative step ``eps`` on states, ``eps`` pu on inputs). The network is solved at every point, in
    topology ``topology`` of ``events`` (0: the pre-disturbance network)."""
    from ..engine.simulation import Simulation

    system = _for_linearisation(system)
    sim = Simulation(system, events=list(events))
    sim.measurement_plan(spec)
    sim.topo[0] = topology
    used = [int(i) for i in np.nonzero(system.state_mask)[0]]
    x0 = system.x0
    dp0, sp0, wp0 = sim.dfig_params.copy(), sim.statcom_params.copy(), sim.wecc_params.copy()

    def meas(x, dp=None, sp=None, wp=None):
        sim.x[0] = x
        sim.va[0] = system.va0
        sim.dfig_params[:] = dp0 if dp is None else dp
        sim.statcom_params[:] = sp0 if sp is None else sp
        sim.wecc_params[:] = wp0 if wp is None else wp
        return sim.measure()[0].copy()

    y0 = meas(x0)
    c = np.empty((y0.shape[0], len(used)))
    for j, col in enumerate(used):
        step = eps * max(1.0, abs(x0[col]))
        xp, xm = x0.copy(), x0.copy()
        xp[col] += step
        xm[col] -= step
        c[:, j] = (meas(xp) - meas(xm)) / (2 * step)
    names = input_names(system)
    d = np.empty((y0.shape[0], len(names)))
    for k in range(len(names)):
        dpp, spp, wpp = _perturbed_inputs(system, k, eps)
        dpm, spm, wpm = _perturbed_inputs(system, k, -eps)
        d[:, k] = (meas(x0, dpp[None], spp[None], wpp[None]) - meas(x0, dpm[None], spm[None], wpm[None])) / (2 * eps)
    return y0, c, d


def network_count(system: System, events=()) -> int:
    """How many networks ``events`` put in force, the pre-disturbance one included (the valid ``topology``
    arguments of :func:`linearise` are 0 ... count - 1)."""
    return len(system.topology_matrices(list(events))[2])


def linearise(system: System, spec=(), output_names=None, eps: float = 1e-6, events=(),
              topology: int = 0) -> LinearModel:  # fmt: skip
    """The :class:`LinearModel` (A, B, C, D) of ``system`` at its operating point ``system.x0`` for the
    measurements ``spec`` (rows (kind, a, b, column), see :meth:`Simulation.measurement_plan`; empty: no outputs).
    ``output_names`` name the output columns (default ``y0``, ``y1``, ...). The network: ``topology`` k > 0 is the
    one in force after the k-th switching instant of ``events`` (a fault on, its clearing, a line trip), e.g. the
    post-fault network of a fault cleared by a trip; A, B, C, D are then taken at x0 in that network and ``f0``
    holds dx/dt there."""
    zaa = podp = gen_on = None
    if topology:
        zaas = system.topology_matrices(list(events))[2]
        if not 0 <= topology < len(zaas):
            raise ValueError(f"topology {topology} out of range: the events put {len(zaas)} networks in force")
        zaa = zaas[topology]
        from ..network.events import compile_events

        br = system.branches
        net = compile_events(list(events), system.bus_pos, br.ids, br.in_service, system.machine_ids)[2][topology]
        podp = system.pod_params(net[1])
        gen_on = np.asarray(net[2], float)  # a tripped machine: out of the network and frozen, as in a run
    a, used = state_matrix(system, eps, zaa, podp, gen_on)
    b = input_matrix(system, eps, zaa, podp, gen_on)
    f0 = system.derivs(system.x0, zaa, podp, gen_on=gen_on)[used]
    spec = np.asarray(spec, dtype=np.int64).reshape(-1, 4)
    if len(spec):
        y0, c, d = output_matrices(system, spec, eps, events, topology)
    else:
        y0, c, d = np.zeros(0), np.zeros((0, len(used))), np.zeros((0, b.shape[1]))
    names = list(output_names) if output_names is not None else [f"y{i}" for i in range(len(y0))]
    if len(names) != len(y0):
        raise ValueError(f"{len(names)} output names for {len(y0)} output columns")
    return LinearModel(a, b, c, d, system.x0.copy(), y0, used, [system.state_names[i] for i in used],
                       input_names(system), names, f0, int(topology))  # fmt: skip
