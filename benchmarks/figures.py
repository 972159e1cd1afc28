"""The paper's figures from the comparison's traces (seed 0 of each agent), as PNG files in ``<out>/figures``.

Every agent has its own colour and line style (:data:`STYLE`); the PI baseline is drawn dashed on top, so an agent
that barely changes the PI response (a curve on top of the PI one) leaves both visible. The titles say "seed 0".

* Fig. 10 / 11: Scenario I / II, six panels (P12, G1-G3 rotor-angle difference, wind-farm voltage and active
  power, DFIG rotor current, STATCOM Q), every agent overlaid.
* Fig. 14: the GrHDP action net's weights from the inputs to its first hidden unit, trials 1 and 2 (Zhangdong).
* Fig. 15: the supplementary control signal dQref of GrHDP (and HDP) in Zhangdong.
* Fig. 16 / 17: bus-15 voltage / current in Zhangdong, every agent overlaid.
"""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .jobs import AGENTS, write_atomic  # noqa: E402
from .report import load_results, per_seed  # noqa: E402

SIX_PANELS = [
    ("p12_mw", "P12 (MW)", 1.0),
    ("delta12_rad", "δ1 − δ3 (deg)", 180.0 / np.pi),
    ("v_wind_pu", "wind-farm voltage (pu)", 1.0),
    ("p_wind_mw", "wind-farm P (MW)", 1.0),
    ("i_rotor_pu", "DFIG rotor current (pu)", 1.0),
    ("q_statcom_mvar", "STATCOM Q (Mvar)", 1.0),
]


#: line style per agent: distinct colour and dash, the PI reference dashed on top of the others
STYLE = {
    "pi": {"color": "black", "linestyle": "--", "linewidth": 1.5, "zorder": 6, "label": "PI"},
    "hdp": {"color": "tab:orange", "linestyle": "-", "linewidth": 1.0, "zorder": 4, "label": "HDP"},
    "grhdp": {"color": "tab:red", "linestyle": "-", "linewidth": 1.3, "zorder": 5, "label": "GrHDP"},
    "model-hdp": {"color": "tab:olive", "linestyle": "-", "linewidth": 1.8, "zorder": 5, "label": "Model-HDP"},
    "ls-hdp": {"color": "tab:olive", "linestyle": "--", "linewidth": 1.0, "zorder": 4, "label": "LS-HDP"},
    "ls-grhdp": {"color": "tab:olive", "linestyle": (0, (1, 2)), "linewidth": 1.2, "zorder": 4, "label": "LS-GrHDP"},
    "pod": {"color": "tab:brown", "linestyle": "--", "linewidth": 1.0, "zorder": 4, "label": "POD"},
    "lqr": {"color": "0.45", "linestyle": (0, (1, 1)), "linewidth": 1.2, "zorder": 4, "label": "LQR (oracle)"},
    "ppo": {"color": "tab:blue", "linestyle": "-.", "linewidth": 0.9, "zorder": 3, "label": "PPO"},
    "sac": {"color": "tab:green", "linestyle": ":", "linewidth": 1.1, "zorder": 3, "label": "SAC"},
    "td3": {"color": "tab:purple", "linestyle": (0, (5, 1, 1, 1)), "linewidth": 0.9, "zorder": 3, "label": "TD3"},
    "ppo-scn": {"color": "tab:cyan", "linestyle": "-.", "linewidth": 1.0, "zorder": 3, "label": "PPO (scenario)"},
    "sac-scn": {"color": "tab:olive", "linestyle": ":", "linewidth": 1.2, "zorder": 3, "label": "SAC (scenario)"},
    "td3-scn": {
        "color": "tab:pink",
        "linestyle": (0, (5, 1, 1, 1)),
        "linewidth": 1.0,
        "zorder": 3,
        "label": "TD3 (scenario)",
    },
    "rllib-ppo": {
        "color": "tab:gray",
        "linestyle": (0, (3, 1, 1, 1, 1, 1)),
        "linewidth": 1.0,
        "zorder": 3,
        "label": "PPO (RLlib)",
    },
}
#: the seed whose traces the figures plot
SEED = 0


def _traces(out: Path, scenario: str, seed: int = SEED) -> dict:
    tr = {}
    for agent in AGENTS:
        p = out / "traces" / f"{agent}__{scenario}__s{seed}.npz"
        if p.exists():
            with np.load(p) as z:
                tr[agent] = {k: z[k] for k in z.files}
    return tr


def save_png(fig, path: Path) -> None:
    """Write ``fig`` as a PNG (110 dpi) atomically and close it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    write_atomic(path, buf.getvalue())


def line_panels(curves: dict, panels: list[tuple[str, str]], title: str, lw: float = 1.0):
    """A 3 x 2 figure of time series: ``curves`` maps a legend name to a dict of arrays (``"t"`` and the keys of
    ``panels``, a list of six (key, axis label))."""
    fig, axes = plt.subplots(3, 2, figsize=(11, 8.5), sharex=True)
    for ax, (key, label) in zip(axes.flat, panels, strict=True):
        for name, c in curves.items():
            ax.plot(c["t"], c[key], lw=lw, label=name)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def draw_six_panel(tr: dict, title: str):
    """The Fig. 10/11 figure of ``tr`` (agent -> trace arrays), every agent in its :data:`STYLE`."""
    fig, axes = plt.subplots(3, 2, figsize=(11, 8.5), sharex=True)
    for ax, (key, label, k) in zip(axes.ravel(), SIX_PANELS, strict=True):
        for agent, d in tr.items():
            if f"sig_{key}" in d:
                ax.plot(d["t"], d[f"sig_{key}"] * k, **STYLE[agent])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=8, ncol=3)
    fig.suptitle(f"{title} (seed {SEED})")
    fig.tight_layout()
    return fig


def six_panel(tr: dict, title: str, path: Path) -> bool:
    if not tr:
        return False
    save_png(draw_six_panel(tr, title), path)
    return True


def single(tr: dict, key: str, ylabel: str, title: str, path: Path, agents=AGENTS) -> bool:
    tr = {a: d for a, d in tr.items() if a in agents and f"sig_{key}" in d}
    if not tr:
        return False
    fig, ax = plt.subplots(figsize=(8, 4))
    for agent, d in tr.items():
        ax.plot(d["t"], d[f"sig_{key}"], **STYLE[agent])
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{title} (seed {SEED})")
    fig.tight_layout()
    save_png(fig, path)
    return True


def weights(tr: dict, path: Path) -> bool:
    d = tr.get("grhdp")
    if d is None or "weights" not in d:
        return False
    trials = [(k, d[key]) for k, key in ((1, "weights_trial1"), (2, "weights")) if key in d]
    fig, axes = plt.subplots(1, len(trials), figsize=(6 * len(trials), 4), sharey=True, squeeze=False)
    for ax, (k, w) in zip(axes[0], trials, strict=True):
        t = d["t"][: len(w)]
        for i in range(w.shape[1]):
            ax.plot(t, w[:, i], lw=0.9, label=f"input {i}")
        moved = np.flatnonzero(np.any(w != w[0], axis=1))
        if len(moved):  # the paper's Fig. 14 shows the fault and the adaptation after it
            ax.set_xlim(t[moved[0]] - 0.2, min(t[moved[0]] + 2.0, t[-1]))
            ax.axvline(t[moved[0]], color="0.6", lw=0.8, ls=":")
        ax.set_xlabel("time (s)")
        ax.set_title(f"trial {k}" + ("" if len(moved) else " (no adaptation)"))
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("weight")
    axes[0, -1].legend(fontsize=7, ncol=4)
    fig.suptitle(f"Fig. 14: GrHDP action net, weights from the inputs into hidden unit 1 (seed {SEED})")
    fig.tight_layout()
    save_png(fig, path)
    return True


def cost_boxplots(costs: dict, path: Path) -> bool:
    """One panel per scenario: the per-seed cost of every agent as a box (seeds as dots), PI's cost dashed."""
    fig = cost_boxplots_figure(costs)
    if fig is None:
        return False
    save_png(fig, path)
    return True


def cost_boxplots_figure(costs: dict):
    """The figure of :func:`cost_boxplots` (None if no scenario has several seeds). Each panel is as wide as its
    agents need (0.38 in each) and the agent names stand upright, so they cannot overlap."""
    from .jobs import SCENARIOS

    scens = [s for s in SCENARIOS if s in costs and max(len(v) for v in costs[s].values()) > 1]
    if not scens:
        return None
    n_agents = max(sum(a in costs[s] and a != "pi" for a in AGENTS) for s in scens)
    width = max(4.2, 0.38 * n_agents + 1.2)
    fig, axes = plt.subplots(1, len(scens), figsize=(width * len(scens), 5.0), squeeze=False)
    for ax, scen in zip(axes[0], scens, strict=True):
        by = costs[scen]
        agents = [a for a in AGENTS if a in by and a != "pi"]
        data = [[v for _, v in sorted(by[a].items())] for a in agents]
        if agents:
            ax.boxplot(data, showfliers=False)
            for i, vals in enumerate(data, start=1):
                ax.plot(np.full(len(vals), i) + np.linspace(-0.12, 0.12, len(vals)), vals, ".", color="0.3", ms=4)
            ax.set_xticks(range(1, len(agents) + 1), agents, rotation=90, ha="center", fontsize=8)
        if "pi" in by:
            ax.axhline(float(np.mean(list(by["pi"].values()))), color=STYLE["pi"].get("color", "k"), ls="--",
                       label="PI")  # fmt: skip
            ax.legend(fontsize=8)
        ax.set_title(scen)
        ax.set_ylabel("cost Σ(−r)")
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle("Per-seed cost (online learners: their reported trial)")
    fig.tight_layout()
    return fig


def learning_curves(out: Path, path: Path) -> bool:
    """Per training env: each SB3 or RLlib algorithm's learning curve (the deterministic policy's post-fault cost on the
    evaluation scenario against env steps), mean over its training seeds with a +-1 std band, and PI's cost."""
    import json

    curves: dict = {}
    for ev in sorted((Path(out) / "models").glob("*/evaluation.json")):
        d = ev.parent
        if not (d / "learning_curve.csv").exists():
            continue
        meta = json.loads(ev.read_text())
        data = np.genfromtxt(d / "learning_curve.csv", delimiter=",", names=True)
        curves.setdefault(meta["train_env"], {}).setdefault(meta["algo"], []).append(
            (np.atleast_1d(data["timesteps"]), np.atleast_1d(data["post_fault_cost"]), meta["post_fault_cost_pi"])
        )
    if not curves:
        return False
    fig, axes = plt.subplots(1, len(curves), figsize=(4.6 * len(curves), 3.8), squeeze=False)
    for ax, (env_id, by_algo) in zip(axes[0], sorted(curves.items()), strict=True):
        pi = None
        for algo, runs in sorted(by_algo.items()):
            grid = np.linspace(0, min(r[0][-1] for r in runs), 50)
            ys = np.array([np.interp(grid, r[0], r[1]) for r in runs])
            style = STYLE[algo]
            ax.plot(
                grid,
                ys.mean(0),
                color=style["color"],
                label=f"{style['label']} ({len(runs)} seed{'' if len(runs) == 1 else 's'})",
            )
            ax.fill_between(grid, ys.mean(0) - ys.std(0), ys.mean(0) + ys.std(0), color=style["color"], alpha=0.2)
            pi = runs[0][2]
        if pi is not None:
            ax.axhline(pi, **{k: v for k, v in STYLE["pi"].items() if k != "zorder"})
        ax.set_title(env_id.split("/")[-1], fontsize=9)
        ax.set_xlabel("env steps")
        ax.set_ylabel("post-fault cost Σ(−r)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("SB3 and RLlib learning curves (deterministic policy on the evaluation scenario; mean ± std over "
                 "seeds)")  # fmt: skip
    fig.tight_layout()
    save_png(fig, path)
    return True


def make_figures(out: Path) -> list[Path]:
    """Every figure whose traces exist; returns the files written."""
    out = Path(out)
    d = out / "figures"
    d.mkdir(parents=True, exist_ok=True)
    tr = {scen: _traces(out, scen) for scen in ("two-area-1", "two-area-2", "zhangdong")}  # each read once
    zd = tr["zhangdong"]
    learners = ("grhdp", "hdp", "ppo", "sac", "td3", "rllib-ppo")
    figures = {
        "fig10_scenario1.png": lambda p: six_panel(tr["two-area-1"], "Fig. 10: Scenario I, three-phase fault at B9", p),
        "fig11_scenario2.png": lambda p: six_panel(tr["two-area-2"], "Fig. 11: Scenario II, fault near B8", p),
        "fig14_grhdp_weights.png": lambda p: weights(zd, p),
        "fig15_control_signal.png": lambda p: single(zd, "dq_ref_pu", "ΔQref (pu)",
                                                     "Fig. 15: supplementary control signal", p, learners),
        "fig16_bus15_voltage.png": lambda p: single(zd, "v_b15_pu", "V bus 15 (pu)",
                                                    "Fig. 16: Zhangdong bus-15 voltage", p),
        "fig17_bus15_current.png": lambda p: single(zd, "i_b15_pu", "I bus 15 (pu)",
                                                    "Fig. 17: Zhangdong bus-15 current", p),
        "cost_boxplots.png": lambda p: cost_boxplots(per_seed(load_results(out)), p),
        "learning_curves.png": lambda p: learning_curves(out, p),
    }  # fmt: skip
    return [d / name for name, draw in figures.items() if draw(d / name)]


__all__ = ["STYLE", "cost_boxplots", "draw_six_panel", "learning_curves", "make_figures"]
