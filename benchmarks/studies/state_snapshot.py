"""A bit-level snapshot of what the simulator and the envs compute, to prove that a refactor changes nothing.

``save`` runs every case (and its variants) through a fault, every registered env through a seeded episode
prefix, the native vector env and the PettingZoo env, and writes every recorded array keyed by what it is:
``case/<case>[:<variant>]/<state name>`` (each state's trajectory by its name, so a refactor may reorder the
state vector), ``case/.../V`` (bus voltages), ``env/<id>/obs|reward|...`` and ``vec/<id>/...``. ``compare``
reruns the same and reports every key whose array is not bit-identical (NaN equal to NaN), and every key
gained or lost (a new case, or a family's new unused slots, is gained; nothing existing may change).

    python -m benchmarks.studies.state_snapshot save before.npz
    python -m benchmarks.studies.state_snapshot compare before.npz

Bit-identity holds on one machine (same numba, same CPU); the snapshot is a developer's tool, not test data.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

#: simulated time of each case run, s, and its fault (at the first machine's bus, 1.0-1.1 s, as the ANDES runs)
TF_S = 2.0
ENV_STEPS = 40
VEC_ENVS = ("WindGrid/TwoArea-v1", "WindGrid/TwoAreaRandom-v1", "WindGrid/TwoAreaWECC-v0")


def _case_runs():
    import tomllib

    from wind_grid_envs.sim.case import available_cases, load_case

    for name in available_cases():
        raw = tomllib.loads(load_case(name).path.read_text())
        yield name, None
        for variant in sorted(raw.get("variants", {})):
            yield name, variant


def case_arrays(name: str, variant: str | None) -> dict[str, np.ndarray]:
    """Every state's and bus voltage's trajectory of ``name`` through a bus fault, plus a run with a step of
    each supplementary input the case has."""
    from wind_grid_envs.sim.engine.simulation import Simulation
    from wind_grid_envs.sim.network.events import parse_fault_spec
    from wind_grid_envs.sim.system import build_system

    system = build_system(name, variant=variant)
    from wind_grid_envs.sim.studies.modal import input_matrix, state_matrix

    out: dict[str, np.ndarray] = {"va0": system.va0}  # x0 by name: each trajectory's first sample
    a, used = state_matrix(system)  # the linearisation, rows and columns by state name
    names = [system.state_names[i] for i in used]
    for i, n in enumerate(names):
        out[f"A/{n}"] = np.array([a[i, names.index(m)] for m in sorted(names)])
    if system.dfig_ids or system.statcom_ids or system.wecc_ids:
        out["B"] = input_matrix(system)
    bus = system.bus_ids[int(system.machine_bus[0])]
    events = [parse_fault_spec(f"{bus}:1.0:1.1:0:0.0001")]
    for tag, inputs in (("fault", ()), ("inputs", _input_steps(system))):
        if tag == "inputs" and not inputs:
            continue
        sim = Simulation(system, events=events)
        tr = sim.run(TF_S, inputs=inputs)
        for j, n in enumerate(system.state_names):
            out[f"{tag}/{n}"] = tr.x[0, :, j]
        out[f"{tag}/V"] = tr.bus_voltages(0)
        for k, v in tr.columns(0).items():
            out[f"{tag}/col/{k}"] = np.asarray(v)
        out[f"{tag}/status"] = np.array([sim.status[0]])
    return out


def _input_steps(system) -> list:
    steps = []
    if system.dfig_ids:
        steps.append((1.2, {"dq_ref": 0.05}))
    if system.statcom_ids:
        steps.append((1.3, {"dv_ref": 0.01}))
    return steps


def _episode(env, steps: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    rows = {"obs": [obs], "reward": [], "term": [], "trunc": []}
    info_rows: dict[str, list] = {}
    for _ in range(steps):
        a = rng.uniform(-1, 1, env.action_space.shape)
        obs, r, term, trunc, info = env.step(a)
        rows["obs"].append(obs)
        rows["reward"].append(r)
        rows["term"].append(term)
        rows["trunc"].append(trunc)
        for k, v in info.items():
            if isinstance(v, (int, float, np.number, bool)) or (isinstance(v, np.ndarray) and v.dtype.kind in "biuf"):
                info_rows.setdefault(k, []).append(np.asarray(v, float))
        if np.all(np.asarray(term) | np.asarray(trunc)) and np.ndim(term) == 0:
            break
    out = {k: np.asarray(v, float) for k, v in rows.items()}
    for k, v in info_rows.items():
        try:
            out[f"info/{k}"] = np.asarray(v, float)
        except ValueError:
            continue
    return out


def collect() -> dict[str, np.ndarray]:
    """Every array the snapshot holds (module docstring)."""
    import gymnasium as gym

    import wind_grid_envs  # noqa: F401  (registers the ids)
    from wind_grid_envs.envs import ENV_IDS

    arrays: dict[str, np.ndarray] = {}
    for name, variant in _case_runs():
        tag = name if variant is None else f"{name}:{variant}"
        for k, v in case_arrays(name, variant).items():
            arrays[f"case/{tag}/{k}"] = np.asarray(v)
        print(f"  case {tag}", file=sys.stderr)
    for env_id in ENV_IDS:
        env = gym.make(env_id)
        for k, v in _episode(env, ENV_STEPS, seed=3).items():
            arrays[f"env/{env_id}/{k}"] = v
        # a reset after actions: the supplementary inputs must be zero again (the WECC plant's too)
        env.reset(seed=3)
        arrays[f"env/{env_id}/after_reset"] = np.array(
            [env.step(np.zeros(env.action_space.shape))[0] for _ in range(5)], float
        )
        env.close()
        print(f"  env {env_id}", file=sys.stderr)
    for env_id in VEC_ENVS:
        venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
        for k, v in _episode(venv, ENV_STEPS, seed=5).items():
            arrays[f"vec/{env_id}/{k}"] = v
        venv.close()
        print(f"  vec {env_id}", file=sys.stderr)
    from wind_grid_envs import marl

    penv = marl.parallel_env("two_area_1")
    obs, _ = penv.reset(seed=7)
    rng = np.random.default_rng(7)
    for i in range(ENV_STEPS):
        acts = {a: rng.uniform(-1, 1, penv.action_space(a).shape) for a in penv.agents}
        obs, rew, term, trunc, _ = penv.step(acts)
        for a in sorted(obs):
            arrays[f"pz/two_area_1/{a}/obs{i:03d}"] = np.asarray(obs[a], float)
            arrays[f"pz/two_area_1/{a}/rew{i:03d}"] = np.asarray(rew[a], float)
        if not penv.agents:
            break
    return arrays


def save(path: Path) -> None:
    arrays = collect()
    with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".npz", delete=False) as f:
        np.savez_compressed(f, **arrays)
    Path(f.name).replace(path)
    print(f"{len(arrays)} arrays -> {path}")


def compare(path: Path) -> int:
    """0 if every array of the snapshot at ``path`` is reproduced bit for bit, else 1 (the differences listed)."""
    with np.load(path) as z:  # (the positional x0 of older snapshots: compared by name through the trajectories)
        before = {k: z[k] for k in z.files if not k.endswith("/x0")}
    now = collect()
    lost, gained = sorted(set(before) - set(now)), sorted(set(now) - set(before))
    changed = []
    for k in sorted(set(before) & set(now)):
        a, b = before[k], now[k]
        if a.shape != b.shape or not np.array_equal(a, b, equal_nan=True):
            d = np.nanmax(np.abs(a - b)) if a.shape == b.shape else float("nan")
            changed.append((k, a.shape, b.shape, d))
    for k in lost:
        print(f"lost    {k}")
    for k in gained:
        print(f"gained  {k}")
    for k, sa, sb, d in changed:
        print(f"changed {k} {sa} -> {sb} max |diff| {d:.3g}")
    n_same = len(set(before) & set(now)) - len(changed)
    print(f"{n_same} identical, {len(changed)} changed, {len(lost)} lost, {len(gained)} gained")
    return 0 if not (changed or lost or gained) else 1


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("action", choices=["save", "compare"])
    p.add_argument("path", type=Path)
    args = p.parse_args(argv)
    if args.action == "save":
        save(args.path)
        return 0
    return compare(args.path)


if __name__ == "__main__":
    sys.exit(main())
