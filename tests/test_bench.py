"""The benchmark CLI: end-to-end quick comparison, resume after a kill, Ray, the folder lock and the report."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

import pytest

from benchmarks.cli import build_jobs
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


def test_compare_quick_writes_report_one_result_per_job_and_the_figures(tmp_path):
    out = tmp_path / "bench"
    assert bench_main(["compare", "--quick", "--out", str(out)]) == 0
    jobs = build_jobs(["pi", "hdp", "grhdp", "ppo"], ["two-area-1", "two-area-2", "zhangdong", "random-test"],
                      1, 1, 1024, 2)  # fmt: skip
    files = sorted((out / "results").glob("*.json"))
    assert sorted(f.stem for f in files) == sorted(j.key for j in jobs)
    for f in files:
        _finite_metrics(json.loads(f.read_text()))
    report = (out / "report.md").read_text()
    for scen in ("two-area-1", "two-area-2", "zhangdong", "random-test"):
        assert f"## {scen}" in report
    assert "The paper's ordering" in report
    figs = {p.name for p in (out / "figures").glob("*.png")}
    assert figs == {"fig10_scenario1.png", "fig11_scenario2.png", "fig14_grhdp_weights.png",
                    "fig15_control_signal.png", "fig16_bus15_voltage.png", "fig17_bus15_current.png"}  # fmt: skip
    assert all((out / "figures" / f).stat().st_size > 10_000 for f in figs)
    summary = json.loads((out / "summary.json").read_text())
    assert math.isfinite(summary["two-area-1"]["grhdp"]["cost"][0])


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
