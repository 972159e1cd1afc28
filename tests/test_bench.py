"""The benchmark CLI: end-to-end quick comparison, resume after a kill, Ray, the folder lock and the report."""

from __future__ import annotations

import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from benchmarks.cli import QUICK_HELP, build_jobs, compare_parser
from benchmarks.cli import main as bench_main
from benchmarks.jobs import Job
from benchmarks.report import markdown, ordering
from benchmarks.runner import FolderLockedError, _Lock, run_jobs

ENV = {**os.environ, "OMP_NUM_THREADS": "1"}


def _finite_metrics(res: dict) -> None:
    m = res["metrics"]
    for k in ("cost", "i_rotor_peak_pu", "wall_time_s"):
        assert math.isfinite(m[k]), (res["key"], k, m[k])
    assert isinstance(m["stable"], bool)


@pytest.mark.slow
def test_compare_quick_writes_report_one_result_per_job_and_the_figures(quick_comparison):
    out, proc = quick_comparison  # the README's full comparison with --quick (tests/conftest.py)
    assert proc.returncode == 0, proc.stderr[-3000:]
    # --quick keeps ppo in both training modes, and the online learners but LS-GrHDP
    agents = ["pi", "hdp", "grhdp", "model-hdp", "ls-hdp", "pod", "lqr", "ppo", "ppo-scn"]
    jobs = build_jobs(agents, ["two-area-1", "two-area-2", "zhangdong", "two-area-random-test"], 1, 1, 1024, 2)
    files = sorted((out / "results").glob("*.json"))
    assert sorted(f.stem for f in files) == sorted(j.key for j in jobs)
    for f in files:
        _finite_metrics(json.loads(f.read_text()))
    report = (out / "report.md").read_text()
    for scen in ("two-area-1", "two-area-2", "zhangdong", "two-area-random-test"):
        assert f"## {scen}" in report
    assert "The paper's ordering" in report
    figs = {p.name for p in (out / "figures").glob("*.png")}
    assert figs == {"fig10_scenario1.png", "fig11_scenario2.png", "fig14_grhdp_weights.png",
                    "fig15_control_signal.png", "fig16_bus15_voltage.png", "fig17_bus15_current.png",
                    "learning_curves.png"}  # fmt: skip
    assert all((out / "figures" / f).stat().st_size > 10_000 for f in figs)
    summary = json.loads((out / "summary.json").read_text())
    assert math.isfinite(summary["two-area-1"]["grhdp"]["cost"][0])
    for f in figs:  # the report lists every figure it wrote, and says which seed they show
        assert f"(figures/{f})" in report
    assert "seed 0" in report
    assert not (out / ".lock").exists()  # the folder lock is gone once the run has ended


@pytest.mark.slow
def test_quick_compare_trains_sb3_in_both_modes_with_a_learning_curve_each(quick_comparison):
    """The SB3 smoke run in both training modes: PPO on the random train split (family) and on each paper
    scenario itself (scenario), each with its learning curve; the report's compute table lists both."""
    out, proc = quick_comparison
    assert proc.returncode == 0, proc.stderr[-3000:]
    trained = {d.name.split("__")[1] for d in (out / "models").iterdir() if (d / "model.zip").exists()}
    assert trained == {"TwoAreaRandom-v1", "ZhangdongRandom-v1", "TwoArea-v1", "TwoAreaWeak-v1", "Zhangdong-v1"}
    for d in (out / "models").iterdir():
        with open(d / "learning_curve.csv") as f:
            rows = list(csv.DictReader(f))
        assert rows and all(math.isfinite(float(r["post_fault_cost"])) for r in rows), d.name
        assert float(rows[-1]["timesteps"]) == json.loads((d / "evaluation.json").read_text())["timesteps"]
    report = (out / "report.md").read_text()
    for learns in ("ppo \\| PPO on the random train split", "ppo-scn \\| PPO on its paper scenario"):
        row = rf"\| {learns} \| (\d+) \|"
        m = re.search(row, report)
        assert m and int(m.group(1)) >= 1024, row  # PPO trains whole rollouts: at least the 1,024-step budget
    assert "| lqr | the linearised model (oracle: full state) | 0 |" in report


def test_train_on_expands_the_sb3_agents_and_a_scenario_agent_skips_the_held_out_split():
    from benchmarks.cli import expand_train_modes

    assert expand_train_modes(["pi", "ppo", "sac"], ["family", "scenario"]) == ["pi", "ppo", "ppo-scn", "sac",
                                                                                  "sac-scn"]  # fmt: skip
    assert expand_train_modes(["ppo", "td3-scn"], ["scenario"]) == ["ppo-scn", "td3-scn"]
    jobs = build_jobs(["ppo", "ppo-scn"], ["two-area-1", "two-area-random-test"], 5, 3, None, None)
    assert sorted(j.key for j in jobs) == sorted(
        [f"ppo__two-area-1__s{k}" for k in range(3)] + [f"ppo-scn__two-area-1__s{k}" for k in range(3)]
        + [f"ppo__two-area-random-test__s{k}" for k in range(3)]
    )  # fmt: skip
    scn = Job("ppo-scn", "two-area-1", 0)
    assert scn.train_key.startswith("ppo__TwoArea-v1__s0") and Job("ppo", "two-area-1", 0).train_key.startswith(
        "ppo__TwoAreaRandom-v1__s0"
    )
    with pytest.raises(ValueError, match="held-out"):
        Job("sac-scn", "two-area-random-test", 0)
    with pytest.raises(SystemExit):
        bench_main(["compare", "--train-on", "scenarios"])


def test_a_claim_is_supported_only_when_its_bootstrap_interval_excludes_zero():
    from benchmarks.report import claim_test

    pi = {k: 40.0 for k in range(5)}
    clear = claim_test({"grhdp": {0: 35.0, 1: 36.0, 2: 34.0, 3: 35.5, 4: 36.5}, "pi": pi}, "grhdp", "pi")
    assert clear["verdict"] == "supported" and clear["hi_pct"] < 0 and clear["diff_pct"] == pytest.approx(-11.5)
    noisy = claim_test({"grhdp": {0: 30.0, 1: 50.0, 2: 35.0, 3: 45.0, 4: 39.0}, "pi": pi}, "grhdp", "pi")
    assert noisy["verdict"] == "not resolved" and noisy["lo_pct"] < 0 < noisy["hi_pct"]
    worse = claim_test({"grhdp": {k: 45.0 + k for k in range(5)}, "hdp": pi}, "grhdp", "hdp")
    assert worse["verdict"] == "contradicted"
    assert claim_test({"pi": pi}, "grhdp", "pi") is None
    md = markdown({"two-area-1": {"pi": _stats(40.0, 0.4), "grhdp": _stats(35.4, 0.4)}},
                  costs={"two-area-1": {"pi": pi, "grhdp": {0: 35.0, 1: 36.0, 2: 34.0, 3: 35.5, 4: 36.5}}})  # fmt: skip
    assert "## The paper's claims: significance" in md and "| two-area-1 | GrHDP < PI | -11.5 % |" in md
    assert "Supported in 1 of 1 claims." in md


def test_the_normalised_score_puts_pi_at_zero_and_the_lqr_bound_at_one():
    from benchmarks.report import normalised_score

    costs = {"pi": {0: 40.0}, "lqr": {0: 30.0}, "pod": {0: 32.0}, "grhdp": {0: 41.0, 1: 43.0}}
    assert normalised_score(costs, "pi") == 0.0 and normalised_score(costs, "lqr") == 1.0
    assert normalised_score(costs, "pod") == pytest.approx(0.8)
    assert normalised_score(costs, "grhdp") == pytest.approx(-0.2)  # worse than PI: negative
    assert math.isnan(normalised_score({"pi": {0: 40.0}, "pod": {0: 32.0}}, "pod"))  # no LQR, no score


def test_the_compute_table_reports_the_env_steps_each_agent_used_before_evaluation(tmp_path):
    from benchmarks.report import compute_rows

    model = tmp_path / "models" / Job("sac", "two-area-1", 0, 5000).train_key
    model.mkdir(parents=True)
    (model / "evaluation.json").write_text(json.dumps({"timesteps": 5000, "wall_s": 50.0}))
    results = [{"job": {"agent": "grhdp", "scenario": "two-area-1", "seed": 0, "sb3_timesteps": None, "n_test": None},
                "metrics": {"wall_time_s": 1.0}, "steps_before": 500.0},
               {"job": {"agent": "sac", "scenario": "two-area-1", "seed": 0, "sb3_timesteps": 5000, "n_test": None},
                "metrics": {"wall_time_s": 0.5}}]  # fmt: skip
    rows = {r[0]: r for r in compute_rows(tmp_path, results)}
    assert rows["grhdp"][2:] == (500.0, pytest.approx(math.nan, nan_ok=True), 1.0)
    assert rows["sac"][1] == "SAC on the random train split" and rows["sac"][2:] == (5000.0, 50.0, 0.5)


@pytest.mark.slow
def test_a_killed_compare_resumes_without_recomputing_or_losing_finished_jobs(tmp_path):
    out = tmp_path / "bench"
    args = [sys.executable, "-m", "benchmarks", "compare", "--agents", "pi,grhdp", "--scenarios",
            "two-area-1,zhangdong", "--seeds", "3", "--workers", "1", "--out", str(out)]  # fmt: skip
    n_jobs = 2 * 2 * 3
    proc = subprocess.Popen(args, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + 300
    while len(list((out / "results").glob("*.json"))) < 3:
        assert proc.poll() is None, "the run ended before it could be killed"
        assert time.monotonic() < deadline
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in (out / "results").glob("*.json")}
    assert 3 <= len(before) < n_jobs, len(before)
    for data in before.values():
        json.loads(data[1])  # every visible result is complete
    done = subprocess.run(args, env=ENV, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert f"{n_jobs - len(before)} jobs run, {len(before)} skipped" in done.stdout
    after = {p.name: p for p in (out / "results").glob("*.json")}
    assert len(after) == n_jobs
    keys = [json.loads(p.read_text())["key"] for p in after.values()]
    assert len(set(keys)) == n_jobs
    for name, (mtime, data) in before.items():
        assert after[name].stat().st_mtime_ns == mtime and after[name].read_bytes() == data, f"{name} recomputed"
    # a third run has nothing left to do
    again = subprocess.run(args, env=ENV, capture_output=True, text=True, timeout=300)
    assert f"0 jobs run, {n_jobs} skipped" in again.stdout


def test_a_result_of_other_settings_under_the_same_key_is_not_reused(tmp_path):
    """A --quick run (2 test scenarios) and a full one write results under the same key into the same folder: the
    full run recomputes, it does not report the quick numbers."""
    from benchmarks.jobs import Job
    from benchmarks.runner import done_result, run_jobs

    quick, full = Job("pi", "two-area-random-test", 0, None, 1), Job("pi", "two-area-random-test", 0, None, 2)
    assert quick.key == full.key
    assert run_jobs([quick], tmp_path, workers=1)["ran"] == 1
    assert done_result(tmp_path, quick) is not None and done_result(tmp_path, full) is None
    assert run_jobs([full], tmp_path, workers=1)["ran"] == 1
    assert json.loads((tmp_path / "results" / f"{full.key}.json").read_text())["n_episodes"] == 2


@pytest.mark.slow
def test_two_jobs_run_through_a_local_ray_instance(tmp_path):
    import ray  # in the dev extra

    jobs = [Job("pi", "two-area-1", 0), Job("pi", "zhangdong", 0)]
    try:
        stats = run_jobs(jobs, tmp_path, ray_address="local")
    finally:
        ray.shutdown()
    assert stats == {"ran": 2, "skipped": 0, "trained": 0}
    for j in jobs:
        _finite_metrics(json.loads((tmp_path / "results" / f"{j.key}.json").read_text()))


def test_a_second_run_on_a_locked_folder_refuses(tmp_path):
    lock = _Lock(tmp_path)
    try:
        with pytest.raises(FolderLockedError, match="in use"):
            run_jobs([Job("pi", "two-area-1", 0)], tmp_path, workers=1)
    finally:
        lock.release()
    assert not (tmp_path / "results").exists()


def _stats(cost, peak):
    return {"cost": (cost, 0.1, 3, 3), "p12_peak_dev_pu": (peak, 0.01, 3, 3), "stable": (1.0, 0.0, 3, 3)}


def test_report_marks_the_best_agent_and_states_where_the_paper_ordering_fails():
    summary = {"two-area-1": {"pi": _stats(40.0, 0.40), "hdp": _stats(42.0, 0.38), "grhdp": _stats(39.0, 0.37)}}
    md = markdown(summary)
    assert "| grhdp | **39 ± 0.1** | **0.37 ± 0.01** |" in md
    rows = {r[1]: r[5] for r in ordering(summary)}
    assert rows == {"p12_peak_dev_pu": True, "cost": False}
    assert "differs from the paper's in 1 of 2" in md


def test_bad_compare_arguments_are_rejected_with_the_option_named(capsys):
    with pytest.raises(SystemExit):
        bench_main(["compare", "--agents", "pi,dqn"])
    assert "--agents" in capsys.readouterr().err
    with pytest.raises(ValueError, match="scenario"):
        Job("pi", "three-area", 0)
    assert bench_main(["nonsense"]) == 2


def _tables(md: str) -> list[list[list[str]]]:
    """Every Markdown table of ``md`` as rows of cells (a ``\\|`` stays inside its cell)."""
    tables, cur = [], []
    for line in md.splitlines() + [""]:
        if line.startswith("|"):
            cur.append([c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]])
        elif cur:
            tables.append(cur)
            cur = []
    return tables


def _full_summary() -> dict:
    summary = json.loads((Path(__file__).parent.parent / "docs/results/summary.json").read_text())
    return {sc: {a: {k: tuple(v) for k, v in d.items()} for a, d in by.items()} for sc, by in summary.items()}


@pytest.mark.parametrize("source", ["markdown()", "docs/results/report.md"])
def test_every_report_table_has_as_many_cells_in_each_row_as_in_its_header(source):
    md = markdown(_full_summary()) if source == "markdown()" else (Path(__file__).parent.parent / source).read_text()
    tables = _tables(md)
    # one table per scenario section, the paper's ordering, each per-seed scenario, the claims and the compute
    sections = [ln for ln in md.splitlines() if ln.startswith("## ") and not ln.startswith("## Per seed")]
    sections = [ln for ln in sections if not ln.startswith("## Figures")]
    per_seed_scenarios = [ln for ln in md.splitlines() if ln.startswith("### ")]
    assert len(tables) == len(sections) + len(per_seed_scenarios) >= 5, (len(tables), sections)
    for table in tables:
        assert set(table[1]) == {"---"}, table[1]
        assert all(len(row) == len(table[0]) for row in table), [len(r) for r in table]
    assert r"peak \|ΔP12\| (pu)" in md


def test_the_ordering_table_names_metrics_as_the_tables_do():
    rows = [r for r in _tables(markdown(_full_summary()))[-1][2:]]
    assert [r[1] for r in rows[:3]] == [r"peak \|ΔP12\| (pu)", "max Δδ13 (rad)", "cost Σ(−r)"]
    assert not any("_" in r[1] for r in rows)  # no metric keys such as p12_peak_dev_pu


def test_report_counts_stable_runs_and_bolds_no_column_where_every_agent_ties():
    summary = {"two-area-1": {"pi": _stats(40.0, 0.40), "hdp": _stats(42.0, 0.40), "grhdp": _stats(39.0, 0.40)}}
    md = markdown(summary)
    assert "| grhdp | **39 ± 0.1** | 0.4 ± 0.01 | 3/3 |" in md  # a tie (peak) and all stable: nothing bolded
    assert "**3/3**" not in md and "1 ± 0" not in md


def test_report_lists_the_figures_and_says_they_show_seed_0(tmp_path):
    figs = [tmp_path / "figures" / n for n in ("fig10_scenario1.png", "fig16_bus15_voltage.png")]
    md = markdown({"two-area-1": {"pi": _stats(40.0, 0.4)}}, figures=figs)
    assert "## Figures" in md and "seed 0" in md
    assert "(figures/fig10_scenario1.png)" in md and "(figures/fig16_bus15_voltage.png)" in md


def test_fig10_draws_pi_dashed_on_top_so_an_identical_agent_does_not_hide_it():
    import matplotlib.pyplot as plt
    import numpy as np

    from benchmarks.figures import STYLE, draw_six_panel

    t = np.linspace(0, 1, 20)
    trace = {f"sig_{k}": np.sin(t) for k in ("p12_mw", "delta12_rad", "v_wind_pu", "p_wind_mw", "i_rotor_pu",
                                             "q_statcom_mvar")}  # fmt: skip
    fig = draw_six_panel({a: {"t": t, **trace} for a in ("ppo", "pi", "grhdp")}, "Fig. 10")
    try:
        assert "seed 0" in fig._suptitle.get_text()
        for ax in fig.axes:
            lines = {ln.get_label(): ln for ln in ax.get_lines()}
            assert set(lines) == {"PI", "PPO", "GrHDP"}
            assert lines["PI"].get_zorder() > max(ln.get_zorder() for n, ln in lines.items() if n != "PI")
            assert lines["PI"].get_linestyle() == "--"
    finally:
        plt.close(fig)
    styles = {(s["color"], str(s["linestyle"])) for s in STYLE.values()}
    assert len(styles) == len(STYLE)  # every agent distinguishable


def test_compare_help_documents_every_option_with_its_choices_and_default(capsys):
    with pytest.raises(SystemExit):
        bench_main(["compare", "--help"])
    assert "--scenarios LIST" in capsys.readouterr().out
    helps = {a.dest: a.help for a in compare_parser()._actions}
    assert all(helps.values()), helps
    assert ("pi,hdp,grhdp,model-hdp,ls-hdp,ls-grhdp,pod,lqr,ppo,sac,td3,ppo-scn,sac-scn,td3-scn,rllib-ppo (default: "
            "all but rllib-ppo, which needs the rllib extra)") in helps["agents"]  # fmt: skip
    assert "rllib-ppo" not in compare_parser().parse_args([]).agents  # the default runs without the rllib extra
    assert "two-area-1,two-area-2,zhangdong,two-area-random-test,two-area-wecc,ieee39-wind (default: two-area-1," \
           "two-area-2,zhangdong,two-area-random-test;" in helps["scenarios"]  # fmt: skip
    assert "(default bench_out)" in helps["out"]


def test_perf_help_documents_num_envs(capsys):
    with pytest.raises(SystemExit):
        bench_main(["perf", "--help"])
    assert "sub-envs of the vector-env benchmark (default 256)" in " ".join(capsys.readouterr().out.split())


def test_top_level_help_is_plain_text_listing_every_command(capsys):
    assert bench_main(["--help"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("usage: wind-grid-bench")
    assert "``" not in text and "::" not in text  # no raw reST
    for cmd in ("compare", "evaluate", "perf", "warmup"):
        assert f"    {cmd} " in text


def test_quick_run_duration_is_the_same_in_the_help_and_the_readme():
    import readme_commands

    readme = " ".join(readme_commands.text().split())  # the README and the guide pages
    duration = re.search(r"about \d+ s per scenario on 2 cores", QUICK_HELP).group(0)
    assert readme.count(duration) >= 2  # the fresh-machine command and the benchmark section


def test_the_folder_lock_file_is_removed_when_a_run_ends(tmp_path):
    run_jobs([], tmp_path, workers=1)
    assert not (tmp_path / ".lock").exists()
    lock = _Lock(tmp_path)
    assert (tmp_path / ".lock").exists()
    lock.release()
    assert not (tmp_path / ".lock").exists()


def test_evaluate_prints_the_reports_metrics_of_the_pi_baseline(tmp_path, capsys):
    from benchmarks.jobs import run_job

    assert bench_main(["evaluate", "pi", "--scenario", "zhangdong", "--json", str(tmp_path / "m.json")]) == 0
    text = capsys.readouterr().out
    ref = run_job(Job("pi", "zhangdong", 0), tmp_path, trace=False)["metrics"]
    assert f"| cost Σ(−r) | {ref['cost']:.4g} |" in text and r"| ∫\|ΔV15\| (pu s) |" in text
    assert json.loads((tmp_path / "m.json").read_text())["metrics"]["cost"] == pytest.approx(ref["cost"])


def test_evaluate_prints_the_wecc_tasks_own_metrics(capsys):
    """A scenario of another task (the WECC plant's) gets its task's report columns (it had none: KeyError)."""
    assert bench_main(["evaluate", "pi", "--scenario", "two-area-wecc"]) == 0
    text = capsys.readouterr().out
    assert "| peak I_conv (pu, plant base) |" in text and "| cost Σ(−r) |" in text and "I_r" not in text


def test_evaluate_loads_an_adp_checkpoint_and_an_sb3_model_by_their_headers(tmp_path, capsys):
    import gymnasium as gym
    from stable_baselines3 import SAC

    from agents import HDP, GrHDP

    env = gym.make("WindGrid/TwoArea-v0")
    GrHDP(env, seed=1).save(tmp_path / "g.ckpt")
    HDP(env, seed=1).save(tmp_path / "h.ckpt")
    SAC("MlpPolicy", env, seed=0, device="cpu").save(tmp_path / "sac.zip")
    for model, name in (("g.ckpt", "grhdp"), ("h.ckpt", "hdp"), ("sac.zip", "sac")):
        assert bench_main(["evaluate", str(tmp_path / model), "--scenario", "two-area-1", "--frozen"]) == 0
        out = capsys.readouterr().out
        assert out.startswith(f"{name} (") and "| cost Σ(−r) |" in out and "| stable runs | yes |" in out


def test_evaluate_refuses_a_model_for_other_spaces_naming_them(tmp_path, capsys):
    import gymnasium as gym
    from stable_baselines3 import SAC

    SAC("MlpPolicy", gym.make("WindGrid/Zhangdong-v0"), device="cpu").save(tmp_path / "zd.zip")
    assert bench_main(["evaluate", str(tmp_path / "zd.zip"), "--scenario", "two-area-1"]) == 2
    assert "spaces do not match" in capsys.readouterr().err.lower()
    assert bench_main(["evaluate", str(tmp_path / "nothing.zip")]) == 2
    assert "no such file" in capsys.readouterr().err


def _seed_results(costs: dict) -> list[dict]:
    return [{"job": {"scenario": "two-area-1", "agent": a, "seed": k}, "metrics": {"cost": c}}
            for a, by in costs.items() for k, c in by.items()]  # fmt: skip


def test_per_seed_section_pairs_each_agent_with_pi_and_counts_the_seeds_that_beat_it():
    from benchmarks.report import paired_to_pi, per_seed

    costs = per_seed(_seed_results({"pi": {k: 40.0 for k in range(4)},
                                    "grhdp": {0: 36.0, 1: 38.0, 2: 41.0, 3: 37.0}}))  # fmt: skip
    st = paired_to_pi(costs["two-area-1"], "grhdp")
    assert st["better"] == 3 and st["n"] == 4 and st["mean_pct"] == pytest.approx(-5.0)
    assert st["lo_pct"] < -5.0 < st["hi_pct"] and st["hi_pct"] <= 2.5  # the interval stays inside the seeds' range
    md = markdown({"two-area-1": {"pi": _stats(40.0, 0.4), "grhdp": _stats(38.0, 0.4)}}, costs=costs)
    assert "## Per seed: cost against PI" in md and "| grhdp | 36 | 38 | 41 | 37 | -5.0 % [" in md and "| 3/4 |" in md
    assert all(len(row) == len(t[0]) for t in _tables(md) for row in t)


def test_cost_boxplots_draw_one_panel_per_scenario_with_more_than_one_seed(tmp_path):
    from benchmarks.figures import cost_boxplots
    from benchmarks.report import per_seed

    costs = per_seed(_seed_results({"pi": {0: 40.0, 1: 40.0}, "hdp": {0: 39.0, 1: 42.0}}))
    assert cost_boxplots(costs, tmp_path / "box.png") and (tmp_path / "box.png").stat().st_size > 1000
    assert not cost_boxplots(per_seed(_seed_results({"pi": {0: 40.0}})), tmp_path / "none.png")


def test_the_ieee39_and_wecc_reports_show_their_own_tasks_metrics():
    """Each scenario's table has its own task's columns (``env.unwrapped.task.report_columns``): the 39-bus
    system's tie and farm metrics, the WECC plant's converter current; neither is mapped onto the two-area
    columns."""
    summary = {
        "ieee39-wind": {"pi": {"cost": (5.0, 0.1, 2, 2), "p_tie_peak_dev_pu": (0.3, 0.01, 2, 2),
                          "v_farm_min_fault_pu": (0.4, 0.01, 2, 2), "p12_peak_dev_pu": (9.0, 0.0, 2, 2)}},
        "two-area-wecc": {"pi": {"cost": (4.0, 0.1, 2, 2), "i_conv_peak_pu": (1.2, 0.01, 2, 2),
                                 "i_rotor_peak_pu": (9.0, 0.0, 2, 2)}},
    }  # fmt: skip
    for kinds in ({"ieee39-wind": "ieee39_wind", "two-area-wecc": "two_area_wecc"}, None):  # None: the envs' own
        sections = {sec.split(" ", 1)[0]: sec for sec in markdown(summary, kinds=kinds).split("\n## ")[1:]}
        ieee39, wecc = (_tables(sections[scen])[0][0] for scen in ("ieee39-wind", "two-area-wecc"))  # the header rows
        assert "peak \\|ΔP_tie\\| (pu)" in ieee39 and "min V farm (pu)" in ieee39
        assert not any("ΔP12" in h for h in ieee39)  # a two-area metric in the results is not a 39-bus column
        assert "peak I_conv (pu, plant base)" in wecc and not any("I_r" in h for h in wecc)


def test_every_report_column_of_every_task_is_a_metric_its_episodes_produce():
    import numpy as np

    from wind_grid_envs.envs.tasks import TASKS
    from wind_grid_envs.metrics import episode_metrics

    t = np.arange(0.0, 6.0, 0.02)
    wave = 0.05 * np.exp(-0.3 * t) * np.sin(2 * np.pi * 0.6 * t) * (t > 1.1)
    for name, task in TASKS.items():
        signals = {k: 1.0 + wave for k in task.metric_signals}
        ref = {k: 1.0 for k in task.metric_refs}
        out = episode_metrics(name, t, signals, -(wave**2), ref, 1.0, 1.1, True, 0.5)
        missing = [c[0] for c in task.report_columns if c[0] not in out]
        assert not missing, (name, missing)


def test_report_bolds_every_agent_whose_printed_value_ties_for_best():
    summary = {"two-area-1": {"pi": _stats(40.0, 0.40), "hdp": _stats(39.00001, 0.38), "grhdp": _stats(39.0, 0.37)}}
    md = markdown(summary)  # 39.00001 and 39.0 both print as 39: both best
    assert "| hdp | **39 ± 0.1** |" in md and "| grhdp | **39 ± 0.1** |" in md


def test_a_single_seed_gets_no_confidence_interval():
    from benchmarks.report import _claims_section, _per_seed_section

    costs = {"two-area-1": {"pi": {0: 40.0}, "grhdp": {0: 39.0, 1: 38.0, 2: 41.0}, "hdp": {0: 42.0}}}
    per_seed = "\n".join(_per_seed_section(costs))
    assert "| hdp | 42 |  |  | +5.0 % (one seed: no CI) | 0/1 |" in per_seed
    claims = "\n".join(_claims_section(costs))
    assert "| two-area-1 | GrHDP < HDP | -6.3 % | n/a (one seed) | 3 / 1 | not resolved (one seed) |" in claims


def test_cost_boxplot_agent_names_do_not_overlap():
    import matplotlib

    from benchmarks.figures import cost_boxplots_figure
    from benchmarks.jobs import AGENTS

    costs = {s: {a: {k: 40.0 + k + i for k in range(3)} for i, a in enumerate(AGENTS)}
             for s in ("two-area-1", "two-area-2")}  # fmt: skip
    fig = cost_boxplots_figure(costs)
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for ax in fig.axes for t in ax.get_xticklabels() if t.get_text()]
    assert len(boxes) == 2 * (len(AGENTS) - 1)
    overlapping = [(i, j) for i in range(len(boxes)) for j in range(i) if boxes[i].overlaps(boxes[j])]
    assert not overlapping, overlapping
    matplotlib.pyplot.close(fig)


def test_learning_curve_legend_says_one_seed_in_the_singular(tmp_path):
    import matplotlib.pyplot as plt

    from benchmarks import figures

    d = tmp_path / "models" / "ppo_TwoArea-v1_s0"
    d.mkdir(parents=True)
    (d / "evaluation.json").write_text(json.dumps({"train_env": "WindGrid/TwoArea-v1", "algo": "ppo",
                                                   "post_fault_cost_pi": 40.0}))  # fmt: skip
    (d / "learning_curve.csv").write_text("timesteps,post_fault_cost\n0,50\n1000,45\n")
    saved = {}
    real = figures.save_png
    figures.save_png = lambda fig, path: saved.setdefault(
        "labels", [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    )
    try:
        assert figures.learning_curves(tmp_path, tmp_path / "lc.png")
    finally:
        figures.save_png = real
        plt.close("all")
    assert any(lbl.endswith("(1 seed)") for lbl in saved["labels"]), saved


def test_evaluate_on_a_folder_that_is_not_a_model_says_so(tmp_path, capsys):
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "notes.txt").write_text("x")
    assert bench_main(["evaluate", str(tmp_path / "runs")]) == 2
    err = capsys.readouterr().err
    assert "is a folder but not an RLlib checkpoint" in err and "notes.txt" in err and "no such file" not in err
