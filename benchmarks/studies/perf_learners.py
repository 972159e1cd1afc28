"""Research throughput: what a seed study of Model-HDP costs, batched against one seed and against serial seeds.

The comparison's own command, timed side by side in one run, interleaved over rounds (best of each kept):

* ``wind-grid-bench compare --agents model-hdp --scenarios SCENARIO --seeds 1`` (one seed);
* the same with ``--seeds N``: the seeds run as one batch (the native vector env, N learners in one compiled
  call);
* the same with ``--seeds N --no-batch``: every seed alone, one after the other (``--workers 1`` throughout, so
  the ratios compare work, not cores).

Each command runs in a fresh process into a fresh folder, with its report and figures, as a user runs it; the
kernels are compiled and cached by a warm-up run first. The target: N = 10 seeds batched cost at most 3x one
seed. ``--seeds 2 --rounds 1 --no-serial`` is a smoke run.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def timed_compare(scenario: str, seeds: int, out: Path, batch: bool = True) -> float:
    """Wall time of one ``wind-grid-bench compare`` run of Model-HDP, in a fresh process."""
    cmd = [sys.executable, "-m", "benchmarks", "compare", "--agents", "model-hdp", "--scenarios", scenario,
           "--seeds", str(seeds), "--workers", "1", "--out", str(out)] + ([] if batch else ["--no-batch"])  # fmt: skip
    env = dict(os.environ, OMP_NUM_THREADS="1")
    root = Path(__file__).resolve().parents[2]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    return wall


def main(argv=None) -> list[tuple]:
    """Print the times; return (measure, value, ratio, target) rows for ``wind-grid-bench perf``."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="zhangdong", help="a batchable scenario (default zhangdong)")
    ap.add_argument("--seeds", type=int, default=10, help="seeds of the study (default 10)")
    ap.add_argument("--rounds", type=int, default=2, help="interleaved rounds; the best of each is kept (default 2)")
    ap.add_argument("--serial", action=argparse.BooleanOptionalAction, default=True,
                    help="also time the N seeds one after the other, --no-batch (default on)")  # fmt: skip
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.rounds < 1:
        ap.error("--seeds and --rounds must be positive")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        timed_compare(args.scenario, 1, out / "warm")  # compile or load every kernel once
        one, batched, serial = [], [], []
        for r in range(args.rounds):
            one.append(timed_compare(args.scenario, 1, out / f"one{r}"))
            batched.append(timed_compare(args.scenario, args.seeds, out / f"batch{r}"))
            if args.serial:
                serial.append(timed_compare(args.scenario, args.seeds, out / f"serial{r}", batch=False))
    t1, tb = min(one), min(batched)
    print(f"wind-grid-bench compare --agents model-hdp --scenarios {args.scenario} --workers 1 (41 trials per seed), "
          f"best of {args.rounds} interleaved rounds:")  # fmt: skip
    print(f"  --seeds 1                 {t1:7.2f} s")
    print(f"  --seeds {args.seeds:<3d} (batched)     {tb:7.2f} s   {tb / t1:5.2f}x one seed (target <= 3x)")
    rows = [(f"Model-HDP {args.seeds}-seed compare, batched vs 1 seed", f"{tb:.2f} s", f"{tb / t1:.2f}x", "<= 3x")]
    if serial:
        ts = min(serial)
        print(f"  --seeds {args.seeds:<3d} --no-batch    {ts:7.2f} s   {ts / t1:5.2f}x one seed; batching "
              f"{ts / tb:.2f}x faster")  # fmt: skip
        rows.append((f"Model-HDP {args.seeds}-seed compare, serial vs 1 seed", f"{ts:.2f} s", f"{ts / t1:.2f}x", ""))
    return rows


if __name__ == "__main__":
    main()
