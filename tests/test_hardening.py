"""Nothing finished is lost: checkpoint saves killed midway, benchmark workers killed mid-job, a full disk."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from benchmarks import jobs as jobs_mod
from benchmarks.jobs import Job
from benchmarks.runner import run_jobs

ENV = {**os.environ, "OMP_NUM_THREADS": "1"}

KILLED_SAVE = r"""
import os, signal, sys
import gymnasium as gym
import wind_grid_envs
from agents import GrHDP

path = sys.argv[1]
agent = GrHDP.load(path)
agent.w["wa1"][:] = 123.0  # what a later save would hold
os.fsync = lambda fd: os.kill(os.getpid(), signal.SIGKILL)  # die after writing, before the rename
agent.save(path)
"""


def test_a_save_killed_midway_leaves_the_previous_checkpoint_intact(tmp_path):
    import gymnasium as gym

    from agents import GrHDP

    env = gym.make("WindGrid/TwoArea-v0")
    agent = GrHDP(env, seed=4)
    path = tmp_path / "agent.ckpt"
    agent.save(path)
    before = path.read_bytes()
    proc = subprocess.run([sys.executable, "-c", KILLED_SAVE, str(path)], env=ENV, capture_output=True, timeout=300)
    assert proc.returncode == -signal.SIGKILL, proc.stderr[-2000:]
    assert path.read_bytes() == before
    back = GrHDP.load(path)
    assert np.array_equal(back.w["wa1"], agent.w["wa1"])
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != "agent.ckpt"]
    assert all(n.startswith(".agent.ckpt.tmp") for n in leftovers)  # only a hidden temporary, never the target


def _processes():
    """(pid, parent pid, command line) of every process readable in /proc."""
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except (OSError, IndexError, ValueError):
            continue
        yield int(d.name), ppid, cmd


def _children(pid: int) -> list[tuple[int, str]]:
    return [(p, cmd) for p, ppid, cmd in _processes() if ppid == pid]


@pytest.mark.slow
def test_a_worker_killed_mid_job_is_replaced_and_the_run_completes_with_nothing_lost(tmp_path):
    out = tmp_path / "bench"
    args = [sys.executable, "-m", "benchmarks", "compare", "--agents", "pi,grhdp", "--scenarios",
            "two-area-1,zhangdong", "--seeds", "3", "--workers", "2", "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen(args, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while len(list((out / "results").glob("*.json"))) < 1:
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    before = {p.name: p.read_bytes() for p in (out / "results").glob("*.json")}
    workers = [pid for pid, cmd in _children(proc.pid) if "spawn_main" in cmd]
    assert workers, _children(proc.pid)
    os.kill(workers[0], signal.SIGKILL)
    stdout, stderr = proc.communicate(timeout=600)
    assert proc.returncode == 0, stderr[-3000:]
    results = sorted((out / "results").glob("*.json"))
    assert len(results) == 12
    assert len({json.loads(p.read_text())["key"] for p in results}) == 12
    for name, data in before.items():
        assert (out / "results" / name).read_bytes() == data
    if "a worker died" not in stderr:  # the kill may land between jobs, after the last submission
        pytest.fail("the killed worker went unnoticed: " + stderr[-1500:])


def test_a_full_disk_fails_loudly_keeps_finished_results_and_the_resume_completes(tmp_path, monkeypatch):
    todo = [Job("pi", "two-area-1", s) for s in range(3)] + [Job("pi", "zhangdong", 0)]
    calls = {"n": 0}
    real = os.fsync

    def fsync_until_full(fd):
        calls["n"] += 1
        if calls["n"] >= 4:  # job 1: trace + result; job 2: trace fits, its result does not
            raise OSError(errno.ENOSPC, "No space left on device")
        real(fd)

    monkeypatch.setattr(jobs_mod.os, "fsync", fsync_until_full)
    with pytest.raises(OSError, match="No space left"):
        run_jobs(todo, tmp_path, workers=1)
    monkeypatch.setattr(jobs_mod.os, "fsync", real)
    names = sorted(p.name for p in (tmp_path / "results").iterdir())
    assert names == [f"{todo[0].key}.json"], names  # finished, complete; no temporary left behind
    first = (tmp_path / "results" / names[0]).read_bytes()
    json.loads(first)
    stats = run_jobs(todo, tmp_path, workers=1)
    assert stats["ran"] == 3 and stats["skipped"] == 1
    assert (tmp_path / "results" / names[0]).read_bytes() == first
    assert len(list((tmp_path / "results").glob("*.json"))) == 4
    assert not [p for p in (tmp_path / "results").iterdir() if p.name.startswith(".")]


def test_a_short_soak_keeps_memory_flat_and_every_step_finite():
    """A scaled-down ``benchmarks/studies/soak.py`` (the full 1,000,000-step soak is a benchmark): resident memory after
    warm-up grows by less than 20 MB over 20,000 vector-env steps and over 300 reset episodes."""
    from benchmarks.studies.soak import reset_soak, summary, vector_soak

    v = vector_soak(20_000, 64)  # raises on a non-finite observation or reward
    e = reset_soak(300)
    for res, key in ((v, "per_step_s"), (e, "per_episode_s")):
        growth, creep = summary(res, key)
        assert growth < 20.0, res["rss_mb"]
        assert np.isfinite(creep) and creep > 0


@pytest.mark.slow
def test_a_lost_ray_worker_is_retried_and_the_run_completes(tmp_path):
    import threading

    import ray

    todo = [Job("grhdp", "two-area-1", s) for s in range(3)]
    box = {}

    def run():
        try:
            box["stats"] = run_jobs(todo, tmp_path, ray_address="local")
        except BaseException as exc:  # reported below
            box["error"] = exc

    th = threading.Thread(target=run)
    th.start()
    killed = None
    deadline = time.monotonic() + 240
    try:
        while killed is None and th.is_alive() and time.monotonic() < deadline:
            for pid, _, cmd in _processes():
                if cmd.startswith("ray::_evaluate"):
                    os.kill(pid, signal.SIGKILL)
                    killed = pid
                    break
            time.sleep(0.02)
        th.join(timeout=600)
    finally:
        ray.shutdown()
    assert killed is not None, "no Ray worker was seen running a job"
    assert "error" not in box, box.get("error")
    assert box["stats"]["ran"] == 3
    assert sorted(p.stem for p in (tmp_path / "results").glob("*.json")) == sorted(j.key for j in todo)
