"""The comparison report: Markdown tables (mean ± std over seeds per agent and scenario, best marked) and the
check of the paper's ordering (GrHDP better than HDP better than PI)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from wind_grid_envs.envs.tasks import TASKS

from .jobs import AGENTS, BENCH_SCENARIOS, SCENARIOS, scenario_kind, write_atomic

#: reported columns per kind (the env's task name): (metric key, header, better = "low" | "high" | None), each
#: task's published ``report_columns`` (wind_grid_envs/envs/tasks.py)
COLUMNS = {name: list(task.report_columns) for name, task in TASKS.items()}
#: metric key -> its name in the report
METRIC_NAMES = {key: name for cols in COLUMNS.values() for key, name, _ in cols}
#: what each figure of ``benchmarks.figures`` shows
FIGURES = {
    "fig10_scenario1.png": "Fig. 10: Scenario I (two-area-1), P12, G1-G3 angle, farm voltage and power, rotor current, "
    "STATCOM Q",
    "fig11_scenario2.png": "Fig. 11: Scenario II (two-area-2), the same six panels",
    "fig14_grhdp_weights.png": "Fig. 14: GrHDP action-net weights into hidden unit 1, trials 1 and 2 (Zhangdong)",
    "fig15_control_signal.png": "Fig. 15: the supplementary signal ΔQref of the learning agents (Zhangdong)",
    "fig16_bus15_voltage.png": "Fig. 16: bus-15 voltage (Zhangdong)",
    "fig17_bus15_current.png": "Fig. 17: bus-15 current (Zhangdong)",
    "cost_boxplots.png": "Per-seed cost of every agent and scenario (box plots; GrHDP and HDP trial 2; PI dashed)",
    "learning_curves.png": "SB3 and RLlib learning curves: cost of the deterministic policy against training env "
    "steps, per training env (mean ± std over training seeds; PI dashed)",
}
#: the paper's claims: per scenario, the metrics on which GrHDP < HDP < PI (lower is better)
PAPER_CLAIMS = {
    "two-area-1": ("p12_peak_dev_pu", "delta12_max_swing_rad", "cost"),
    "two-area-2": ("p12_peak_dev_pu", "delta12_max_swing_rad", "cost"),
    "zhangdong": ("v_b15_dev_integral_pu_s", "i_b15_dev_integral_pu_s", "cost"),
}


def load_results(out: Path) -> list[dict]:
    res = []
    for p in sorted((Path(out) / "results").glob("*.json")):
        try:
            res.append(json.loads(p.read_text()))
        except ValueError:
            continue
    return res


def summarise(results: list[dict]) -> dict:
    """{scenario: {agent: {metric: (mean, std, n)}}} over seeds."""
    groups: dict = {}
    for r in results:
        j = r["job"]
        groups.setdefault(j["scenario"], {}).setdefault(j["agent"], []).append(r["metrics"])
    out: dict = {}
    for scen, by_agent in groups.items():
        for agent, ms in by_agent.items():
            stats = {}
            for k in ms[0]:
                v = np.array([float(m[k]) for m in ms], float)
                fin = v[np.isfinite(v)]
                mean = float(fin.mean()) if len(fin) else math.nan
                std = float(fin.std(ddof=1)) if len(fin) > 1 else 0.0
                stats[k] = (mean, std, len(fin), len(v))
            out.setdefault(scen, {})[agent] = stats
    return out


def per_seed(results: list[dict], metric: str = "cost") -> dict:
    """{scenario: {agent: {seed: value}}} of one metric (default the cost), for the per-seed tables and box plots."""
    out: dict = {}
    for r in results:
        j = r["job"]
        if metric in r["metrics"]:
            out.setdefault(j["scenario"], {}).setdefault(j["agent"], {})[int(j["seed"])] = float(r["metrics"][metric])
    return out


def _resampled_means(v: np.ndarray, rng, n_boot: int) -> np.ndarray:
    """``n_boot`` bootstrap means of ``v`` (its values resampled with replacement)."""
    return v[rng.integers(0, len(v), (n_boot, len(v)))].mean(axis=1)


def paired_to_pi(costs: dict, agent: str, n_boot: int = 10000, seed: int = 0) -> dict | None:
    """An agent's cost against PI's, paired over seeds: mean relative change (%), seeds better than PI, and a
    bootstrap 95 % confidence interval of the mean relative change (resampling seeds with replacement, percentile
    interval). PI is deterministic, so every seed's pair is (agent's cost at that seed, PI's cost)."""
    pi, mine = costs.get("pi"), costs.get(agent)
    if not pi or not mine:
        return None
    pi_cost = float(np.mean(list(pi.values())))
    v = np.array([c for _, c in sorted(mine.items())], float)
    v = v[np.isfinite(v)]
    if len(v) == 0 or pi_cost == 0:
        return None
    rel = 100.0 * (v - pi_cost) / pi_cost
    rng = np.random.default_rng(seed)
    boot = _resampled_means(rel, rng, n_boot)
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return {"n": len(rel), "mean_pct": float(rel.mean()), "lo_pct": float(lo), "hi_pct": float(hi),
            "better": int(np.sum(v < pi_cost)), "pi_cost": pi_cost}  # fmt: skip


def cell(text: str) -> str:
    """``text`` as a Markdown table cell (a bare ``|`` would split it)."""
    return text.replace("|", "\\|")


def _fmt_stable(mean, std, n, n_all):
    return f"{round(mean * n_all)}/{n_all}"


def seed_spread(mean: float, std: float) -> float:
    """``std`` over seeds, 0 where it is rounding noise only (a deterministic agent: the same cost every seed)."""
    return 0.0 if std <= 1e-9 * abs(mean) else std


def _fmt(mean, std, n, n_all):
    if not math.isfinite(mean):
        return "n/a"
    std = seed_spread(mean, std)
    s = f"{mean:.4g}" if n_all == 1 else f"{mean:.4g} ± {std:.2g}"
    return s + (f" ({n}/{n_all})" if n < n_all else "")


def ordering(summary: dict) -> list[tuple]:
    """Rows (scenario, metric, grhdp, hdp, pi, holds) for the paper's claims present in ``summary``."""
    rows = []
    for scen, metrics in PAPER_CLAIMS.items():
        by = summary.get(scen, {})
        if not all(a in by for a in ("grhdp", "hdp", "pi")):
            continue
        for m in metrics:
            if not all(m in by[a] for a in ("grhdp", "hdp", "pi")):
                continue
            g, h, p = (by[a][m][0] for a in ("grhdp", "hdp", "pi"))
            rows.append((scen, m, g, h, p, bool(g < h < p)))
    return rows


def scenario_kinds(results: list[dict]) -> dict[str, str]:
    """{scenario: the kind (task name) of its env} as the results recorded it."""
    return {r["job"]["scenario"]: r["kind"] for r in results if "kind" in r}


def markdown(summary: dict, meta: dict | None = None, figures=(), costs: dict | None = None,
             kinds: dict | None = None) -> str:  # fmt: skip
    """The report: per scenario a table of every agent's metrics (the columns of the scenario's task,
    ``COLUMNS``), the paper's ordering, the per-seed costs against PI, and the figures.

    :param figures: the figure files written beside the report (``<out>/figures/*.png``), listed with captions.
    :param costs: :func:`per_seed` costs; with two or more seeds the report adds the per-seed section.
    :param kinds: {scenario: task name} (:func:`scenario_kinds`); a scenario not in it: its env's
        (:func:`scenario_kind`).
    """
    lines = ["# wind_grid_envs: the paper's comparison", ""]
    if meta:
        lines += [f"- {k}: {v}" for k, v in meta.items()] + [""]
    lines += ["Mean ± sample std over seeds; **bold** = best per column (lower cost, deviations and times; higher",
              "damping ratio and fault voltage), where the agents differ. GrHDP and HDP: trial 2 of the online",
              "protocol. Cost: Σ(−r) of eq. (9) or (11) over the steps after the fault is applied. Peaks are taken",
              "over the env's samples, one per 20 ms control step; at a fault or clearing instant the sample shows",
              "the network after the switching (where the DFIG rotor current peaks). Stable runs: runs without loss",
              "of stability, of all runs.", ""]  # fmt: skip
    for scen in SCENARIOS:
        if scen not in summary:
            continue
        by = summary[scen]
        kind = (kinds or {}).get(scen) or scenario_kind(scen)
        cols = [c for c in COLUMNS[kind] if any(c[0] in s for s in by.values())]
        env_id = SCENARIOS[scen][0]
        split = BENCH_SCENARIOS[scen].split
        lines += [f"## {scen} ({env_id}{f', {split} split' if split else ''})", ""]
        lines.append("| agent | " + " | ".join(cell(c[1]) for c in cols) + " |")
        lines.append("|---|" + "---|" * len(cols))
        best = {}
        for key, _, better in cols:
            vals = {a: s[key][0] for a, s in by.items() if key in s and math.isfinite(s[key][0])}
            shown = {a: float(f"{v:.4g}") for a, v in vals.items()}  # as printed: equal cells tie
            if better and shown and len(set(shown.values())) > 1:  # no best where every agent ties
                best[key] = (min if better == "low" else max)(shown.values())
        for agent in [a for a in AGENTS if a in by]:
            cells = []
            for key, _, _better in cols:
                if key not in by[agent]:
                    cells.append("")
                    continue
                c = (_fmt_stable if key == "stable" else _fmt)(*by[agent][key])
                if key in best and math.isfinite(by[agent][key][0]) and float(f"{by[agent][key][0]:.4g}") == best[key]:
                    c = f"**{c}**"
                cells.append(cell(c))
            lines.append(f"| {agent} | " + " | ".join(cells) + " |")
        lines.append("")
    rows = ordering(summary)
    if rows:
        lines += ["## The paper's ordering: GrHDP < HDP < PI", "",
                  "| scenario | metric | GrHDP | HDP | PI | holds |", "|---|---|---|---|---|---|"]  # fmt: skip
        for scen, m, g, h, p, ok in rows:
            name = cell(METRIC_NAMES.get(m, m))
            lines.append(f"| {scen} | {name} | {g:.4g} | {h:.4g} | {p:.4g} | {'yes' if ok else '**no**'} |")
        differ = [r for r in rows if not r[5]]
        lines.append("")
        if differ:
            lines.append(f"The measured ordering differs from the paper's in {len(differ)} of {len(rows)} comparisons "
                         "(rows marked **no**, numbers above).")  # fmt: skip
        else:
            lines.append("The measured ordering matches the paper's in every comparison above.")
        lines.append("")
    lines += _per_seed_section(costs or {})
    lines += _claims_section(costs or {})
    figures = [Path(f) for f in figures]
    if figures:
        lines += ["## Figures", "",
                  "Each figure plots seed 0 of every agent that ran (GrHDP and HDP: trial 2, Fig. 14 both trials); "
                  "the other seeds are in the tables only.", ""]  # fmt: skip
        lines += [f"- [{FIGURES.get(f.name, f.stem)}](figures/{f.name})" for f in figures] + [""]
    return "\n".join(lines)


def _per_seed_section(costs: dict) -> list[str]:
    """Per scenario: every agent's cost at each seed, and each agent against PI paired over seeds."""
    shown = {s: by for s, by in costs.items() if max((len(v) for v in by.values()), default=0) > 1}
    if not shown:
        return []
    lines = ["## Per seed: cost against PI", "",
             "Cost Σ(−r) of each seed (GrHDP and HDP: trial 2). Against PI: the mean relative change over seeds, its",
             "95 % bootstrap confidence interval (seeds resampled with replacement, 10,000 times, percentile",
             "interval; PI is deterministic, so each seed pairs with PI's one cost) and the seeds with a lower cost",
             "than PI. An interval that excludes 0 is a difference the seeds resolve.", ""]  # fmt: skip
    for scen in [s for s in SCENARIOS if s in shown]:
        by = shown[scen]
        seeds = sorted({k for v in by.values() for k in v})
        lqr = "lqr" in by and "pi" in by
        head = "| agent | " + " | ".join(f"s{k}" for k in seeds) + " | vs PI (95 % CI) | better |"
        head += " score (PI 0, LQR 1) |" if lqr else ""
        lines += [f"### {scen}", "", head, "|---|" + "---|" * (len(seeds) + 2 + lqr)]
        for agent in [a for a in AGENTS if a in by]:
            vals = " | ".join(f"{by[agent][k]:.4g}" if k in by[agent] else "" for k in seeds)
            st = paired_to_pi(by, agent) if agent != "pi" else None
            vs = ""
            if st:  # one seed has no spread to bootstrap: its change only, no interval
                vs = (f"{st['mean_pct']:+.1f} % [{st['lo_pct']:+.1f}, {st['hi_pct']:+.1f}]" if st["n"] > 1
                      else f"{st['mean_pct']:+.1f} % (one seed: no CI)")  # fmt: skip
            better = f"{st['better']}/{st['n']}" if st else ""
            row = f"| {agent} | {vals} | {vs} | {better} |"
            if lqr:
                sc = normalised_score(by, agent)
                row += f" {sc:+.2f} |" if math.isfinite(sc) else " |"
            lines.append(row)
        lines.append("")
    if any("lqr" in by for by in shown.values()):
        lines += ["Score: (PI's cost - the agent's mean cost) / (PI's cost - the LQR's): 0 is PI, 1 the LQR bound "
                  "(a full-state oracle on the linearised plant, not a deployable controller), negative worse than "
                  "PI.", ""]  # fmt: skip
    return lines


#: the paper's claims, as (better agent, worse agent): each is tested per scenario on the per-seed costs
CLAIMS = (("grhdp", "pi"), ("hdp", "pi"), ("grhdp", "hdp"))


def claim_test(costs: dict, better: str, worse: str, n_boot: int = 10000, seed: int = 0) -> dict | None:
    """Is ``better``'s mean cost below ``worse``'s? The relative difference of the mean costs over seeds (%) and
    its 95 % bootstrap interval (each agent's seeds resampled with replacement, independently: the two agents'
    seeds are not paired, an online learner's seed k and another's share only the env seed; percentile
    interval). The verdict: ``supported`` if the interval lies below 0, ``contradicted`` if above, else ``not
    resolved`` by these seeds."""
    a, b = costs.get(better), costs.get(worse)
    if not a or not b:
        return None
    va, vb = (np.array([c for c in x.values() if math.isfinite(c)], float) for x in (a, b))
    if len(va) == 0 or len(vb) == 0 or vb.mean() == 0:
        return None
    rng = np.random.default_rng(seed)
    ma, mb = _resampled_means(va, rng, n_boot), _resampled_means(vb, rng, n_boot)
    rel = 100.0 * (ma - mb) / mb
    lo, hi = np.percentile(rel, [2.5, 97.5])
    verdict = "supported" if hi < 0 else "contradicted" if lo > 0 else "not resolved"
    if min(len(va), len(vb)) < 2:  # one agent's single seed has no spread: the resampling would ignore it
        verdict = "not resolved (one seed)"
    return {"diff_pct": float(100.0 * (va.mean() - vb.mean()) / vb.mean()), "lo_pct": float(lo), "hi_pct": float(hi),
            "n": (len(va), len(vb)), "verdict": verdict}  # fmt: skip


def _claims_section(costs: dict) -> list[str]:
    """Per scenario and paper claim (GrHDP < PI, HDP < PI, GrHDP < HDP on cost): the bootstrap verdict."""
    rows = []
    for scen in [s for s in SCENARIOS if s in costs]:
        for better, worse in CLAIMS:
            st = claim_test(costs[scen], better, worse)
            if st and max(st["n"]) > 1:
                rows.append((scen, better, worse, st))
    if not rows:
        return []
    lines = ["## The paper's claims: significance", "",
             "Each claim on the mean cost over seeds: the relative difference, its 95 % bootstrap confidence interval "
             "(10,000 resamples of each agent's seeds, independently; percentile interval) and the verdict: "
             "supported if the interval lies below 0, contradicted if above, else not resolved by these seeds.", "",
             "| scenario | claim | difference of mean cost | 95 % CI | seeds | verdict |",
             "|---|---|---|---|---|---|"]  # fmt: skip
    for scen, better, worse, st in rows:
        claim = f"{STYLE_NAMES.get(better, better)} < {STYLE_NAMES.get(worse, worse)}"
        ci = f"[{st['lo_pct']:+.1f}, {st['hi_pct']:+.1f}] %" if min(st["n"]) > 1 else "n/a (one seed)"
        lines.append(f"| {scen} | {claim} | {st['diff_pct']:+.1f} % | {ci} | {st['n'][0]} / {st['n'][1]} | "
                     f"{st['verdict']} |")  # fmt: skip
    n_sup = sum(r[3]["verdict"] == "supported" for r in rows)
    lines += ["", f"Supported in {n_sup} of {len(rows)} claims.", ""]
    return lines


STYLE_NAMES = {"grhdp": "GrHDP", "hdp": "HDP", "model-hdp": "Model-HDP", "ls-hdp": "LS-HDP", "ls-grhdp": "LS-GrHDP",
               "pi": "PI"}  # fmt: skip


def normalised_score(costs: dict, agent: str) -> float:
    """(PI - agent) / (PI - LQR) of the mean costs over seeds: 0 = PI, 1 = the LQR bound."""
    mean = {a: float(np.mean([c for c in costs[a].values() if math.isfinite(c)] or [math.nan]))
            for a in (agent, "pi", "lqr") if a in costs}  # fmt: skip
    if {agent, "pi", "lqr"} - set(mean) or not all(map(math.isfinite, mean.values())) or mean["pi"] == mean["lqr"]:
        return math.nan
    return (mean["pi"] - mean[agent]) / (mean["pi"] - mean["lqr"])


#: how each agent learns, for the compute table
LEARNS_FROM = {"pi": "nothing (fixed PI loops)", "hdp": "online: trial 1, then adapts through trial 2",
               "grhdp": "online: trial 1, then adapts through trial 2",
               "model-hdp": "online: 40 exploring trials, then adapts through trial 41",
               "ls-hdp": "online: 40 exploring trials, then adapts through trial 41",
               "ls-grhdp": "online: 40 exploring trials, then adapts through trial 41",
               "pod": "the linearised model (residue tuning)",
               "lqr": "the linearised model (oracle: full state)"}  # fmt: skip


def compute_rows(out: Path, results: list[dict]) -> list[tuple]:
    """(agent, learns from, env steps before the evaluation, training wall s, evaluation wall s per episode), the
    means over seeds (SB3, RLlib: over their trainings, from ``models/*/evaluation.json``)."""
    from .jobs import RLLIB_AGENTS, TRAINED_AGENTS, Job, sb3_algo

    by: dict = {}
    for r in results:
        job, m = r["job"], r["metrics"]
        d = by.setdefault(job["agent"], {"steps": [], "train": [], "eval": []})
        d["eval"].append(float(m.get("wall_time_s", math.nan)))
        if job["agent"] in TRAINED_AGENTS:
            ev = Path(out) / "models" / Job(**job).train_key / "evaluation.json"
            if ev.exists():
                e = json.loads(ev.read_text())
                d["steps"].append(float(e["timesteps"]))
                d["train"].append(float(e["wall_s"]))
        elif "steps_before" in r:
            d["steps"].append(float(r["steps_before"]))
    rows = []
    for agent in [a for a in AGENTS if a in by]:
        d = by[agent]
        if agent in TRAINED_AGENTS:
            env = "its paper scenario" if agent.endswith("-scn") else "the random train split"
            name = "RLlib PPO" if agent in RLLIB_AGENTS else sb3_algo(agent).upper()
            learns = f"{name} on {env}"
        else:
            learns = LEARNS_FROM.get(agent, "")
        mean = lambda v: float(np.nanmean(v)) if v and np.isfinite(v).any() else math.nan  # noqa: E731
        rows.append((agent, learns, mean(d["steps"]), mean(d["train"]), mean(d["eval"])))
    return rows


def _compute_section(rows: list[tuple]) -> list[str]:
    if not rows:
        return []
    lines = ["## Compute per agent", "",
             "Env steps and wall time an agent uses before the evaluated episode (means over seeds; SB3, RLlib: over "
             "their trainings), and the wall time of one evaluated episode, on this run's machine.", "",
             "| agent | learns from | env steps before evaluation | training wall (s) | evaluation wall (s) |",
             "|---|---|---|---|---|"]  # fmt: skip
    for agent, learns, steps, train, ev in rows:
        f = lambda v, p: "" if not math.isfinite(v) else f"{v:.{p}f}"  # noqa: E731
        lines.append(f"| {agent} | {learns} | {f(steps, 0)} | {f(train, 0)} | {f(ev, 2)} |")
    return lines + [""]


def write_report(out: Path, meta: dict | None = None, figures=()) -> Path:
    """``<out>/report.md`` and ``<out>/summary.json`` from the results in ``<out>/results`` (see :func:`markdown`)."""
    results = load_results(out)
    summary = summarise(results)
    p = Path(out) / "report.md"
    md = markdown(summary, meta, figures, per_seed(results), scenario_kinds(results))
    compute = "\n".join(_compute_section(compute_rows(out, results)))
    if compute:
        md = md.replace("## Figures", compute + "\n## Figures", 1) if "## Figures" in md else md + "\n" + compute
    write_atomic(p, md.encode())
    write_atomic(Path(out) / "summary.json", json.dumps(summary, indent=1).encode())
    write_atomic(Path(out) / "costs.json", json.dumps(per_seed(results), indent=1).encode())
    return p


#: the agents' names in the headline table
HEADLINE_NAMES = {**STYLE_NAMES, "pod": "POD", "lqr": "LQR (oracle)",
                  **{a: f"{a.upper()} (family)" for a in ("ppo", "sac", "td3")},
                  **{f"{a}-scn": f"{a.upper()} (scenario)" for a in ("ppo", "sac", "td3")},
                  "rllib-ppo": "RLlib PPO (family)"}  # fmt: skip
#: the headline table's last column: the paper's damping figure per scenario kind (none for a test split)
HEADLINE_EXTRA = {"two_area": "p12_mode_damping", "two_area_wecc": "p12_mode_damping",
                  "zhangdong": "v_b15_dev_integral_pu_s", "ieee39_wind": "p_tie_mode_damping"}  # fmt: skip


def _minus(text: str) -> str:
    """Typographic minus signs in a number's text."""
    return text.replace("-", "\u2212")


def headline_table(summary: dict, costs: dict) -> str:
    """The comparison in one Markdown table (the README's and the Results page's): per scenario and agent, the
    cost Σ(−r) (mean ± std over seeds), the mean relative change against PI with its 95 % bootstrap interval, the
    seeds better than PI and the worst seed's cost / PI's (:func:`paired_to_pi`), the score (PI 0, LQR 1,
    :func:`normalised_score`) and the damping figure of the scenario (ζ of the ΔP12 mode, or ∫|ΔV15| in
    Zhangdong). ``summary`` and ``costs`` as :func:`write_report` writes them (``summary.json``, ``costs.json``)."""
    lines = ["| scenario | agent | cost Σ(−r) | vs PI (95 % CI), seeds better, worst | score "
             "| ζ of ΔP12 mode / ∫\\|ΔV15\\| (pu s) |", "|---|---|---|---|---|---|"]  # fmt: skip
    for scen in [s for s in SCENARIOS if s in summary]:
        by = costs.get(scen, {})
        extra_key = None if scen.endswith("-test") else HEADLINE_EXTRA.get(scenario_kind(scen))
        first = True
        for agent in [a for a in AGENTS if a in summary[scen]]:
            stats = summary[scen][agent]
            mean = stats["cost"][0]
            std = seed_spread(mean, stats["cost"][1])
            seeds = [c for c in by.get(agent, {}).values() if math.isfinite(c)]
            cost = f"{mean:.4g}" if std == 0 else f"{mean:.4g} ± {std:.2g}"
            vs = ""
            st = paired_to_pi(by, agent) if agent != "pi" else None
            if st and std == 0:
                vs = f"{st['mean_pct']:+.1f} %"
            elif st:
                worst = max(seeds) / st["pi_cost"]
                vs = (f"{st['mean_pct']:+.1f} % [{st['lo_pct']:+.1f}, {st['hi_pct']:+.1f}], "
                      f"{st['better']}/{st['n']}, worst {worst:.3f}")  # fmt: skip
            sc = normalised_score(by, agent) if by else math.nan
            score = f"{sc:.2f}" if math.isfinite(sc) else ""
            extra = stats.get(extra_key, (math.nan,))[0] if extra_key else math.nan
            extra_s = f"{extra:.3g}" if math.isfinite(extra) else ""
            name = HEADLINE_NAMES.get(agent, agent)
            lines.append(f"| {scen if first else ''} | {name} | {_minus(cost)} | {_minus(vs)} | {_minus(score)} "
                         f"| {_minus(extra_s)} |")  # fmt: skip
            first = False
    return "\n".join(lines)


__all__ = [
    "COLUMNS",
    "FIGURES",
    "cell",
    "claim_test",
    "headline_table",
    "markdown",
    "ordering",
    "paired_to_pi",
    "per_seed",
    "summarise",
    "write_report",
]
