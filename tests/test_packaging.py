"""Packaging: the extras the README names install what their commands import, the sdist carries the test suite,
optional packages are named when missing, the work tree ignores what the commands write, the package is typed."""

from __future__ import annotations

import importlib
import inspect
import os
import re
import shlex
import subprocess
import sys
import tarfile
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
import readme_commands as rc
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
ENV = {**os.environ, "OMP_NUM_THREADS": "1"}


def _closure(requirements: list[str]) -> set[str]:
    """The distributions ``requirements`` install, with everything they require in turn (markers evaluated)."""
    names: set[str] = set()
    seen: set[tuple] = set()
    todo = [(Requirement(r), frozenset({""})) for r in requirements]
    while todo:
        req, extras = todo.pop()
        if req.marker is not None and not any(req.marker.evaluate({"extra": e}) for e in extras):
            continue
        key = (canonicalize_name(req.name), frozenset(req.extras))
        if key in seen:
            continue
        seen.add(key)
        names.add(key[0])
        dist = metadata.distribution(req.name)  # installed here: the dev extra pulls every extra in
        todo += [(Requirement(r), frozenset({""} | set(req.extras))) for r in dist.requires or []]
    return names


def _site_dir(dists: set[str], dest: Path) -> Path:
    """A folder with links to exactly the files of ``dists`` (their packages, modules and metadata): with
    ``python -S`` and it on ``PYTHONPATH``, an interpreter sees only those, as one in a fresh venv with them."""
    dest.mkdir()
    for name in sorted(dists | {"pip", "setuptools"}):  # a fresh venv of this Python has pip and setuptools
        dist = metadata.distribution(name)
        for top in {f.parts[0] for f in dist.files or [] if f.parts[0] not in ("..", "__pycache__")}:
            src, link = Path(dist.locate_file(top)), dest / top
            if src.exists() and not link.exists():
                link.symlink_to(src)
    return dest


@pytest.mark.slow
def test_the_extra_of_readme_command_1_installs_every_module_its_main_job_imports(tmp_path):
    """README command 1 installs ``.[sb3]`` and runs a comparison with SB3 agents; here that comparison (its smoke
    form, in one process: one worker) runs in an interpreter that sees only the core dependencies and that
    extra, with what they require, as in a fresh venv. (It died with "No module named 'yaml'": PyYAML was not in
    ``sb3``, and CI's ``.[dev]`` has it through Ray.)"""
    install, job = rc.steps(rc.fresh_machine_commands()[0])
    extra = re.search(r'"\.\[(\w+)\]"', install).group(1)
    core = PYPROJECT["project"]["dependencies"]
    dists = _closure(core + PYPROJECT["project"]["optional-dependencies"][extra])
    assert "pyyaml" not in _closure(core)  # so the check can fail
    site = _site_dir(dists, tmp_path / "site")
    argv = shlex.split(rc.quick_form(job.removeprefix("OMP_NUM_THREADS=1 ")))
    assert argv[:2] == ["wind-grid-bench", "compare"]
    argv = argv[1:] + ["--agents", "pi,ppo", "--workers", "1"]
    code = "import sys; from benchmarks.cli import main; sys.exit(main(sys.argv[1:]))"
    env = {**ENV, "PYTHONPATH": f"{site}{os.pathsep}{ROOT}", "PYTHONNOUSERSITE": "1"}
    proc = subprocess.run([sys.executable, "-S", "-c", code, *argv], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=900)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "bench_out" / "report.md").is_file()


@pytest.mark.parametrize(
    "module,code,extra",
    [
        ("pettingzoo", "import wind_grid_envs.marl", "marl"),
        ("stable_baselines3", "import wind_grid_envs.sb3", "sb3"),
        ("yaml", "import agents.train_sb3", "sb3"),
        ("stable_baselines3", "from benchmarks.cli import main; main(['compare', '--agents', 'ppo', '--scenarios', "
         "'two-area-1', '--seeds', '1', '--sb3-timesteps', '64', '--workers', '1', '--out', 'o'])", "sb3"),
        ("ray", "from benchmarks.jobs import Job; from benchmarks.runner import run_jobs; "
         "run_jobs([Job('pi', 'two-area-1', 0)], 'o', ray_address='local')", "ray"),
        ("ray.rllib", "from agents.train_rllib import train; train('WindGrid/TwoAreaRandom-v0', 'o', 64)", "rllib"),
        ("ray.rllib", "from benchmarks.cli import main; main(['compare', '--agents', 'rllib-ppo', '--scenarios', "
         "'two-area-1', '--seeds', '1', '--sb3-timesteps', '64', '--workers', '1', '--out', 'o'])", "rllib"),
    ],
)  # fmt: skip
def test_a_missing_optional_package_is_reported_with_the_extra_that_installs_it(module, code, extra, tmp_path):
    hide = f"import sys; sys.modules[{module!r}] = None; "  # as if not installed
    proc = subprocess.run([sys.executable, "-c", hide + code], cwd=tmp_path, env=ENV, capture_output=True, text=True,
                          timeout=600)  # fmt: skip
    assert proc.returncode != 0
    last = proc.stderr.strip().splitlines()[-1]
    assert f"'{module}'" in last and f'pip install "wind_grid_envs[{extra}]"' in last, last


def test_the_sdist_carries_the_test_suite_and_builds_without_deprecation_warnings(tmp_path):
    code = "import sys; from setuptools import build_meta; print(build_meta.build_sdist(sys.argv[1]))"
    proc = subprocess.run([sys.executable, "-W", "always", "-c", code, str(tmp_path)], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Deprecat" not in proc.stdout + proc.stderr, proc.stderr[-3000:]  # the license table was deprecated
    with tarfile.open(tmp_path / proc.stdout.strip().splitlines()[-1]) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
    for need in ("tests/conftest.py", "tests/readme_commands.py", "tests/data/traj_kundur_full_fault8_h0.002.csv",
                 "tests/data/kundur_full_eigenvalues.csv", "LICENSE", "wind_grid_envs/py.typed"):  # fmt: skip
        assert need in names, need
    assert isinstance(PYPROJECT["project"]["license"], str)  # an SPDX expression


def _ignored(path: str, patterns: list[str]) -> bool:
    """Whether .gitignore ``patterns`` (anchored ``/x``, directories ``x/``, globs) ignore repository path ``path``."""
    from fnmatch import fnmatch

    parts = path.split("/")
    for pat in patterns:
        anchored, pat = pat.startswith("/"), pat.strip("/")
        for i in range(len(parts)):
            if anchored and i > 0:
                break
            if fnmatch("/".join(parts[i : i + len(pat.split("/"))]), pat):
                return True
    return False


@pytest.mark.parametrize("path", ["bench_out/report.md", "bench_full/results/a.json", "traj.csv", "grhdp.ckpt",
                                  "out/s1.csv", "runs/ppo/model.zip", "logs/ppo/x",
                                  "bench_rllib/report.md"])  # fmt: skip
def test_the_work_tree_ignores_what_the_readme_commands_write(path):
    lines = (ROOT / ".gitignore").read_text().splitlines()
    patterns = [ln.strip() for ln in lines if ln.strip() and not ln.startswith("#")]
    assert _ignored(path, patterns)


def test_sb3_loggers_of_the_tests_write_into_pytest_tmp_not_the_system_tmp(tmp_path_factory):
    import tempfile

    from stable_baselines3.common.logger import configure

    logger = configure(None, [""])  # what a model without its own logger uses at learn()
    folder = Path(logger.dir).resolve()
    assert tmp_path_factory.getbasetemp().resolve() in folder.parents  # pytest removes its old temporary trees
    assert folder.parent != Path(tempfile.gettempdir()).resolve()  # (it made /tmp/SB3-<time> each time)


#: the public modules whose ``__all__`` is the typed API
TYPED_MODULES = ("wind_grid_envs", "wind_grid_envs.envs", "wind_grid_envs.envs.grid_env", "wind_grid_envs.envs.vector",
                 "wind_grid_envs.envs.scenarios", "wind_grid_envs.sim", "wind_grid_envs.metrics",
                 "wind_grid_envs.analysis", "wind_grid_envs.marl", "wind_grid_envs.sb3",
                 "wind_grid_envs.optional")  # fmt: skip


def _public_functions():
    for name in TYPED_MODULES:
        mod = importlib.import_module(name)
        assert hasattr(mod, "__all__"), f"{name} has no __all__"
        for attr in mod.__all__:
            obj = getattr(mod, attr)
            if not str(getattr(obj, "__module__", "")).startswith("wind_grid_envs"):
                continue
            if inspect.isclass(obj):
                for meth_name, meth in vars(obj).items():
                    if meth_name.startswith("_") and meth_name != "__init__":
                        continue
                    meth = meth.__func__ if isinstance(meth, (staticmethod, classmethod)) else meth
                    meth = meth.fget if isinstance(meth, property) else meth
                    if inspect.isfunction(meth):
                        yield f"{obj.__module__}.{attr}.{meth_name}", meth
            elif inspect.isfunction(obj):
                yield f"{obj.__module__}.{attr}", obj


def test_the_package_is_typed_every_public_function_annotated():
    assert (ROOT / "wind_grid_envs" / "py.typed").is_file()
    assert "py.typed" in PYPROJECT["tool"]["setuptools"]["package-data"]["wind_grid_envs"]
    missing = []
    for qualname, fn in _public_functions():
        sig = inspect.signature(fn)
        params = sig.parameters.items()
        bare = [p for p, v in params if p not in ("self", "cls") and v.annotation is inspect.Parameter.empty]
        if bare or (sig.return_annotation is inspect.Signature.empty and not qualname.endswith("__init__")):
            missing.append(f"{qualname}({', '.join(bare)})")
    assert not missing, missing
