"""Run the comparison's jobs: a local process pool (default) or Ray core, resumable, one writer per folder.

* Every finished job is one result file, written atomically (:func:`benchmarks.jobs.write_atomic`); a re-run
  skips the jobs whose result file exists and reads, so an interrupt loses only the jobs in flight.
* SB3 and RLlib training jobs run first (one per agent, train env, seed and budget; their models are reused by a
  re-run). On Ray, the SB3 trainings are Ray tasks; the RLlib trainings run one after another in this (the driver)
  process, whose Ray connection RLlib shares: its env runners are actors on the cluster and its learner is here,
  and no training task holds a CPU while it waits for its own env-runner actors.
* An output folder is locked (``.lock``, ``flock``) for the whole run: a second concurrent run on it refuses
  with :class:`FolderLockedError` instead of interleaving writes. The lock file is removed when the run ends.
"""

from __future__ import annotations

import fcntl
import json
import multiprocessing as mp
import os
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict
from pathlib import Path

from wind_grid_envs.optional import require

from .jobs import RESULT_VERSION, RLLIB_AGENTS, TRAINED_AGENTS, Job, batchable, run_batch, run_job, train_sb3_job


class FolderLockedError(RuntimeError):
    """Another ``compare`` run holds the output folder."""


def done_result(out: Path, job: Job) -> dict | None:
    """The stored result of ``job`` if it is complete, of this version and of this very job (its settings too:
    a ``--quick`` run's result, with fewer test scenarios and a smaller training budget, shares the key), else
    None."""
    p = out / "results" / f"{job.key}.json"
    try:
        res = json.loads(p.read_text())
    except (OSError, ValueError):
        return None
    ok = res.get("version") == RESULT_VERSION and res.get("key") == job.key and res.get("job") == asdict(job)
    return res if ok else None


class _Lock:
    """``flock`` on ``<out>/.lock`` for the run; the file is removed when the run ends.

    A run that finds the file locked refuses. The holder deletes the file *before* unlocking, so a run that
    opened it just before may then lock a file that is no longer ``<out>/.lock``; it sees that (the inode
    differs) and tries again on the new file.
    """

    def __init__(self, out: Path):
        out.mkdir(parents=True, exist_ok=True)
        self.path = out / ".lock"
        while True:
            fh = open(self.path, "a+")  # noqa: SIM115
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                fh.close()
                raise FolderLockedError(f"{out} is in use by another compare run (lock {self.path})") from None
            try:
                same = os.stat(self.path).st_ino == os.fstat(fh.fileno()).st_ino
            except FileNotFoundError:
                same = False
            if same:
                self.fh = fh
                return
            fh.close()  # the previous holder removed it between our open and our lock

    def release(self):
        self.path.unlink(missing_ok=True)
        fcntl.flock(self.fh, fcntl.LOCK_UN)
        self.fh.close()


def _progress(total: int, desc: str):
    try:
        from tqdm import tqdm

        return tqdm(total=total, desc=desc, file=sys.stderr)
    except ImportError:
        return _Lines(total, desc)


class _Lines:
    def __init__(self, total, desc):
        self.n, self.total, self.desc = 0, total, desc

    def update(self, k=1):
        self.n += k
        print(f"{self.desc}: {self.n}/{self.total}", file=sys.stderr, flush=True)

    def close(self):
        pass


def _train(job: Job, out: str) -> str:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    train_sb3_job(job, Path(out))
    return job.train_key


def _evaluate(job, out: str) -> str:
    """Run one job, or one batch of jobs (a tuple: :func:`benchmarks.jobs.run_batch`)."""
    if isinstance(job, tuple):
        run_batch(list(job), Path(out))
        return ",".join(j.key for j in job)
    run_job(job, Path(out))
    return job.key


def group_batches(jobs: list[Job]) -> list:
    """The jobs as work items: the batchable ones (:func:`benchmarks.jobs.batchable`) of one agent, scenario and
    protocol grouped into one tuple (one batched run over their seeds), the others alone."""
    items, groups = [], {}
    for j in jobs:
        if batchable(j):
            key = (j.agent, j.scenario, j.protocol, j.n_test)
            if key not in groups:
                groups[key] = []
                items.append(key)
            groups[key].append(j)
        else:
            items.append(j)
    return [tuple(groups[it]) if isinstance(it, tuple) and it in groups else it for it in items]


def _run_pool(fn, items, out: Path, workers: int, desc: str, retries: int = 2, is_done=None) -> None:
    """Run ``fn(item, out)`` for every item; a worker process that dies (killed, out of memory) breaks the pool:
    its unfinished items (``is_done(item)`` false) are resubmitted to a fresh pool, up to ``retries`` times."""
    if not items:
        return
    bar = _progress(len(items), desc)
    try:
        if workers <= 1:
            for it in items:
                fn(it, str(out))
                bar.update(1)
            return
        ctx = mp.get_context("spawn")  # no fork of a parent holding threads (numba, torch)
        # one core per worker: threaded kernels in several busy processes stall on each other
        # (workers are spawned lazily, so the variables stay set while the pool lives)
        saved = {k: os.environ.get(k) for k in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS")}
        os.environ.update(NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
        left = list(items)
        try:
            for _attempt in range(retries + 1):
                left = _pool_pass(fn, left, out, workers, ctx, bar)
                if is_done is not None:
                    finished = [it for it in left if is_done(it)]  # wrote its result, then the pool broke
                    bar.update(len(finished))
                    left = [it for it in left if not is_done(it)]
                if not left:
                    return
                print(f"{desc}: a worker died; resubmitting {len(left)} unfinished job(s)", file=sys.stderr)
            raise RuntimeError(f"{desc}: workers kept dying; {len(left)} job(s) not finished (re-run to resume)")
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
    finally:
        bar.close()


def _pool_pass(fn, items, out: Path, workers: int, ctx, bar) -> list:
    """One pool over ``items``; returns the items lost to a broken pool (an error inside a job re-raises)."""
    lost = []
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = {pool.submit(fn, it, str(out)): it for it in items}
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in finished:
                try:
                    f.result()
                except BrokenProcessPool:
                    lost.append(futures[f])
                    continue
                bar.update(1)
    return lost


def _init_ray(address: str):
    """This process's connection to Ray (one per process): ``local`` starts an instance, else join ``address``.

    ``local`` is passed on as Ray's ``address="local"``: a new instance even where ``RAY_ADDRESS`` is set or another
    cluster on this machine left ``/tmp/ray/ray_current_cluster`` (with no address Ray joins that one, and refuses
    ``num_cpus`` for it)."""
    ray = require("ray", "--ray-address")
    if not ray.is_initialized():
        if address == "local":
            ray.init(address="local", num_cpus=os.cpu_count(), include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    return ray


def _train_in_driver(items, out: Path, address: str, desc: str) -> None:
    """RLlib trainings in this process, on the Ray cluster of ``address`` (joined once, shared with the tasks)."""
    if not items:
        return
    _init_ray(address)
    bar = _progress(len(items), desc)
    try:
        for job in items:
            train_sb3_job(job, out, ray_address=address)
            bar.update(1)
    finally:
        bar.close()


def _run_ray(fn, items, out: Path, address: str, desc: str) -> None:
    if not items:
        return
    ray = _init_ray(address)
    remote = ray.remote(num_cpus=1)(fn)
    bar = _progress(len(items), desc)
    try:
        pending = [remote.remote(it, str(out)) for it in items]
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            ray.get(finished)
            bar.update(len(finished))
    finally:
        bar.close()


def run_jobs(jobs: list[Job], out: Path, workers: int | None = None, ray_address: str | None = None,
             batch: bool = True) -> dict:  # fmt: skip
    """Run every job not finished in ``out``; returns {"ran": n, "skipped": n, "trained": n}.

    :param batch: run the batchable jobs' seeds together (:func:`group_batches`); False: every job alone."""
    out = Path(out)
    lock = _Lock(out)
    try:
        todo = [j for j in jobs if done_result(out, j) is None]
        trains = {}
        for j in todo:
            if j.agent in TRAINED_AGENTS:
                trains.setdefault(j.train_key, j)
        workers = workers or max(1, os.cpu_count() or 1)
        train_items = list(trains.values())
        if ray_address:
            _run_ray(_train, [j for j in train_items if j.agent not in RLLIB_AGENTS], out, ray_address, "train")
            _train_in_driver([j for j in train_items if j.agent in RLLIB_AGENTS], out, ray_address, "train rllib")
            _run_ray(_evaluate, group_batches(todo) if batch else todo, out, ray_address, "compare")
        else:
            _run_pool(_train, train_items, out, workers, "train")
            items = group_batches(todo) if batch else todo
            _run_pool(_evaluate, items, out, workers, "compare", is_done=lambda it: _done(out, it))
        return {"ran": len(todo), "skipped": len(jobs) - len(todo), "trained": len(train_items)}
    finally:
        lock.release()


def _done(out: Path, item) -> bool:
    return all(done_result(out, j) is not None for j in (item if isinstance(item, tuple) else (item,)))


__all__ = ["FolderLockedError", "done_result", "group_batches", "run_jobs"]
