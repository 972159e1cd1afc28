"""The packed system arena (sim/engine/arena.py): the kernels take every model family's arrays as three packed
arrays and one table, so their signatures name no family."""

import copy
import inspect
import pickle

import numpy as np
import pytest
from numba import njit

from wind_grid_envs.sim import BusFault, Simulation, build_system
from wind_grid_envs.sim.engine import arena, kernel
from wind_grid_envs.sim.models.exciters import (
    ET_EXDC2,
    ET_IEEEX1,
    ET_ST_TGR,
)
from wind_grid_envs.sim.models.layout import (
    DFIG_STATE_NAMES,
    DP_DQREF,
    F_BUSFREQ,
    F_DFIG,
    F_EXCITER,
    F_GOVERNOR,
    F_IEEEST,
    F_MACHINE,
    F_POD,
    F_PSS,
    F_STATCOM,
    F_WECC,
    FT_COUNT,
    FT_STATE0,
    FT_WIDTH,
    MC_EXC,
    MC_GOV,
    MC_PSS,
    POD_STATE_NAMES,
    SP_DVREF,
    STAT_STATE_NAMES,
    control_state,
)


@pytest.fixture(scope="module")
def wind_sim():
    system = build_system("two_area_wind_s1")
    return Simulation(system, events=[BusFault(int(system.bus_ids[-1]), 1.0, 1.1)], batch=3)


def test_no_kernel_signature_names_a_model_family():
    entry_points = (kernel.advance_serial, kernel.advance_parallel, kernel.measure, kernel.measure_serial,
                    kernel.eval_derivs)  # fmt: skip
    for fn in entry_points:
        params = set(inspect.signature(fn.py_func).parameters)
        assert {"tab", "fpar", "cpar", "ipar"} <= params, fn.__name__
        family_blocks = {name for name, _, source, _ in arena.BLOCKS if source in ("shared", "system", "network")}
        assert not params & family_blocks, (fn.__name__, params & family_blocks)


def test_the_simulation_arrays_are_views_of_the_arena(wind_sim):
    a = wind_sim.arena
    for name, kind, source, _ in arena.BLOCKS:
        view = getattr(wind_sim, name)
        store = {"i": a.ipar, "f": a.fpar, "c": a.cpar}[kind]
        assert view.size == 0 or np.shares_memory(view, store), name
        assert view.flags.c_contiguous, name
        if source in arena.PER_MEMBER:
            assert view.shape[0] == wind_sim.B, name
        np.testing.assert_array_equal(view, a.view(name))


def test_an_input_set_on_the_simulation_reaches_the_packed_array_the_kernel_reads(wind_sim):
    wind_sim.set_inputs(dq_ref=[0.1, 0.2, 0.3], dv_ref=-0.05)
    tab, fpar = wind_sim.arena.tab, wind_sim.arena.fpar
    for b in range(wind_sim.B):
        dp = _block2(tab, fpar, arena.B_DFIG_PARAMS, b)
        sp = _block2(tab, fpar, arena.B_STATCOM_PARAMS, b)
        assert dp[0, DP_DQREF] == pytest.approx(0.1 * (b + 1)) and sp[0, SP_DVREF] == -0.05
    wind_sim.reset()
    assert _block2(tab, fpar, arena.B_DFIG_PARAMS, 1)[0, DP_DQREF] == 0.0


def test_compiled_views_read_every_block_of_every_system(wind_sim):
    a = wind_sim.arena
    for k, (name, kind, source, ndim) in enumerate(arena.BLOCKS):
        per_system = source in arena.PER_MEMBER
        store = {"i": a.ipar, "f": a.fpar, "c": a.cpar}[kind]
        view = getattr(wind_sim, name)
        for b in range(wind_sim.B if per_system else 1):
            got = (_block1, _block1, _block2, _block3)[ndim](a.tab, store, k, b)  # dimension 0: one number
            want = np.atleast_1d(view[b] if per_system else view)
            np.testing.assert_array_equal(got, want, err_msg=f"{name}, system {b}")


def test_repacking_after_new_events_keeps_the_parameters_and_inputs():
    system = build_system("two_area_wind_s1")
    sim = Simulation(system, events=[], batch=2)
    sim.set_inputs(dq_ref=0.25)
    mp = sim.machine_params.copy()
    sim.set_events([BusFault(int(system.bus_ids[-1]), 1.0, 1.1)])  # more networks: the arena is rebuilt
    assert sim.zaa.shape[1] > 1
    np.testing.assert_array_equal(sim.machine_params, mp)
    assert np.all(sim.dfig_params[:, :, DP_DQREF] == 0.25)
    assert np.shares_memory(sim.dfig_params, sim.arena.fpar) and np.shares_memory(sim.zaa, sim.arena.cpar)


@pytest.mark.parametrize(
    "case, variant",
    [("kundur_andes", None), ("kundur_book", None), ("two_area_wind_s1", "pod"), ("two_area_wind_s2", "pod"),
     ("zhangdong", "pod"), ("ieee39", "wind"), ("kundur_andes", "ieeest")],
)  # fmt: skip
def test_the_family_table_places_every_device_state_where_its_name_says(case, variant):
    system = build_system(case, variant=variant)
    fam, names, mctl = system.fam, system.state_names, system.mctl
    ctl_of = {c: [system.machine_ids[k] for k in range(len(system.machine_ids)) if mctl[k, c] >= 0]
              for c in (MC_EXC, MC_PSS, MC_GOV)}  # fmt: skip
    ids = {F_MACHINE: system.machine_ids, F_EXCITER: ctl_of[MC_EXC], F_PSS: ctl_of[MC_PSS],
           F_GOVERNOR: ctl_of[MC_GOV], F_DFIG: system.dfig_ids, F_STATCOM: system.statcom_ids,
           F_POD: system.pod_ids, F_WECC: system.wecc_ids, F_IEEEST: system.ieeest_ids,
           F_BUSFREQ: system.busfreq_ids}  # fmt: skip
    # the first state's name of a device, and the tag every one of its states' names ends with
    exc_first = {ET_EXDC2: "exdc2_vp", ET_IEEEX1: "ieeex1_vp", ET_ST_TGR: "exc_vm"}
    first = {F_MACHINE: lambda j: ("delta", "G"),
             F_EXCITER: lambda j: (exc_first[system.etype[system.machine_ids.index(ids[F_EXCITER][j])]], "G"),
             F_PSS: lambda j: ("pss_w", "G"), F_GOVERNOR: lambda j: ("gov_lag", "G"),
             F_DFIG: lambda j: (DFIG_STATE_NAMES[0], "W"), F_STATCOM: lambda j: (STAT_STATE_NAMES[0], "S"),
             F_POD: lambda j: (POD_STATE_NAMES[0], "P"), F_WECC: lambda j: (None, None),
             F_IEEEST: lambda j: ("ieeest_f1", "PSS"), F_BUSFREQ: lambda j: (None, "F")}  # fmt: skip
    covered = 0
    for f, dev_ids in ids.items():
        assert fam[f, FT_COUNT] == len(dev_ids)
        assert fam[f, FT_STATE0] == covered  # the families in their numbered order
        for j, dev in enumerate(dev_ids):
            o = fam[f, FT_STATE0] + j * fam[f, FT_WIDTH]
            name, tag = first[f](j)
            if name is not None:
                assert names[o] == f"{name}_{tag}{dev}", (f, j, names[o])
            if tag is not None:
                assert all(n.endswith(f"_{tag}{dev}") for n in names[o : o + fam[f, FT_WIDTH]])
            covered += fam[f, FT_WIDTH]
    assert covered == system.n_states  # the families' states tile the state vector
    for c, f in ((MC_EXC, F_EXCITER), (MC_PSS, F_PSS), (MC_GOV, F_GOVERNOR)):  # the control map agrees
        for k in range(len(system.machine_ids)):
            o = control_state(fam, mctl, k, c)
            assert (o < 0) == (mctl[k, c] < 0)
            if o >= 0:
                assert names[o].endswith(f"_G{system.machine_ids[k]}") and fam[f, FT_STATE0] <= o


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_a_copied_simulation_writes_its_inputs_into_its_own_arena(how):
    system = build_system("two_area_wind_s1")
    sim = Simulation(system, events=[BusFault(int(system.bus_ids[-1]), 0.1, 0.2)], batch=2)
    twin = copy.deepcopy(sim) if how == "deepcopy" else pickle.loads(pickle.dumps(sim))
    for s in (sim, twin):
        assert np.shares_memory(s.dfig_params, s.arena.fpar) and np.shares_memory(s.zaa, s.arena.cpar)
    assert not np.shares_memory(twin.arena.fpar, sim.arena.fpar)
    for s in (sim, twin):
        s.reset()
        s.set_inputs(dq_ref=0.3)
        s.advance(0.4)
    np.testing.assert_array_equal(twin.x, sim.x)  # the copy steps as the original, its input applied
    sim.set_inputs(dq_ref=-0.3)  # the original's input does not reach the copy
    assert np.all(twin.dfig_params[:, 0, DP_DQREF] == 0.3)


def test_pack_names_a_block_of_the_wrong_shape_or_a_missing_one(wind_sim):
    arrays = {name: getattr(wind_sim, name) for name in arena.BLOCK_NAMES}
    with pytest.raises(ValueError, match="'machine_params'"):
        arena.pack({**arrays, "machine_params": arrays["machine_params"][0]}, wind_sim.B)
    with pytest.raises(ValueError, match="'dfig_params'.*B = 3"):
        arena.pack(arrays | {"dfig_params": arrays["dfig_params"][:2]}, wind_sim.B)
    with pytest.raises(ValueError, match="'zba' is missing"):
        arena.pack({k: v for k, v in arrays.items() if k != "zba"}, wind_sim.B)


@njit
def _block1(tab, arr, k, b):
    return arena.view1(tab, arr, k, b).copy()


@njit
def _block2(tab, arr, k, b):
    return arena.view2(tab, arr, k, b)


@njit
def _block3(tab, arr, k, b):
    return arena.view3(tab, arr, k, b).copy()


def test_each_familys_declared_arrays_are_its_system_attributes_and_arena_blocks(wind_sim):
    """The arena's family blocks and the batch's structure check come from the families' declarations
    (models/family.py ArraySpec), so a family's arrays are named once."""
    from wind_grid_envs.sim.engine.simulation import STRUCTURE
    from wind_grid_envs.sim.models.registry import FAMILIES

    system = wind_sim.systems[0]
    declared = [a for f in FAMILIES for a in f.arrays]
    assert len(declared) >= 20
    for a in declared:
        assert (a.name, a.kind, a.source, a.ndim) in arena.BLOCKS, a.name
        if a.source != "network":  # per-network arrays are built by the simulation from its events
            assert np.asarray(getattr(system, a.name)).ndim == a.ndim, a.name
        assert getattr(wind_sim, a.name).ndim == a.ndim + (a.source != "shared"), a.name
    assert {n for n, _ in STRUCTURE} >= {a.name for a in declared if a.source == "shared"}
    # System's family fields are derived from the same declarations (and from each family's other fields)
    import dataclasses

    from wind_grid_envs.sim.system import System, SystemCore

    core = {f.name for f in dataclasses.fields(SystemCore)}
    extra = {fl.name for f in FAMILIES for fl in f.fields}
    assert {f.name for f in dataclasses.fields(System)} == core | {a.name for a in declared if a.in_system} | extra


def test_a_batch_of_two_structures_is_refused_naming_what_differs():
    from wind_grid_envs.sim.engine.simulation import SimulationError

    with pytest.raises(SimulationError, match="system 1 differs from system 0 in each machine.s exciter code"):
        Simulation([build_system("kundur_andes"), build_system("kundur_sexs")])
