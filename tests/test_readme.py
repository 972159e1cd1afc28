"""Every Python snippet and every shell command of README.md runs ("a newcomer's first hour").

What runs where:

* each ```python block, on its own, in a fresh interpreter in an empty folder;
* each shell command (every line of every ```bash block, and every inline code span of the prose that is a whole
  command: ``wind-grid-sim ...``, ``wind-grid-bench ...``, ``python ...``), through bash in an empty folder that
  links the repository's ``agents/``, ``benchmarks/``, ``tests/`` and ``tools/`` (the README's relative paths),
  in its smoke form where
  the README gives one (``readme_commands.QUICK``; the test checks that the README states each of them);
* the README's full comparison (Results) in its ``--quick`` form runs once per session in the ``quick_comparison``
  fixture (tests/conftest.py), whose outputs tests/test_bench.py checks;
* the ``python -m pip install`` steps of the two "fresh machine" commands, and command 2's ``python -m pytest``
  (this suite itself), are run by ``.ci/run``: it runs README command 1 (with ``--quick``) and command 2, each in
  its own fresh venv with exactly the extra the README names. The other steps of those two commands run here.
"""

from __future__ import annotations

import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import readme_commands as rc

ENV = {**os.environ, "OMP_NUM_THREADS": "1"}


def _run(cmd: str, cwd: Path, timeout: float = 900) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-c", cmd], cwd=cwd, env=ENV, capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("index", range(len(rc.python_snippets())))
def test_every_python_snippet_of_the_readme_runs_on_its_own(index, tmp_path):
    code = rc.python_snippets()[index]
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=ENV, capture_output=True, text=True,
                          timeout=600)  # fmt: skip
    assert proc.returncode == 0, f"README python snippet {index + 1}:\n{code}\n{proc.stderr[-3000:]}"


def test_the_readme_states_the_smoke_form_of_each_long_command():
    readme = rc.text()
    for start, extra in rc.QUICK.items():
        assert extra in readme, f"the README gives no smoke form {extra!r} for {start}"
    assert rc.RESULTS_COMMAND in rc.inline_commands()
    assert len(rc.fresh_machine_commands()) == 2
    one, two = (rc.steps(c) for c in rc.fresh_machine_commands())
    assert rc.is_install(one[0]) and '".[sb3]"' in one[0] and rc.is_install(two[0]) and '".[dev]"' in two[0]


@pytest.mark.slow
def test_the_bring_your_own_system_worked_example_runs_on_a_stand_in_with_a_series_capacitor(tmp_path):
    """README "Bringing your own system": its case300.m commands, on a small file with what case300 has that the
    shipped cases lack (a series capacitor, negative charging; tests/test_import_real_networks.py)."""
    from test_import_real_networks import series_capacitor_case9

    section = (rc.GUIDE / "own_system.md").read_text()
    block = rc.code_blocks("console", section)[0]
    cmds = [ln[2:] for ln in block.splitlines() if ln.startswith("$ ")]
    assert len(cmds) == 3 and all("case300.m" in c for c in cmds)
    stand_in = series_capacitor_case9(tmp_path)
    outputs = []
    for cmd in cmds:
        proc = _run(cmd.replace("case300.m", str(stand_in)).replace("case300.", "standin."), tmp_path)
        assert proc.returncode == 0, (cmd, proc.stderr[-2000:])
        outputs.append(proc.stdout)
    assert "negative series reactance (series capacitors) are kept: Line_" in outputs[0]
    assert "negative charging susceptance" in outputs[0]
    assert "converged in" in outputs[1] and "status: ok" in outputs[2]
    assert (tmp_path / "standin.toml").exists() and (tmp_path / "standin.csv").exists()


def test_command_one_prose_names_every_agent_it_runs():
    from benchmarks.cli import compare_parser

    readme = rc.readme()
    prose = readme.split("## Two commands on a fresh machine", 1)[1].split("```bash", 1)[0]
    for agent in compare_parser().parse_args([]).agents:
        assert f"`{agent}`" in prose, agent


def test_the_studies_smoke_forms_write_outside_the_work_tree():
    """A smoke run from the repository must leave no untracked table or cache there: the ablations write
    ``--out`` (default: the working folder) and its ``.d`` cache, so their smoke forms name a file under /tmp."""
    for start in ("adp_power_ablation.py", "model_hdp_ablation.py", "validation_vs_andes.py"):
        extra = next(v for k, v in rc.QUICK.items() if k.endswith(start))
        out = Path(extra.split("--out ", 1)[1].split()[0])
        assert out.is_absolute() and rc.ROOT not in out.parents, (start, extra)


def _shell_commands(extra: bool = False) -> list[str]:
    """Every command the test runs itself (the install and pytest steps are .ci/run's, the Results one the
    fixture's), in its smoke form; with ``extra``, instead, those that need an extra outside ``dev``
    (``readme_commands.NEEDS``)."""
    out = []
    for line in rc.block_commands() + rc.inline_commands():
        if line == rc.RESULTS_COMMAND:
            continue
        for part in rc.steps(line):
            if rc.is_install(part) or rc.is_docs_build(part) or part.endswith("python -m pytest"):
                continue  # .ci/run's: in fresh venvs
            if (rc.needs(part) is None) == extra:
                continue
            cmd = rc.quick_form(part)
            if cmd not in out:
                out.append(cmd)
    return out


@pytest.mark.slow
def test_every_shell_command_of_the_readme_runs(tmp_path, quick_comparison):
    import gymnasium as gym

    import wind_grid_envs  # noqa: F401
    from agents import GrHDP

    root = rc.ROOT
    for name in ("agents", "benchmarks", "tests", "tools"):  # the README's relative paths
        (tmp_path / name).symlink_to(root / name)
    GrHDP(gym.make("WindGrid/TwoArea-v0"), seed=0).save(tmp_path / "grhdp.ckpt")  # the MODEL of `evaluate`
    commands = _shell_commands()
    assert any(c.startswith("ruff check") for c in commands) and any("wind-grid-sim plot" in c for c in commands)

    def one(cmd: str) -> tuple[str, subprocess.CompletedProcess]:
        cwd = root if cmd.startswith("ruff") else tmp_path  # `ruff check .` checks the repository
        return cmd, _run(cmd, cwd)

    with ThreadPoolExecutor(max_workers=2) as pool:  # the commands are single-threaded: use both cores
        results = list(pool.map(one, commands))
    failed = [f"$ {cmd}\n{p.stdout[-1500:]}\n{p.stderr[-3000:]}" for cmd, p in results if p.returncode != 0]
    assert not failed, "\n\n".join(failed)
    # what the commands promise to write
    for path in ("out/s1.csv", "out/steps.csv", "out/plots/two_area_wind_s1_pi.png", "bench_out/report.md",
                 "runs/ppo_TwoAreaRandom-v1/model.zip"):  # fmt: skip
        assert (tmp_path / path).is_file(), path
    out, proc = quick_comparison
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (out / "report.md").is_file()


def test_the_readme_commands_that_need_the_rllib_extra_run_where_it_is_installed(tmp_path):
    """The RLlib commands (``pip install -e ".[rllib]"``, not in ``dev``): skipped only without ray[rllib]."""
    commands = _shell_commands(extra=True)
    assert any("agents.train_rllib" in c for c in commands) and any("rllib-ppo" in c for c in commands)
    pytest.importorskip("ray.rllib")
    for name in ("agents", "benchmarks"):
        (tmp_path / name).symlink_to(rc.ROOT / name)
    for cmd in commands:  # one after the other: each starts its own local Ray instance
        proc = _run(cmd, tmp_path)
        assert proc.returncode == 0, f"$ {cmd}\n{proc.stdout[-1500:]}\n{proc.stderr[-3000:]}"
    assert (tmp_path / "runs/rllib_ppo_TwoAreaRandom-v1/evaluation.json").is_file()
    assert (tmp_path / "bench_rllib/report.md").is_file()
