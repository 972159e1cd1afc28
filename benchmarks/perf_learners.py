"""Research throughput: what a seed study of Model-HDP costs, batched against one seed and against serial seeds.

The same study the comparison runs (``wind-grid-bench compare --agents model-hdp --scenarios SCENARIO --seeds
N``: each seed's full protocol, 41 trials, the last recorded), timed side by side in one process, interleaved:

* one seed alone (``run_job``);
* N seeds batched (``run_batch``: the native vector env, N learners in one compiled call);
* N seeds one after the other (``run_job`` each), the cost without batching.

The target (a 10-seed study costs at most 3x one seed) is on the batched / one-seed ratio. The first round
compiles nothing: the kernels are warmed up before timing. ``--seeds 2 --rounds 1`` is a smoke run.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.jobs import Job, run_batch, run_job  # noqa: E402


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main(argv=None) -> list[tuple]:
    """Print the times; return (measure, value, ratio, target) rows for ``wind-grid-bench perf``."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="zhangdong", help="a batchable scenario (default zhangdong)")
    ap.add_argument("--seeds", type=int, default=10, help="seeds of the study (default 10)")
    ap.add_argument("--rounds", type=int, default=2, help="interleaved rounds; the best of each is kept (default 2)")
    ap.add_argument("--serial", action=argparse.BooleanOptionalAction, default=True,
                    help="also time the N seeds one after the other (default on)")  # fmt: skip
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.rounds < 1:
        ap.error("--seeds and --rounds must be positive")
    jobs = [Job("model-hdp", args.scenario, s) for s in range(args.seeds)]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        run_batch(jobs[:1], out / "warm", trace=False)  # compile and load every kernel once
        one, batched, serial = [], [], []
        for r in range(args.rounds):
            one.append(timed(lambda d=out / f"one{r}": run_job(jobs[0], d, trace=False)))
            batched.append(timed(lambda d=out / f"batch{r}": run_batch(jobs, d, trace=False)))
            if args.serial:
                serial.append(timed(lambda d=out / f"serial{r}": [run_job(j, d, trace=False) for j in jobs]))
    t1, tb = min(one), min(batched)
    print(f"Model-HDP on {args.scenario}, 41 trials per seed, best of {args.rounds} interleaved rounds:")
    print(f"  1 seed alone           {t1:7.2f} s")
    print(f"  {args.seeds} seeds batched       {tb:7.2f} s   {tb / t1:5.2f}x one seed (target <= 3x)")
    rows = [(f"Model-HDP {args.seeds}-seed study, batched vs 1 seed", f"{tb:.2f} s", f"{tb / t1:.2f}x", "<= 3x")]
    if serial:
        ts = min(serial)
        print(f"  {args.seeds} seeds serial        {ts:7.2f} s   {ts / t1:5.2f}x one seed; batching "
              f"{ts / tb:.2f}x faster")  # fmt: skip
        rows.append((f"Model-HDP {args.seeds}-seed study, serial vs 1 seed", f"{ts:.2f} s", f"{ts / t1:.2f}x", ""))
    return rows


if __name__ == "__main__":
    main()
