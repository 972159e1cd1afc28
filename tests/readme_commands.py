"""The code of the README and of the documentation's guide pages (``docs/guide/*.md``, the README's former
sections): their Python snippets, their shell commands and the commands' smoke forms.

Used by ``tests/test_readme.py`` (which runs all of them), by ``tests/conftest.py`` and by ``.ci/run``, which runs
the two commands of "Two commands on a fresh machine", each in a fresh venv, and the documentation build::

    python tests/readme_commands.py 1        # prints README command 1 (2: the test command)
    python tests/readme_commands.py docs     # prints the README's documentation build command
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
#: the guide pages of the documentation site, whose commands the README test runs as the README's own
GUIDE = ROOT / "docs" / "guide"

#: the programs a shell command of the README starts with (after an optional ``OMP_NUM_THREADS=1``)
PROGRAMS = ("python ", "wind-grid-sim ", "wind-grid-bench ")
#: a long command's smoke form: its start -> the arguments appended; the README states each of them
QUICK = {
    "wind-grid-bench compare": "--quick",
    "wind-grid-bench perf": "--quick",
    "python -m agents.train_sb3": "--timesteps 512",
    "python -m agents.train_rllib": "--timesteps 256",
    "python -m rl_zoo3.train": "-n 64 --hyperparams n_envs:1 n_steps:64 batch_size:64",
    "python benchmarks/studies/perf_sim.py": "--repeat 1 --batch 8",
    "python benchmarks/studies/perf_envs.py": "--steps 20 --num-envs 16",
    "python benchmarks/studies/perf_scale.py": "--cases tests/data/case9.m --repeat 1",
    "python benchmarks/studies/perf_agents.py": "--steps 20",
    "python benchmarks/studies/step_schedule.py": "--cases zhangdong --schedules 2:0.1",
    "python benchmarks/studies/soak.py": "--steps 2000 --episodes 20 --num-envs 8",
    "python benchmarks/studies/scenario2_study.py": "--dispatch-mw 296",
    "python benchmarks/studies/adp_cartpole.py": "--runs 2 --max-trials 3 --steps 50 --noise none --workers 1",
    # the studies' smoke forms write their tables (and caches) under /tmp, not into the work tree
    "python benchmarks/studies/adp_power_ablation.py": (
        "--seeds 1 --rows power-system --workers 1 --out /tmp/ablation_smoke.md"
    ),
    "python benchmarks/studies/model_hdp_ablation.py": "--seeds 1 --rows default --out /tmp/model_hdp_smoke.md",
    "python benchmarks/studies/perf_learners.py": "--seeds 2 --rounds 1 --no-serial",
    "python benchmarks/studies/validation_vs_andes.py": "--cases kundur_andes --out /tmp/validation_smoke.json",
}
#: README commands that need an extra outside ``dev``: a part of the command -> the module that extra brings
#: (tests/test_readme.py runs them in a test of their own, skipped only when the module is not installed)
NEEDS = {"agents.train_rllib": "ray.rllib", "rllib-ppo": "ray.rllib"}
#: placeholders of the README's commands -> what the test puts there (it saves a GrHDP checkpoint as grhdp.ckpt)
PLACEHOLDERS = {"COMMAND": "compare", "MODEL": "grhdp.ckpt"}
#: the README's full comparison (Results) runs, in its smoke form, once per test session for two tests
RESULTS_COMMAND = (
    "OMP_NUM_THREADS=1 wind-grid-bench compare --agents pi,hdp,grhdp,model-hdp,ls-hdp,ls-grhdp,pod,lqr,ppo,sac,td3,"
    "ppo-scn,sac-scn,td3-scn "
    "--seeds 10 "
    "--sb3-seeds 3 --sb3-timesteps 20000 --workers 2 --out bench_full"
)


def readme() -> str:
    return README.read_text()


def text() -> str:
    """The README and the guide pages, one after the other."""
    return "\n\n".join([readme(), *(p.read_text() for p in sorted(GUIDE.glob("*.md")))])


def code_blocks(lang: str, source: str | None = None) -> list[str]:
    """The fenced ```lang blocks, in order."""
    return re.findall(rf"^```{lang}\n(.*?)^```", source or text(), re.M | re.S)


def python_snippets() -> list[str]:
    return code_blocks("python")


def _split_comment(line: str) -> str:
    return re.sub(r"\s+#.*$", "", line).strip()


def block_commands() -> list[str]:
    """Every line of every ```bash block, without its trailing comment."""
    return [c for block in code_blocks("bash") for c in map(_split_comment, block.splitlines()) if c]


def inline_commands() -> list[str]:
    """Every inline code span in the prose that is a whole shell command (a program and its arguments)."""
    prose = re.sub(r"^```.*?^```", "", text(), flags=re.M | re.S)
    spans = re.findall(r"`([^`\n]+)`", prose)
    out = []
    for span in spans:
        bare = span.removeprefix("OMP_NUM_THREADS=1 ")
        if bare.startswith(PROGRAMS) and " / " not in span and span not in out:
            out.append(span)
    return out


def fresh_machine_commands() -> list[str]:
    """README command 1 (install, then the main job) and command 2 (install, then the tests)."""
    section = readme().split("## Two commands on a fresh machine", 1)[1].split("\n## ", 1)[0]
    return [b.strip() for b in code_blocks("bash", section)]


def docs_command() -> str:
    """The README's documentation build (its "Documentation" section): install the ``docs`` extra, run Sphinx."""
    section = readme().split("## Documentation", 1)[1].split("\n## ", 1)[0]
    (block,) = code_blocks("bash", section)
    return block.strip()


def is_docs_build(part: str) -> bool:
    return part.startswith("python -m sphinx")


def steps(command: str) -> list[str]:
    """The ``&&``-joined parts of a command line."""
    return [part.strip() for part in command.split("&&")]


def quick_form(command: str) -> str:
    """``command`` with its smoke-form arguments (if it has one) and placeholders filled in."""
    bare = command.removeprefix("OMP_NUM_THREADS=1 ")
    for start, extra in QUICK.items():
        if bare.startswith(start):
            command = f"{command} {extra}"
            break
    for name, value in PLACEHOLDERS.items():
        command = re.sub(rf"\b{name}\b", value, command)
    return command


def needs(command: str) -> str | None:
    """The module outside ``dev`` that ``command`` needs (see :data:`NEEDS`), or None."""
    return next((module for part, module in NEEDS.items() if part in command), None)


def is_install(part: str) -> bool:
    return part.startswith("python -m pip install")


if __name__ == "__main__":
    print(docs_command() if sys.argv[1] == "docs" else fresh_machine_commands()[int(sys.argv[1]) - 1])
