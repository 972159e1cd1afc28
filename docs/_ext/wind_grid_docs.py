"""Sphinx extension of the wind_grid_envs site: the pages that are generated, never written by hand.

At ``builder-inited`` it writes (each file only when its text changed, so Sphinx rebuilds only what moved):

* ``environments/index.md`` and one page per registered ``WindGrid/...`` id (:func:`env_pages`). Every fact on an
  env page is read from the code: the spaces from the env itself, the observation layout, actions, reward
  signals and ``info`` keys from the env's task spec (``wind_grid_envs.envs.tasks``) and from a reset and a step,
  the arguments from ``WindGridEnv.__init__``'s signature and the id's registered keyword arguments, and every
  description from the sections of ``WindGridEnv``'s docstring (Gymnasium's section names). A key, argument or
  section the docstring does not describe fails the build. Each page shows an animation of an episode, rendered
  at build time with the env's ``render_mode="rgb_array"`` (:func:`render_animation`).
* ``results.md`` and ``validation.md`` from ``docs/results/`` (:func:`results_page`, :func:`validation_page`): the
  comparison's headline table computed from ``summary.json`` and ``costs.json``, the report, the figures, the
  ablations, the cart-pole tables computed from the per-run results in ``adp_cartpole.d/``, and the simulator
  against ANDES from ``validation.json``.

Run by hand (``python docs/_ext/wind_grid_docs.py OUT``) it writes the same pages into ``OUT``; the test suite
uses :func:`env_pages` to check that every registered id has a page.
"""

from __future__ import annotations

import inspect
import json
import re
import sys
from pathlib import Path

from benchmarks.report import cell

DOCS = Path(__file__).resolve().parent.parent
ROOT = DOCS.parent
RESULTS = DOCS / "results"
#: the frames of an env page's animation: one per this many control steps, and the animation's frame time
FRAME_EVERY_STEPS = 25
FRAME_MS = 150


class DocsError(RuntimeError):
    """The code and its docstrings disagree (an undocumented ``info`` key, argument or section)."""


# -- the docstring -------------------------------------------------------------------------------------------------
def docstring_sections(cls) -> tuple[str, dict[str, str]]:
    """The summary line and the ``## Section`` bodies of ``cls``'s docstring, as Markdown."""
    doc = inspect.getdoc(cls) or ""
    parts = re.split(r"^## (.+)$", doc, flags=re.M)
    sections = {parts[i].strip(): to_markdown(parts[i + 1].strip()) for i in range(1, len(parts), 2)}
    return parts[0].strip().splitlines()[0], sections


def to_markdown(text: str) -> str:
    """A docstring section as MyST Markdown: RST literals and roles in MyST syntax, a table row's continuation
    lines joined to the row, a doctest in a fenced block."""
    out: list[str] = []
    for line in text.splitlines():
        if out and line.startswith("  ") and out[-1].startswith("|") and not out[-1].rstrip().endswith("|"):
            out[-1] = out[-1].rstrip() + " " + line.strip()
        else:
            out.append(line)
    md = "\n".join(out)
    md = re.sub(r":(py:)?(class|func|meth|mod|data|attr|exc):`~?([^`]+)`", r"{py:\2}`\3`", md)
    md = re.sub(r"``([^`]+)``", r"`\1`", md)
    if ">>> " in md:
        md = re.sub(r"((?:^>>> .*\n?|^\.\.\. .*\n?|^(?!\s*$).*\n?)+)", _fence_doctest, md, flags=re.M)
    return md


def _fence_doctest(m: re.Match) -> str:
    block = m.group(1)
    return f"```pycon\n{block.rstrip()}\n```\n" if block.lstrip().startswith(">>>") else block


def table_rows(section: str) -> list[list[str]]:
    """The body rows of the first Markdown table of ``section``, as lists of cells."""
    rows = [ln for ln in section.splitlines() if ln.startswith("|")]
    return [[c.strip() for c in ln.strip().strip("|").split(" | ")] for ln in rows[2:]]


def argument_docs(section: str) -> dict[str, str]:
    """Argument name -> its description, from the ``* `name`, `other`: text`` bullets of the Arguments section."""
    out: dict[str, str] = {}
    for item in re.split(r"^\* ", section, flags=re.M)[1:]:
        head, _, text = item.partition(": ")
        text = " ".join(text.split())
        for name in re.findall(r"`([A-Za-z_]\w*)`", head):
            out[name] = text
    return out


def _slug(env_id: str) -> str:
    return env_id.split("/", 1)[1]


# -- the facts of one id ---------------------------------------------------------------------------------------------
def env_facts(env_id: str) -> dict:
    """What an env page shows about ``env_id``, read from a made env, its task spec and the registry."""
    import gymnasium as gym
    import numpy as np

    from wind_grid_envs.envs.grid_env import WindGridEnv

    def info_keys(env) -> list[str]:
        """The keys of ``env``'s info at a reset and at a step."""
        _, at_reset = env.reset(seed=0)
        _, _, _, _, at_step = env.step(np.zeros(env.action_space.shape, np.float32))
        return [*at_reset, *at_step]

    spec = gym.spec(env_id)
    env = gym.make(env_id, oracle_state=True)
    u = env.unwrapped
    keys = dict.fromkeys(info_keys(env), "")
    try:  # the options that add keys (the 39-bus STATCOM)
        extra = gym.make(env_id, statcom=True)
        keys.update({k: "with `statcom=True`" for k in info_keys(extra) if k not in keys})
        extra.close()
    except ValueError:
        pass
    params = inspect.signature(WindGridEnv.__init__).parameters
    arguments = {n: spec.kwargs.get(n, p.default) for n, p in params.items() if n != "self"}
    task = u.task
    n_act = env.action_space.shape[0]
    dist = u.distribution
    facts = {
        "id": env_id,
        "spec": spec,
        "observation_space": str(env.observation_space),
        "action_space": str(env.action_space),
        "task": task,
        "layout": task.observation_layout(),
        "actions": list(zip(task.action_names[:n_act], u.action_limits_pu, strict=True)),
        "info_keys": keys,
        "arguments": arguments,
        "scenario": u.scenario,
        "distribution": dist,
        "split_sizes": {s: len(dist.split(s)) for s in ("train", "test")} if dist else None,
        "control_dt": u.control_dt,
        "h": u.core.sim.h,
        "coarse": u.core.sim.coarse_step_multiple,
    }
    env.close()
    return facts


def render_animation(env_id: str, path: Path) -> None:
    """An animated GIF of one episode of ``env_id`` with the PI loops alone (zero supplementary action; seed 0,
    the random envs' first draw), a frame every :data:`FRAME_EVERY_STEPS` control steps of the env's own
    ``render_mode="rgb_array"`` frame."""
    import gymnasium as gym
    import numpy as np
    from PIL import Image

    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    frames, step, done = [], 0, False
    while not done:
        _, _, term, trunc, _ = env.step(zero)
        done = term or trunc
        step += 1
        if step % FRAME_EVERY_STEPS == 0 or done:
            frames.append(Image.fromarray(env.render()).convert("P", palette=Image.Palette.ADAPTIVE, colors=64))
    env.close()
    path.parent.mkdir(parents=True, exist_ok=True)
    durations = [FRAME_MS] * (len(frames) - 1) + [2000]  # hold the last frame
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=durations, loop=0, optimize=True)


# -- the env pages -----------------------------------------------------------------------------------------------------
def _versions(env_id: str) -> tuple[str, list[str]]:
    import gymnasium as gym

    name = env_id.rsplit("-v", 1)[0]
    versions = sorted((i for i in gym.registry if i.rsplit("-v", 1)[0] == name), key=lambda i: int(i.rsplit("v", 1)[1]))
    return versions[-1], versions


def env_page(facts: dict, sections: dict[str, str], frame: str | None) -> str:
    """The Markdown of one env page."""
    env_id, spec, task = facts["id"], facts["spec"], facts["task"]
    newest, versions = _versions(env_id)
    scen = facts["scenario"]
    lines = [f"# {_slug(env_id)}", ""]
    if frame:
        lines += [f"```{{image}} {frame}", f":alt: an episode of {env_id} with the PI loops alone", "```", ""]
        lines += ["*An episode with the PI loops alone (zero supplementary action), rendered at build time by the "
                  "env's `render_mode=\"rgb_array\"`.*", ""]  # fmt: skip
    if facts["distribution"] is not None:
        d, sizes = facts["distribution"], facts["split_sizes"]
        what = (f"A random family on case `{d.case}`{f' (variant `{d.variant}`)' if d.variant else ''}: faults at "
                f"buses {', '.join(map(str, d.fault_buses))} ({', '.join(d.fault_kinds)}; "
                f"{', '.join(f'{x * 1e3:.0f}' for x in d.durations_s)} ms), wind "
                f"{', '.join(f'{w:g}' for w in d.winds_ms)} m/s, load x{', '.join(f'{x:g}' for x in d.load_levels)}; "
                f"{sizes['train']} training and {sizes['test']} held-out test scenarios (`split=\"train\"` or "
                f"`\"test\"`).")  # fmt: skip
    else:
        what = f"{scen.name}. Case `{scen.case}`{f', variant `{scen.variant}`' if scen.variant else ''}."
    lines += [what, ""]
    make = f'gym.make("{env_id}")'
    rows = [
        ("Action space", f"`{facts['action_space']}`"),
        ("Observation space", f"`{facts['observation_space']}`"),
        ("Import", f"`import wind_grid_envs` then `{make}`"),
        ("Vector env", f'`gym.make_vec("{env_id}", num_envs=N, vectorization_mode="vector_entry_point")`'),
        ("Task", f"`{task.__name__}` ({{py:mod}}`wind_grid_envs.envs.tasks`)"),
        ("max_episode_steps", f"{spec.max_episode_steps} (at the default `control_dt` = {facts['control_dt']} s)"),
        ("Integration step", f"{facts['h'] * 1e3:g} ms"
         + (f", {facts['coarse']} x that outside 0.1 s after each event (the step schedule)"
            if facts["coarse"] > 1 else ", uniform")),
        ("Versions", ", ".join(f"`{v}`" for v in versions) + ("" if env_id == newest else f" (newest: `{newest}`)")),
    ]  # fmt: skip
    lines += ["| | |", "|---|---|", *[f"| {a} | {cell(b)} |" for a, b in rows], ""]
    lines += ["## Description", "", sections["Description"], ""]
    lines += ["## Action space", "", f"`{facts['action_space']}`, element i scaled to its physical range:", "",
              "| index | action | physical value of +1 (pu) |", "|---|---|---|"]  # fmt: skip
    lines += [f"| {i} | `{name}` | {limit:g} |" for i, (name, limit) in enumerate(facts["actions"])]
    lines += ["", sections["Action space"], ""]
    lines += ["## Observation space", "", f"`{facts['observation_space']}`: each signal's deviation at t, t-1, t-2, "
              "divided by its scale:", "", "| indices | signal | scale |", "|---|---|---|"]  # fmt: skip
    for name, (i, scale) in facts["layout"].items():
        lines.append(f"| {i}-{i + 2} | `{name}` | {scale:g} |")
    lines += ["", sections["Observation space"], ""]
    angle = f" and the angle `{task.angle_key}`" if task.angle_key else ""
    lines += ["## Rewards", "", f"This id's reward signals: {', '.join(f'`{k}`' for k in task.reward_keys)}{angle}.",
              "", sections["Rewards"], ""]  # fmt: skip
    lines += _arguments_section(facts, sections["Arguments"])
    lines += _info_section(facts, sections["Info"])
    for name in ("Starting state", "Episode end", "Rendering", "Linearisation", "Attributes", "Example",
                 "Version history"):  # fmt: skip
        lines += [f"## {name}", "", sections[name], ""]
    return "\n".join(lines)


def _arguments_section(facts: dict, section: str) -> list[str]:
    docs = argument_docs(section)
    missing = [n for n in facts["arguments"] if n not in docs]
    if missing:
        raise DocsError(f"WindGridEnv's docstring (## Arguments) does not describe: {', '.join(missing)}")
    lines = ["## Arguments", "", f"`gym.make(\"{facts['id']}\", **kwargs)`; this id's defaults (its registered "
             "keyword arguments over the signature's):", "",
             "| argument | default | meaning |", "|---|---|---|"]  # fmt: skip
    for name, default in facts["arguments"].items():
        lines.append(f"| `{name}` | `{default!r}` | {cell(docs[name])} |")
    return [*lines, ""]


def _info_section(facts: dict, section: str) -> list[str]:
    rows = table_rows(section)
    described: dict[str, list[str]] = {}
    for row in rows:
        for key in re.findall(r"`(\w+)`", row[0]):
            described[key] = row
    keys = dict(facts["info_keys"])
    keys.setdefault("reason", "")  # only when terminated (its row says so)
    missing = [k for k in keys if k not in described]
    if missing:
        raise DocsError(f"WindGridEnv's docstring (## Info) does not describe the info key(s) {', '.join(missing)}")
    lines = ["## Info", "", "The keys of this id's `info` (from a reset and a step; `oracle_*` with "
             "`oracle_state=True`):", "", "| key | meaning | unit |", "|---|---|---|"]  # fmt: skip
    for key, note in keys.items():
        row = described[key]
        meaning = row[1] + (f" ({note})" if note else "")
        lines.append(f"| `{key}` | {cell(meaning)} | {cell(row[2]) if len(row) > 2 else ''} |")
    return [*lines, ""]


def env_index(all_facts: list[dict]) -> str:
    lines = ["# Environments", "",
             "Every id registered by `import wind_grid_envs`, one page each, generated from the code (spaces, "
             "task spec, arguments, `info` keys) and from `WindGridEnv`'s docstring. The `-v1` ids run the "
             "simulator's step schedule; their `-v0` stay registered with uniform steps, so published `-v0` "
             "results reproduce.", "",
             "| id | system | actions | observations | max_episode_steps |", "|---|---|---|---|---|"]  # fmt: skip
    for f in all_facts:
        what = f["scenario"].name if f["distribution"] is None else f"random family on `{f['distribution'].case}`"
        lines.append(f"| [{f['id']}]({_slug(f['id'])}.md) | {cell(what)} | {len(f['actions'])} "
                     f"| {len(f['layout']) * 3} | {f['spec'].max_episode_steps} |")  # fmt: skip
    lines += ["", "```{toctree}", ":hidden:", "", *[_slug(f["id"]) for f in all_facts], "```", ""]
    return "\n".join(lines)


def env_pages(out: Path, frames: bool = True) -> list[Path]:
    """``out/index.md`` and one page per registered ``WindGrid/`` id (with its animation under ``out/frames/``
    when ``frames``); returns the pages."""
    import gymnasium as gym

    import wind_grid_envs  # noqa: F401  (registers the ids)
    from wind_grid_envs.envs.grid_env import WindGridEnv

    _, sections = docstring_sections(WindGridEnv)
    ids = sorted(i for i in gym.registry if i.startswith("WindGrid/"))
    all_facts, pages = [], []
    for env_id in ids:
        facts = env_facts(env_id)
        frame = None
        if frames:
            gif = out / "frames" / f"{_slug(env_id)}.gif"
            render_animation(env_id, gif)
            frame = f"frames/{gif.name}"
        pages.append(_write(out / f"{_slug(env_id)}.md", env_page(facts, sections, frame)))
        all_facts.append(facts)
    pages.insert(0, _write(out / "index.md", env_index(all_facts)))
    return pages


# -- results and validation ------------------------------------------------------------------------------------------
def _include(path: Path, heading_offset: int = 1) -> list[str]:
    """The Markdown file ``path`` of ``docs/results/``, its headings moved down ``heading_offset`` levels and its
    relative links and images re-rooted at ``docs/`` (where the generated page is)."""
    here = path.parent.relative_to(DOCS).as_posix()
    text = path.read_text()
    text = re.sub(r"^(#+) ", lambda m: "#" * (len(m.group(1)) + heading_offset) + " ", text, flags=re.M)

    def link(m: re.Match) -> str:
        target = path.parent / m.group(1)
        if not target.exists():  # a report's listing of a figure that docs/results/ does not keep
            return f"] (`{m.group(1)}`, not kept in docs/results)"
        return f"]({here}/{m.group(1)})"

    text = re.sub(r"\]\((?!https?:|/|#)([^)]+)\)", link, text)
    return [text, ""]


def results_page() -> str:
    """The Results page: the headline table computed from ``summary.json`` and ``costs.json``, the figures, the
    full report and the studies' tables, all from ``docs/results/``."""
    from benchmarks.report import FIGURES, headline_table

    summary = json.loads((RESULTS / "summary.json").read_text())
    costs = json.loads((RESULTS / "costs.json").read_text())
    report = (RESULTS / "report.md").read_text()
    head = [
        re.sub(r"^- command: (.*)$", r"- command: `\1`", ln) for ln in report.splitlines()[1:8] if ln.startswith("- ")
    ]
    lines = ["# Results", "",
             "Generated from `docs/results/` at every build: the comparison's report (`report.md`, `summary.json`, "
             "`costs.json`, written by `wind-grid-bench compare`), its figures and the studies' tables. The run:", "",
             *head, "",
             "Cost Σ(−r) after the fault of the reported trial (GrHDP and HDP: trial 2; Model-HDP, LS-HDP, LS-GrHDP: "
             "trial 41), mean ± std over seeds; vs PI: the mean relative change with its 95 % bootstrap interval, "
             "the seeds with a lower cost than PI and the worst seed's cost / PI's; score: PI = 0, the LQR oracle "
             "= 1.", "", headline_table(summary, costs), "", "## Figures", ""]  # fmt: skip
    for name, caption in FIGURES.items():
        if (RESULTS / "figures" / name).is_file():
            lines += [f"```{{figure}} results/figures/{name}", f":alt: {caption}", "", caption, "```", ""]
    lines += ["## The report", "", *_include(RESULTS / "report.md")]
    for name, title in (("adp_ablation.md", "Why the faithful GrHDP and HDP barely beat PI"),
                        ("model_hdp.md", "Model-HDP: its levers")):  # fmt: skip
        if (RESULTS / name).is_file():
            lines += [f"## {title}", "", *_include(RESULTS / name)]
    for sub in sorted(RESULTS.glob("*.d/**/report.md")) + sorted(RESULTS.glob("*.d/README.md")):
        lines += [f"## `{sub.relative_to(RESULTS).as_posix()}`", "", *_include(sub)]
    return "\n".join(lines)


def cartpole_table() -> list[str]:
    """The cart-pole benchmark table, computed from ``adp_cartpole.d/*_100runs.json``."""
    from benchmarks.studies.adp_cartpole import PUBLISHED

    lines = ["| agent, condition | runs | success | mean trials | median trials | published (He 2012 Table 2) |",
             "|---|---|---|---|---|---|"]  # fmt: skip
    for path in sorted((RESULTS / "adp_cartpole.d").glob("*_100runs.json"), reverse=True):
        blob = json.loads(path.read_text())
        for key, s in blob["summary"].items():
            agent, noise = key.split("/")
            pub = PUBLISHED.get(agent, {}).get(noise)
            lines.append(f"| {agent}, {noise} | {s['runs']} | {s['success_pct']:.0f} % | {s['mean_trials']:.1f} "
                         f"| {s['median_trials']:g} | {f'{pub[0]} % / {pub[1]}' if pub else '-'} |")  # fmt: skip
    return lines


def levers_table() -> list[str]:
    """The cart-pole levers, from ``adp_cartpole.d/levers/*.json`` (each file's arguments and summary)."""
    lines = ["| file | noise | lr floor | friction | runs | success per agent |", "|---|---|---|---|---|---|"]
    for path in sorted((RESULTS / "adp_cartpole.d" / "levers").glob("*.json")):
        blob = json.loads(path.read_text())
        a = blob["args"]
        succ = ", ".join(f"{k.split('/')[0]} {s['success_pct']:.0f} %" for k, s in blob["summary"].items())
        lines.append(f"| `{path.name}` | {', '.join(a['noise'])} | {a.get('lr_final') or 'the papers'} "
                     f"| {'yes' if a.get('friction') else 'no'} | {a['runs']} | {succ} |")  # fmt: skip
    return lines


def andes_table() -> list[str]:
    """The simulator against ANDES, from ``validation.json`` (``benchmarks/studies/validation_vs_andes.py``)."""
    blob = json.loads((RESULTS / "validation.json").read_text())
    tol = blob["tolerances"]
    lines = ["| case (ANDES's) | buses | power flow: max \\|ΔV\\| (pu), Δθ (rad) | fault | speeds (pu) "
             "| bus voltages (pu) | tie power (% of range) | modes 0.2-3 Hz: n, max Δf/f, max Δζ (pp) "
             "| states (ANDES) |", "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for case, r in blob["cases"].items():
        tie = f"{r['tie_pct_of_range']:.2f}" if "tie_pct_of_range" in r else "-"
        lines.append(f"| `{case}` ({r['andes_case']}) | {r['buses']} | {r['power_flow_v_pu']:.1e}, "
                     f"{r['power_flow_angle_rad']:.1e} | {r['fault']} | {r['speed_pu']:.1e} | {r['voltage_pu']:.1e} "
                     f"| {tie} | {len(r['modes'])}, {r['mode_freq_rel']:.1e}, {r['mode_damping_pp']:.2f} "
                     f"| {r['states']} ({r['states_andes']}) |")  # fmt: skip
    lines.append(f"| tolerance (the tests') | | {tol['power_flow_pu']:g} | | {tol['speed_pu']:g} "
                 f"| {tol['voltage_pu']:g} | {tol['tie_pct_of_range']:g} "
                 f"| {tol['mode_freq_rel']:g}, {tol['mode_damping_pp']:g} | |")  # fmt: skip
    lines += ["", "The lightly damped modes (ζ below 30 %), here and in ANDES:", ""]
    for case, r in blob["cases"].items():
        shown = [m for m in r["modes"] if m[1] < 0.3]
        text = "; ".join(f"{f:.3f} Hz {100 * z:.2f} % ({fr:.3f}, {100 * zr:.2f} %)" for f, z, fr, zr in shown)
        lines.append(f"- `{case}`: {text or 'none'}")
    dist = blob["kundur_disturbances"]
    labels = [k for k in next(iter(dist.values())) if k != "disturbance"]
    lines += ["", "`kundur_andes` through disturbances across the network, at three integration settings: the "
              "largest rotor-speed difference (pu) and tie-power difference (% of its range), the switching "
              "instants left out:", "",
              "| disturbance | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]  # fmt: skip
    for row in dist.values():
        cells = [f"{row[k]['speed_pu']:.1e} pu, {row[k]['tie_pct_of_range']:.2f} %" for k in labels]
        lines.append(f"| {row['disturbance']} | " + " | ".join(cells) + " |")
    return [*lines, "", f"Measured by `{blob['command'].strip()}` ({blob['reference']}).", ""]


def validation_page() -> str:
    """The Validation page: the agents on their published benchmark (tables computed from the per-run results),
    the simulator against ANDES (from ``validation.json``) and the test suite's other checks
    (``guide/validation_checks.md``)."""
    lines = ["# Validation", "",
             "The agents are validated on their own published benchmark, as the engine is on ANDES. Generated from "
             "`docs/results/adp_cartpole.d/` at every build (`python benchmarks/studies/adp_cartpole.py --out ...` "
             "writes those files).", "", "## The cart-pole benchmark", "",
             "He, Ni & Fu 2012 / Si & Wang 2001 protocol: Gymnasium's CartPole dynamics, ±10 N from the sign of u, "
             "r = −1 at failure and 0 otherwise, success = a trial of 6,000 steps within 1,000 trials, each run "
             "with its own seed; `agents.GrHDP` and `agents.HDP` with their defaults.", "",
             *cartpole_table(), "", "Levers for the actuator-noise gap (seeds 0-19, a 250-trial budget):", "",
             *levers_table(), "", "## The simulator against ANDES", "",
             "Power flow, a three-phase fault and the modes of every validation case with an ANDES 2.0 reference, "
             "generated from `docs/results/validation.json`:", "", *andes_table(),
             "```{include} guide/validation_checks.md", ":heading-offset: 1", "```", ""]  # fmt: skip
    return "\n".join(lines)


# -- Sphinx ------------------------------------------------------------------------------------------------------------
def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)
    return path


def generate(app) -> None:
    src = Path(app.srcdir)
    env_pages(src / "environments")
    _write(src / "results.md", results_page())
    _write(src / "validation.md", validation_page())


def markdown_docstrings(app, what, name, obj, options, lines) -> None:
    """autodoc: a docstring in Gymnasium's Markdown sections (``## Action space`` ...) is not reStructuredText;
    the API reference shows its summary and points to the env pages, which render those sections."""
    if any(line.startswith("## ") for line in lines):
        lines[:] = [lines[0], "", "Its spaces, reward, arguments, ``info`` keys, episode end and versions, for each "
                    "registered id: :doc:`/environments/index`.", ""]  # fmt: skip


def plain_text_bars(app, what, name, obj, options, lines) -> None:
    """autodoc: the docstrings write an absolute value as ``|x|``, which reStructuredText reads as a
    substitution; outside literals the bars are escaped."""
    for i, line in enumerate(lines):
        if "|" in line:
            parts = re.split(r"(``[^`]*``)", line)
            lines[i] = "".join(p if p.startswith("``") else p.replace("|", "\\|") for p in parts)


def _exists(dotted: str) -> bool:
    """Whether ``dotted`` names a module, or an attribute path inside one (a dataclass field without a default
    included)."""
    import importlib

    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for i, attr in enumerate(parts[cut:]):
            if hasattr(obj, attr):
                obj = getattr(obj, attr)
            else:
                return cut + i == len(parts) - 1 and attr in getattr(obj, "__annotations__", {})
        return True
    return False


#: the packages whose names a docstring may reference
OWN_PACKAGES = ("wind_grid_envs", "agents", "benchmarks")


def _own_object(target: str, module: str, cls: str):
    """What ``target`` (as a docstring wrote it: absolute, relative with leading dots, or the tail of a dotted
    name such as ``kernel.advance_serial``) names in this project's loaded modules, or None. An instance
    attribute of the current class (``self.<target>`` in its source) counts."""
    bare = target.lstrip(".")
    base = module.split(".") if module else []
    candidates = [target, *(".".join([*base[:k], bare]) for k in range(len(base), 0, -1))]
    if cls:
        candidates.append(f"{module}.{cls}.{bare}")  # a member of the current class, inherited ones too
    own = sorted(m for m in list(sys.modules) if m.split(".")[0] in OWN_PACKAGES)
    head = bare.split(".")[0]
    candidates += [f"{m}.{bare}" for m in own]  # a name of any of the project's modules
    candidates += [m + bare[len(head) :] for m in own if m.endswith("." + head)]  # a module's tail
    for dotted in candidates:
        if dotted.split(".")[0] in OWN_PACKAGES and _exists(dotted):
            return dotted
    if cls and "." not in bare:
        import importlib

        try:
            owner = getattr(importlib.import_module(module), cls)
            if f"self.{bare}" in inspect.getsource(owner):
                return f"{module}.{cls}.{bare}"
        except (ImportError, AttributeError, OSError, TypeError):
            pass
    return None


def undocumented_reference(app, env, node, contnode):
    """A reference to one of this project's names that exists but has no page of the API reference (a private
    module, a helper, an instance attribute) is shown as code without a link; a name that does not exist stays a
    broken reference, which ``-W`` fails."""
    from docutils import nodes

    if node.get("refdomain") != "py":
        return None
    found = _own_object(node["reftarget"].lstrip("~"), node.get("py:module") or "", node.get("py:class") or "")
    return nodes.literal(text=contnode.astext()) if found else None


def setup(app):
    app.connect("builder-inited", generate)
    app.connect("autodoc-process-docstring", markdown_docstrings)
    app.connect("autodoc-process-docstring", plain_text_bars)
    app.connect("missing-reference", undocumented_reference)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}


if __name__ == "__main__":
    target = Path(sys.argv[1])
    for p in env_pages(target / "environments"):
        print(p)
    _write(target / "results.md", results_page())
    _write(target / "validation.md", validation_page())
