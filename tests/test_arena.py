"""The packed system arena (sim/engine/arena.py): the kernels take every model family's arrays as three packed
arrays and one table, so their signatures name no family (issue 14 item 3)."""

import copy
import inspect
import pickle

import numpy as np
import pytest
from numba import njit

from wind_grid_envs.sim import BusFault, Simulation, build_system
from wind_grid_envs.sim.engine import arena, kernel
from wind_grid_envs.sim.models.layout import (
    DFIG_STATE_NAMES,
    DP_DQREF,
    F_DFIG,
    F_MACHINE,
    F_POD,
    F_STATCOM,
    FT_COUNT,
    FT_STATE0,
    FT_WIDTH,
    POD_STATE_NAMES,
    SP_DVREF,
    STAT_STATE_NAMES,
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
        assert not params & set(arena.BLOCK_NAMES), (fn.__name__, params & set(arena.BLOCK_NAMES))


def test_the_simulation_arrays_are_views_of_the_arena(wind_sim):
    a = wind_sim.arena
    for name, kind, source, _ in arena.BLOCKS:
        view = getattr(wind_sim, name)
        store = {"i": a.ipar, "f": a.fpar, "c": a.cpar}[kind]
        assert view.size == 0 or np.shares_memory(view, store), name
        assert view.flags.c_contiguous, name
        if source != "shared":
            assert view.shape[0] == wind_sim.B, name
        np.testing.assert_array_equal(view, a.view(name))


def test_an_input_set_on_the_simulation_reaches_the_packed_array_the_kernel_reads(wind_sim):
    wind_sim.set_inputs(dq_ref=[0.1, 0.2, 0.3], dv_ref=-0.05)
    tab, fpar = wind_sim.arena.tab, wind_sim.arena.fpar
    for b in range(wind_sim.B):
        dp = _block2(tab, fpar, arena.B_DP, b)
        sp = _block2(tab, fpar, arena.B_SP, b)
        assert dp[0, DP_DQREF] == pytest.approx(0.1 * (b + 1)) and sp[0, SP_DVREF] == -0.05
    wind_sim.reset()
    assert _block2(tab, fpar, arena.B_DP, 1)[0, DP_DQREF] == 0.0


def test_compiled_views_read_every_block_of_every_system(wind_sim):
    a = wind_sim.arena
    for k, (name, kind, source, ndim) in enumerate(arena.BLOCKS):
        per_system = source != "shared"
        store = {"i": a.ipar, "f": a.fpar, "c": a.cpar}[kind]
        view = getattr(wind_sim, name)
        for b in range(wind_sim.B if per_system else 1):
            got = (_block1, _block2, _block3)[ndim - 1](a.tab, store, k, b)
            np.testing.assert_array_equal(got, view[b] if per_system else view, err_msg=f"{name}, system {b}")


def test_repacking_after_new_events_keeps_the_parameters_and_inputs():
    system = build_system("two_area_wind_s1")
    sim = Simulation(system, events=[], batch=2)
    sim.set_inputs(dq_ref=0.25)
    mp = sim.mp.copy()
    sim.set_events([BusFault(int(system.bus_ids[-1]), 1.0, 1.1)])  # more networks: the arena is rebuilt
    assert sim.zaa.shape[1] > 1
    np.testing.assert_array_equal(sim.mp, mp)
    assert np.all(sim.dp[:, :, DP_DQREF] == 0.25)
    assert np.shares_memory(sim.dp, sim.arena.fpar) and np.shares_memory(sim.zaa, sim.arena.cpar)


@pytest.mark.parametrize("case", ["kundur_andes", "two_area_wind_s1", "two_area_wind_s2", "zhangdong"])
def test_the_family_table_places_every_device_state_where_its_name_says(case):
    system = build_system(case, variant=None if case == "kundur_andes" else "pod")
    fam, names = system.fam, system.state_names
    ids = {F_MACHINE: system.machine_ids, F_DFIG: system.dfig_ids, F_STATCOM: system.statcom_ids,
           F_POD: system.pod_ids}  # fmt: skip
    first = {F_MACHINE: ("delta", "G"), F_DFIG: (DFIG_STATE_NAMES[0], "W"), F_STATCOM: (STAT_STATE_NAMES[0], "S"),
             F_POD: (POD_STATE_NAMES[0], "P")}  # fmt: skip
    covered = 0
    for f, dev_ids in ids.items():
        assert fam[f, FT_COUNT] == len(dev_ids)
        for j, dev in enumerate(dev_ids):
            o = fam[f, FT_STATE0] + j * fam[f, FT_WIDTH]
            assert names[o] == f"{first[f][0]}_{first[f][1]}{dev}", (f, j, names[o])
            assert all(n.endswith(f"_{first[f][1]}{dev}") for n in names[o : o + fam[f, FT_WIDTH]])
            covered += fam[f, FT_WIDTH]
    assert covered == system.n_states  # the families' states tile the state vector


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_a_copied_simulation_writes_its_inputs_into_its_own_arena(how):
    system = build_system("two_area_wind_s1")
    sim = Simulation(system, events=[BusFault(int(system.bus_ids[-1]), 0.1, 0.2)], batch=2)
    twin = copy.deepcopy(sim) if how == "deepcopy" else pickle.loads(pickle.dumps(sim))
    for s in (sim, twin):
        assert np.shares_memory(s.dp, s.arena.fpar) and np.shares_memory(s.zaa, s.arena.cpar)
    assert not np.shares_memory(twin.arena.fpar, sim.arena.fpar)
    for s in (sim, twin):
        s.reset()
        s.set_inputs(dq_ref=0.3)
        s.advance(0.4)
    np.testing.assert_array_equal(twin.x, sim.x)  # the copy steps as the original, its input applied
    sim.set_inputs(dq_ref=-0.3)  # the original's input does not reach the copy
    assert np.all(twin.dp[:, 0, DP_DQREF] == 0.3)


def test_pack_names_a_block_of_the_wrong_shape_or_a_missing_one(wind_sim):
    arrays = {name: getattr(wind_sim, name) for name in arena.BLOCK_NAMES}
    with pytest.raises(ValueError, match="'mp'"):
        arena.pack({**arrays, "mp": arrays["mp"][0]}, wind_sim.B)
    with pytest.raises(ValueError, match="'dp'.*B = 3"):
        arena.pack(arrays | {"dp": arrays["dp"][:2]}, wind_sim.B)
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
