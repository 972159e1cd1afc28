"""The env step in one compiled call: the same numbers as the numpy implementation it
replaced (``EnvCore.step_numpy``), bit for bit, and bad actions refused before anything changes."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import wind_grid_envs  # noqa: F401  (registers the ids)
from wind_grid_envs.envs.compiled_step import ENV_BLOCKS, env_step
from wind_grid_envs.envs.core import NonFiniteActionError
from wind_grid_envs.sim.engine.simulation import PARALLEL_MIN_BATCH


def _episode(env_id: str, reference: bool, n_envs: int = 0, steps: int = 60, **kwargs) -> list[np.ndarray]:
    """Observations, rewards, flags, clipped counts and the engine state of a run with random actions (some out
    of range), through the single env (``n_envs`` = 0) or the native vector env (both autoreset modes apply)."""
    if n_envs:
        env = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **kwargs)
        core = env.unwrapped.core
        shape = (n_envs,) + env.single_action_space.shape
    else:
        env = gym.make(env_id, **kwargs)
        core = env.unwrapped.core
        shape = env.action_space.shape
    if reference:
        core.step = core.step_numpy
    rng = np.random.default_rng(7)
    obs, _ = env.reset(seed=11)
    out = [np.asarray(obs, float).ravel()]
    for _ in range(steps):
        o, r, te, tr, info = env.step(rng.uniform(-1.3, 1.3, shape))
        out += [np.asarray(o, float).ravel(), np.atleast_1d(r), np.atleast_1d(te), np.atleast_1d(tr)]
        out += [np.atleast_1d(info["clipped"]), np.atleast_1d(info["dq_ref_pu"])]
        if not n_envs and (te or tr):
            out.append(np.asarray(env.reset()[0], float).ravel())
    out.append(core.sim.x.ravel())
    return out


@pytest.mark.parametrize(
    ("env_id", "n_envs", "kwargs"),
    [
        ("WindGrid/TwoArea-v0", 0, {}),
        ("WindGrid/TwoArea-v0", 0, dict(delay_steps=2, noise_std=0.01)),
        ("WindGrid/Zhangdong-v0", 0, dict(coarse_step_multiple=2, event_window_s=0.1)),
        ("WindGrid/TwoAreaRandom-v0", 3, dict(max_episode_steps=40)),
        ("WindGrid/TwoAreaWECC-v0", 0, {}),  # the action on the WECC plant's block of the arena
        ("WindGrid/TwoAreaWECC-v0", 3, dict(max_episode_steps=40)),
        ("WindGrid/TwoArea-v0", PARALLEL_MIN_BATCH, dict(max_episode_steps=30)),  # the threaded engine
    ],
)
def test_the_compiled_step_gives_the_numpy_steps_numbers_bit_for_bit(env_id, n_envs, kwargs):
    compiled = _episode(env_id, False, n_envs, **kwargs)
    reference = _episode(env_id, True, n_envs, **kwargs)
    assert len(compiled) == len(reference)
    for a, b in zip(compiled, reference, strict=True):
        np.testing.assert_array_equal(a, b)


def test_a_non_finite_action_changes_nothing_and_names_its_slot_and_element():
    venv = gym.make_vec("WindGrid/TwoArea-v0", num_envs=3, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    core = venv.unwrapped.core
    before = (core.sim.x.copy(), core.k.copy(), core.hist.copy(), core.sim.dfig_params.copy(), core.queue.copy())
    bad = np.zeros((3, 2))
    bad[2, 1] = np.inf
    with pytest.raises(NonFiniteActionError, match=r"actions\[2, 1\] is inf") as err:
        core.step(bad, [np.random.default_rng(0)] * 3)
    assert (err.value.slot, err.value.index) == (2, 1)
    after = (core.sim.x, core.k, core.hist, core.sim.dfig_params, core.queue)
    for a, b in zip(before, after, strict=True):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match=r"actions\[2, 1\] is inf"):
        venv.step(bad)


def test_an_action_of_the_wrong_shape_is_refused_with_the_expected_shape():
    env = gym.make("WindGrid/TwoArea-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must have 2 elements"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match=r"actions must have shape \(1, 2\)"):
        env.unwrapped.core.step(np.zeros((1, 3)), [np.random.default_rng(0)])


def test_the_compiled_step_runs_when_numba_loads_it_from_its_disk_cache():
    """A fresh interpreter loads the cached machine code (the first may compile and store it): both must step.
    (A cached function that called numba's threaded kernels segfaulted on load, exit code -11.)"""
    script = (
        "import numpy as np, gymnasium as gym, wind_grid_envs\n"
        "env = gym.make('WindGrid/TwoArea-v0'); env.reset(seed=0)\n"
        "for _ in range(60): env.step(np.zeros(2))\n"  # through the fault
        "v = gym.make_vec('WindGrid/TwoArea-v0', num_envs=16, vectorization_mode='vector_entry_point')\n"
        "v.reset(seed=0)\n"
        "for _ in range(30): v.step(np.zeros((16, 2)))\n"
        "print('stepped')\n"
    )
    for _ in range(2):
        run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
        assert run.returncode == 0 and "stepped" in run.stdout, (run.returncode, run.stderr[-2000:])


def test_the_compiled_step_takes_the_actions_and_two_arenas_and_at_most_ten_arrays():
    """numba's dispatch costs about 110 ns per array argument (benchmarks/studies/perf_floor.py): the env step takes
    the actions, the env core's arena and the engine's, and the engine's kernels take the engine's arena (and
    record buffers), at most ten arrays each."""
    import inspect

    from wind_grid_envs.sim.engine import kernel

    for fn in (env_step, kernel.advance_serial, kernel.advance_parallel, kernel.measure_serial, kernel.measure):
        assert len(inspect.signature(fn.py_func).parameters) <= 10, fn.__name__
    core = gym.make("WindGrid/TwoArea-v0").unwrapped.core
    sim = core.sim
    assert len(sim.kernel_args()) == 10 and len(sim.measure_args()) == 4
    assert sim.kernel_args()[:4] == sim.measure_args() == tuple(sim.arena[:4])
    # the state the kernels advance, the farm's reference the step writes and the env's arrays are arena views
    for name in ("x", "va", "t", "status", "t_end_target", "dfig_params", "statcom_params", "measurements"):
        store = sim.arena.cpar if name == "va" else sim.arena.fpar if name != "status" else sim.arena.ipar
        assert np.shares_memory(getattr(sim, name), store), name
    for name, kind, _, _ in ENV_BLOCKS:
        store = core.env_arena.fpar if kind == "f" else core.env_arena.ipar
        assert np.shares_memory(getattr(core, name), store), name


def test_the_kernel_argument_names_are_the_advance_kernels_signatures():
    """The env step finds the engine's arguments by name (simulation.KERNEL_ARG_NAMES), not by inspecting the
    kernel; the names are the compiled kernels' own, in order."""
    import inspect

    from wind_grid_envs.sim.engine import kernel
    from wind_grid_envs.sim.engine.simulation import KERNEL_ARG_NAMES

    for k in (kernel.advance_serial, kernel.advance_parallel):
        assert tuple(inspect.signature(k.py_func).parameters) == KERNEL_ARG_NAMES


def test_actions_reach_the_engine_through_its_named_input_ports():
    """Each action element drives the input port the task names (Simulation.input_port): the farm's (or WECC
    plant's) Delta Q_ref and the STATCOM's Delta V_ref; an unknown port or device is refused by name."""
    from wind_grid_envs.sim.engine.simulation import SimulationError

    for env_id, names in (
        ("WindGrid/TwoArea-v1", ("dfig_params", "statcom_params")),
        ("WindGrid/TwoAreaWECC-v0", ("wecc_params", "statcom_params")),
    ):
        core = gym.make(env_id).unwrapped.core
        core.reset([0])
        core.step(np.array([[0.5, -0.5]]), [np.random.default_rng(0)])
        for (name, row, col), blk, a in zip(core._act_targets, names, (0.5, -0.5), strict=True):
            assert name == blk and getattr(core.sim, name)[0, row, col] == a * core.act_scale[names.index(blk)]
    sim = core.sim
    with pytest.raises(SimulationError, match="unknown input 'dq'"):
        sim.input_port("dq")
    with pytest.raises(SimulationError, match="device must be an index in \\[0, 1\\)"):
        sim.input_port("statcom_dv_ref", 1)
