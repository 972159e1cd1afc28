"""The packed system arena: every model family's parameters, codes and index maps in three flat arrays and one
table of blocks, so the kernels' signatures do not depend on which families a system has.

A block is one family's array, as the models use it: e.g. the machines' parameters ``machine_params``
(n_machine, NMP), the farms' ``dfig_params`` (n_dfig, NDP), the impedance matrices ``zaa`` (n_topology, n_active,
n_active). Per-system blocks hold one copy per batch member, one after another (block-major, the batch inside the
block), so the numpy view ``Simulation.machine_params`` of a block is the C-contiguous (B, ...) array it always was;
shared blocks (model codes, bus positions) hold one copy. The three arrays are ``fpar`` (float64), ``cpar``
(complex128) and ``ipar`` (int64).

``tab`` (N_BLOCKS, 6) int64, one row per block: offset into its array, stride between batch members (0 for a
shared block), the block's shape per system (up to three dimensions, unused ones 1), its number of copies. A
compiled caller takes a block's view with :func:`view1`, :func:`view2` or :func:`view3` (the dimension is the
block's, fixed by its role), a whole batch's with :func:`batch0`, :func:`batch1`, :func:`batch2`; the views
share memory with the arena, so a write through one is seen by every later view.

Adding a family: its arrays declared by the family (:attr:`..models.family.Family.arrays`; they join
:data:`BLOCKS`, ``Simulation`` and the arena from there), their block ids here for the compiled passes to read,
and its branch in the kernel's passes; no kernel signature and no env code changes.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..jit import njit, njit_inline
from ..models.family import KIND_DTYPES
from ..models.layout import DeviceArrays, MachineArrays
from ..models.registry import FAMILIES

#: the engine's own blocks before the families': (name, array, source, dimensions per system; see BLOCKS)
_ENGINE_BLOCKS = (
    ("fam", "i", "shared", 2),  # the family table: each family's device count, first state, width (layout.py)
    ("nl_a", "i", "shared", 1),  # each voltage-dependent load's active-bus position
    ("nlp", "f", "system", 2),  # voltage-dependent load parameters (n, layout.NLP)
    ("zaa", "c", "network", 3),  # active-bus impedance matrix per network (n_topology, n_active, n_active)
    ("zba", "c", "network", 3),  # bus-from-active-current matrix per network (n_topology, n_bus, n_active)
)
#: after the families': the state the kernels advance, the integration settings and the measurement plan
_STATE_BLOCKS = (
    ("x", "f", "state", 1),  # the state vector (nx,)
    ("va", "c", "state", 1),  # the active-bus voltages, the network solution's warm start (n_active,)
    ("t", "f", "state", 0),  # the time reached, s
    ("t_fail", "f", "state", 0),  # when the system stopped, s (nan while it runs)
    ("t_end", "f", "state", 0),  # the target time of the next advance, s (``Simulation.t_end_target``)
    ("kstep", "i", "state", 0),  # fine steps from t0 to the last coarse-grid point reached
    ("topo", "i", "state", 0),  # the network in force (0 pre-disturbance)
    ("evp", "i", "state", 0),  # the next switching instant's index
    ("status", "i", "state", 0),  # 0 running, else why it stopped (models/layout.py ST_*)
    ("ev_t", "f", "state", 1),  # the switching instants, s (inf beyond ``ev_n``)
    ("ev_topo", "i", "state", 1),  # the network in force after each instant
    ("ev_n", "i", "state", 0),  # how many instants
    ("fconst", "f", "const", 1),  # FC_* (the batch's step, start time, event window, angle limit)
    ("iconst", "i", "const", 1),  # IC_* (coarse-step multiple, fast-lag stepping)
    ("br_f", "i", "plan", 1),  # each branch's from-bus position (the measured branches' table)
    ("br_t", "i", "plan", 1),  # each branch's to-bus position
    ("br_yff", "c", "plan", 1),  # each branch's admittances: from-from, from-to, to-from, to-to, pu
    ("br_yft", "c", "plan", 1),
    ("br_ytf", "c", "plan", 1),
    ("br_ytt", "c", "plan", 1),
    ("br_on", "i", "network", 2),  # per network, each branch 1 (in service) or 0 (n_topology, n_branch)
    ("mspec", "i", "plan", 2),  # the plan's rows (kind, a, b, column) (n_rows, 4; kernel.M_* kinds)
    ("meas", "f", "output", 1),  # the measurements of the plan's columns (n_columns,)
)
#: (name, array, source, dimensions per system) of every block: ``name`` is the attribute of ``System`` and
#: ``Simulation`` it is packed from and viewed back into; array "i" ipar, "f" fpar, "c" cpar; source "shared" (one
#: copy, from the batch's first system), "system" (one per batch member, from each system), "network" (one per
#: batch member and network, built by ``Simulation.set_events``), "state" (one per batch member: the engine's
#: state and event pointers, which the kernels advance in place; dimension 0 is one number per member), "plan"
#: (the measurement plan, ``Simulation.measurement_plan``: one copy), "output" (its measurements, one row per
#: batch member), "const" (the batch's integration settings, one copy). The families' blocks are the arrays each
#: family declares (:attr:`..models.family.Family.arrays`), in registry order: a new family's arrays join the
#: arena, the simulation and its structure check from its declaration alone.
BLOCKS = _ENGINE_BLOCKS + tuple((a.name, a.kind, a.source, a.ndim) for f in FAMILIES for a in f.arrays) + _STATE_BLOCKS
BLOCK_NAMES = tuple(b[0] for b in BLOCKS)
if len(set(BLOCK_NAMES)) != len(BLOCK_NAMES):  # pragma: no cover (a family declaring an engine's block name)
    raise ImportError(f"arena blocks declared twice: {sorted({n for n in BLOCK_NAMES if BLOCK_NAMES.count(n) > 1})}")
#: block ids (rows of ``tab``) the compiled code reads: ``B_<NAME>`` is block ``name``'s
B_FAM = BLOCK_NAMES.index("fam")
B_MTYPE = BLOCK_NAMES.index("mtype")
B_ETYPE = BLOCK_NAMES.index("etype")
B_PTYPE = BLOCK_NAMES.index("ptype")
B_GTYPE = BLOCK_NAMES.index("gtype")
B_GEN_A = BLOCK_NAMES.index("gen_a")
B_NL_A = BLOCK_NAMES.index("nl_a")
B_DFIG_A = BLOCK_NAMES.index("dfig_a")
B_STAT_A = BLOCK_NAMES.index("stat_a")
B_POD_A = BLOCK_NAMES.index("pod_a")
B_MACHINE_PARAMS = BLOCK_NAMES.index("machine_params")
B_EXCITER_PARAMS = BLOCK_NAMES.index("exciter_params")
B_PSS_PARAMS = BLOCK_NAMES.index("pss_params")
B_GOVERNOR_PARAMS = BLOCK_NAMES.index("governor_params")
B_NLP = BLOCK_NAMES.index("nlp")
B_DFIG_PARAMS = BLOCK_NAMES.index("dfig_params")
B_STATCOM_PARAMS = BLOCK_NAMES.index("statcom_params")
B_PODP = BLOCK_NAMES.index("podp")
B_ZAA = BLOCK_NAMES.index("zaa")
B_ZBA = BLOCK_NAMES.index("zba")
B_WECC_A = BLOCK_NAMES.index("wecc_a")
B_WECC_PARAMS = BLOCK_NAMES.index("wecc_params")
B_IEEEST_A = BLOCK_NAMES.index("ieeest_a")
B_IEEESTP = BLOCK_NAMES.index("ieeestp")
B_BUSFREQ_A = BLOCK_NAMES.index("busfreq_a")
B_BUSFREQ_PARAMS = BLOCK_NAMES.index("busfreq_params")
B_GEN_ON = BLOCK_NAMES.index("gen_on")
B_MCTL = BLOCK_NAMES.index("mctl")
B_X = BLOCK_NAMES.index("x")
B_VA = BLOCK_NAMES.index("va")
B_T = BLOCK_NAMES.index("t")
B_T_FAIL = BLOCK_NAMES.index("t_fail")
B_T_END = BLOCK_NAMES.index("t_end")
B_KSTEP = BLOCK_NAMES.index("kstep")
B_TOPO = BLOCK_NAMES.index("topo")
B_EVP = BLOCK_NAMES.index("evp")
B_STATUS = BLOCK_NAMES.index("status")
B_EV_T = BLOCK_NAMES.index("ev_t")
B_EV_TOPO = BLOCK_NAMES.index("ev_topo")
B_EV_N = BLOCK_NAMES.index("ev_n")
B_FCONST = BLOCK_NAMES.index("fconst")
B_ICONST = BLOCK_NAMES.index("iconst")
B_BR_F = BLOCK_NAMES.index("br_f")
B_BR_T = BLOCK_NAMES.index("br_t")
B_BR_YFF = BLOCK_NAMES.index("br_yff")
B_BR_YFT = BLOCK_NAMES.index("br_yft")
B_BR_YTF = BLOCK_NAMES.index("br_ytf")
B_BR_YTT = BLOCK_NAMES.index("br_ytt")
B_BR_ON = BLOCK_NAMES.index("br_on")
B_MSPEC = BLOCK_NAMES.index("mspec")
B_MEAS = BLOCK_NAMES.index("meas")
#: ``fconst`` entries (float64): the step h (s), the start time t0 (s), the fine-step window after an event (s),
#: the rotor-angle spread counted as loss of synchronism (rad); ``iconst`` entries (int64): the coarse-step
#: multiple, the fast lags' stepping (``Simulation.STIFF_STEPS``)
FC_H, FC_T0, FC_WINDOW, FC_ANG_LIMIT = range(4)
IC_N_COARSE, IC_STIFF = range(2)
#: the blocks each system of a batch has its own copy of, taken from its ``System``
SYSTEM_BLOCKS = tuple(b[0] for b in BLOCKS if b[2] == "system")
#: the sources whose blocks hold one copy per batch member (the others one copy for the batch)
PER_MEMBER = frozenset({"system", "network", "state", "input", "output"})
#: the blocks one copy serves the whole batch
SHARED_BLOCKS = tuple(b[0] for b in BLOCKS if b[2] == "shared")
#: ``tab`` columns: offset, stride between batch members, the shape per member (three dimensions), the number of
#: copies (the batch for a per-member block, 1 for a shared one)
T_OFFSET, T_STRIDE, T_D0, T_D1, T_D2, T_COPIES = range(6)


class Arena(NamedTuple):
    """The packed arrays and their table (module docstring); ``blocks``: the block list it was packed from."""

    tab: np.ndarray
    fpar: np.ndarray
    cpar: np.ndarray
    ipar: np.ndarray
    batch: int
    blocks: tuple = BLOCKS

    def view(self, name: str) -> np.ndarray:
        """The numpy view of block ``name``: (B, ...) for a per-member block, the shared array otherwise."""
        k = [blk[0] for blk in self.blocks].index(name)
        _, kind, source, ndim = self.blocks[k]
        arr = {"i": self.ipar, "f": self.fpar, "c": self.cpar}[kind]
        o, stride = int(self.tab[k, T_OFFSET]), int(self.tab[k, T_STRIDE])
        shape = tuple(int(d) for d in self.tab[k, T_D0 : T_D0 + ndim])
        if source not in PER_MEMBER:
            return arr[o : o + int(np.prod(shape))].reshape(shape)
        return arr[o : o + self.batch * stride].reshape((self.batch, *shape))


def pack(arrays: dict[str, np.ndarray], batch: int, blocks: tuple = BLOCKS) -> tuple[Arena, dict[str, np.ndarray]]:
    """Pack ``arrays`` (one per block of ``blocks``, default the engine's :data:`BLOCKS`; per-member ones with the
    batch as first dimension) into an :class:`Arena`; returns it and the blocks' numpy views (to replace the
    arrays, so writes reach the arena).

    :raises ValueError: for a missing block, a wrong dimension or a batch that differs from ``batch``.
    """
    sizes = {"i": 0, "f": 0, "c": 0}
    tab = np.ones((len(blocks), 6), np.int64)
    src = []
    for k, (name, kind, source, ndim) in enumerate(blocks):
        per_member = source in PER_MEMBER
        if name not in arrays:
            raise ValueError(f"arena: block {name!r} is missing")
        a = np.asarray(arrays[name])
        lead = 1 if per_member else 0
        if a.ndim != ndim + lead or (per_member and a.shape[0] != batch):
            want = ("(B, " if per_member else "(") + ", ".join(["n"] * ndim) + f"), B = {batch}"
            raise ValueError(f"arena: block {name!r} has shape {a.shape}, expected {want}")
        shape = a.shape[lead:]
        n = int(np.prod(shape))
        tab[k, T_OFFSET] = sizes[kind]
        tab[k, T_STRIDE] = n if per_member else 0
        tab[k, T_D0 : T_D0 + ndim] = shape
        tab[k, T_COPIES] = batch if per_member else 1
        sizes[kind] += n * (batch if per_member else 1)
        src.append(a)
    store = {kind: np.zeros(max(n, 1), KIND_DTYPES[kind]) for kind, n in sizes.items()}
    views = {}
    for k, (name, kind, source, _) in enumerate(blocks):
        a = src[k]
        o = int(tab[k, T_OFFSET])
        full = (batch, *a.shape[1:]) if source in PER_MEMBER else a.shape
        v = store[kind][o : o + a.size].reshape(full)
        v[...] = a
        views[name] = v
    return Arena(tab, store["f"], store["c"], store["i"], int(batch), tuple(blocks)), views


@njit
def view1(tab, arr, k, b):
    """Block ``k`` of system ``b`` (any b for a shared block) as a 1-D view of ``arr``."""
    o = tab[k, T_OFFSET] + b * tab[k, T_STRIDE]
    return arr[o : o + tab[k, T_D0]]


@njit
def view2(tab, arr, k, b):
    """Block ``k`` of system ``b`` as a 2-D view of ``arr``."""
    o = tab[k, T_OFFSET] + b * tab[k, T_STRIDE]
    n0, n1 = tab[k, T_D0], tab[k, T_D1]
    return arr[o : o + n0 * n1].reshape((n0, n1))


@njit
def view3(tab, arr, k, b):
    """Block ``k`` of system ``b`` as a 3-D view of ``arr``."""
    o = tab[k, T_OFFSET] + b * tab[k, T_STRIDE]
    n0, n1, n2 = tab[k, T_D0], tab[k, T_D1], tab[k, T_D2]
    return arr[o : o + n0 * n1 * n2].reshape((n0, n1, n2))


@njit
def batch0(tab, arr, k):
    """Per-member block ``k`` of dimension 0 (one number per member) of the whole batch: (B,)."""
    o = tab[k, T_OFFSET]
    return arr[o : o + tab[k, T_COPIES]]


@njit
def batch1(tab, arr, k):
    """Per-member block ``k`` of dimension 1 of the whole batch: (B, n)."""
    o = tab[k, T_OFFSET]
    nb, n0 = tab[k, T_COPIES], tab[k, T_D0]
    return arr[o : o + nb * n0].reshape((nb, n0))


@njit
def batch2(tab, arr, k):
    """Per-member block ``k`` of dimension 2 of the whole batch: (B, n0, n1)."""
    o = tab[k, T_OFFSET]
    nb, n0, n1 = tab[k, T_COPIES], tab[k, T_D0], tab[k, T_D1]
    return arr[o : o + nb * n0 * n1].reshape((nb, n0, n1))


@njit_inline
def machine_arrays(tab, fpar, ipar, b):
    """The machines' arrays of system ``b`` (:data:`..models.layout.MachineArrays`)."""
    return MachineArrays(
        view1(tab, ipar, B_MTYPE, b), view1(tab, ipar, B_ETYPE, b), view1(tab, ipar, B_PTYPE, b),
        view1(tab, ipar, B_GTYPE, b), view2(tab, fpar, B_MACHINE_PARAMS, b), view2(tab, fpar, B_EXCITER_PARAMS, b),
        view2(tab, fpar, B_PSS_PARAMS, b), view2(tab, fpar, B_GOVERNOR_PARAMS, b), view1(tab, ipar, B_GEN_A, b),
        view1(tab, ipar, B_NL_A, b), view2(tab, fpar, B_NLP, b),
    )  # fmt: skip


@njit_inline
def device_arrays(tab, fpar, ipar, b, tp, ws, wsc, y_pod, y_pss):
    """The device families' arrays of system ``b`` in network ``tp`` (:data:`..models.layout.DeviceArrays`), with
    the network solution's work arrays ``ws``, ``wsc`` and the PODs' and PSSs' output scratch ``y_pod``,
    ``y_pss``."""
    return DeviceArrays(
        view2(tab, fpar, B_DFIG_PARAMS, b), view2(tab, fpar, B_STATCOM_PARAMS, b), view1(tab, ipar, B_DFIG_A, b),
        view1(tab, ipar, B_STAT_A, b), ws, wsc, view2(tab, ipar, B_FAM, b), view2(tab, ipar, B_POD_A, b),
        view3(tab, fpar, B_PODP, b)[tp], y_pod, view2(tab, fpar, B_WECC_PARAMS, b), view2(tab, ipar, B_WECC_A, b),
        view2(tab, ipar, B_IEEEST_A, b), view2(tab, fpar, B_IEEESTP, b), y_pss, view1(tab, ipar, B_BUSFREQ_A, b),
        view2(tab, fpar, B_BUSFREQ_PARAMS, b), view2(tab, fpar, B_GEN_ON, b)[tp], view2(tab, ipar, B_MCTL, b),
    )  # fmt: skip


@njit_inline
def in_network(d, tab, fpar, b, tp):
    """``d`` (:data:`..models.layout.DeviceArrays` of system ``b``) with network ``tp``'s per-network arrays (the
    PODs' parameters, the machines' connections); every other field is ``d``'s own."""
    return DeviceArrays(
        d.dfig_params,
        d.statcom_params,
        d.dfig_a,
        d.stat_a,
        d.ws,
        d.wsc,
        d.fam,
        d.pod_a,
        view3(tab, fpar, B_PODP, b)[tp],
        d.y_pod,
        d.wecc_params,
        d.wecc_a,
        d.ieeest_a,
        d.ieeestp,
        d.y_pss,
        d.busfreq_a,
        d.busfreq_params,
        view2(tab, fpar, B_GEN_ON, b)[tp],
        d.mctl,
    )


@njit_inline
def state_views(tab, fpar, cpar, ipar):
    """The whole batch's state and integration settings, as the advance kernels' per-system pass takes them: (x,
    t, kstep, topo, evp, status, t_fail, va, t_end, h, t0, n_coarse, window, stiff, ev_t, ev_topo, ev_n,
    ang_limit); arrays with the batch as first index, the settings as numbers (``fconst``, ``iconst``)."""
    fc, ic = view1(tab, fpar, B_FCONST, 0), view1(tab, ipar, B_ICONST, 0)
    return (
        batch1(tab, fpar, B_X), batch0(tab, fpar, B_T), batch0(tab, ipar, B_KSTEP), batch0(tab, ipar, B_TOPO),
        batch0(tab, ipar, B_EVP), batch0(tab, ipar, B_STATUS), batch0(tab, fpar, B_T_FAIL), batch1(tab, cpar, B_VA),
        batch0(tab, fpar, B_T_END), fc[FC_H], fc[FC_T0], ic[IC_N_COARSE], fc[FC_WINDOW], ic[IC_STIFF],
        batch1(tab, fpar, B_EV_T), batch1(tab, ipar, B_EV_TOPO), batch0(tab, ipar, B_EV_N), fc[FC_ANG_LIMIT],
    )  # fmt: skip


@njit_inline
def plan_views(tab, fpar, cpar, ipar):
    """What the measurement kernels read besides the families' blocks: (x, va, topo, br_f, br_t, br_yff, br_yft,
    br_ytf, br_ytt, br_on, spec, out)."""
    return (
        batch1(tab, fpar, B_X), batch1(tab, cpar, B_VA), batch0(tab, ipar, B_TOPO), view1(tab, ipar, B_BR_F, 0),
        view1(tab, ipar, B_BR_T, 0), view1(tab, cpar, B_BR_YFF, 0), view1(tab, cpar, B_BR_YFT, 0),
        view1(tab, cpar, B_BR_YTF, 0), view1(tab, cpar, B_BR_YTT, 0), batch2(tab, ipar, B_BR_ON),
        view2(tab, ipar, B_MSPEC, 0), batch1(tab, fpar, B_MEAS),
    )  # fmt: skip


def pack_system(system, zaa: np.ndarray, podp: np.ndarray, dfig_params: np.ndarray | None = None,
                statcom_params: np.ndarray | None = None, wecc_params: np.ndarray | None = None,
                gen_on: np.ndarray | None = None) -> Arena:  # fmt: skip
    """A one-system arena of ``system`` (a :class:`..system.System`) in one network: its impedance matrix
    ``zaa`` (n_active, n_active), POD parameters ``podp`` (n_pod, NPODP) and machine connections ``gen_on``
    (n_machines; 0.0 tripped, default all 1.0); ``dfig_params``/``statcom_params``/``wecc_params`` replace the
    farms', STATCOMs' and WECC plants' rows (for perturbed inputs). For the study-time kernels
    (:func:`.kernel.eval_derivs`)."""
    one = {name: getattr(system, name) for name in SHARED_BLOCKS}
    one |= {name: getattr(system, name)[None] for name in SYSTEM_BLOCKS}
    for name, rows in (("dfig_params", dfig_params), ("statcom_params", statcom_params), ("wecc_params", wecc_params)):
        if rows is not None:
            one[name] = np.asarray(rows)[None]
    one["podp"] = np.asarray(podp)[None, None]
    one["zaa"] = np.asarray(zaa)[None, None]
    one["zba"] = np.zeros((1, 1, 0, zaa.shape[0]), complex)  # not used by the study kernels
    n_m = len(system.machine_ids)
    one["gen_on"] = (np.ones(n_m) if gen_on is None else np.asarray(gen_on, float).reshape(n_m))[None, None]
    return pack(one | unused_blocks(1, one), 1)[0]


def unused_blocks(batch: int, have) -> dict[str, np.ndarray]:
    """Empty arrays of every block of :data:`BLOCKS` not in ``have``, of the block's type and dimension (for an
    arena whose kernels read only some blocks, such as :func:`pack_system`'s)."""
    out = {}
    for name, kind, source, ndim in BLOCKS:
        if name not in have:
            lead = (batch,) if source in PER_MEMBER else ()
            out[name] = np.zeros(lead + (0,) * ndim, KIND_DTYPES[kind])
    return out
