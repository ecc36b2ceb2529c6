"""Stress for the rare segmentation fault inside Taichi's runtime (issue 16, item 3).

    python tests/stress_crash.py [--runs 300] [--workers 2] [--out /tmp/gebt-stress]

Runs ``--runs`` consecutive batch runs (small evolutions of the three tasks with both
presets, round robin, each a fresh spawned process as in ``gebt batch``, two at a time by
default) and counts how each ended: exit 0, a signal (the crash: the run's Python stacks
are kept by faulthandler in ``seed-N.crash-K.log`` beside it), or another failure. It prints
the counts, the crash rate with a 95 % interval, and the time. Runs are not retried here
(``retries=0``), so every crash is counted.
"""

import argparse
import collections
import pathlib
import sys
import time

TASKS = ("foraging", "transport", "maintenance")
PRESETS = ("paper", "geese2019")


def jobs(n, out):
    from gebt.experiments.batch import Job, fault_log  # noqa: F401  (fault_log: where stacks go)

    base = {"record_every": 50, "arenas": 2, "evolution": {"steps": 300}, "test": {"steps": 200, "runs": 2}}
    for i in range(n):
        task, preset = TASKS[i % 3], PRESETS[(i // 3) % 2]
        yield Job({**base, "task": task, "preset": preset}, (), i, str(pathlib.Path(out) / f"{task}-{preset}" / f"seed-{i}"),
                  f"{task}-{preset}", 1, cache_root=str(pathlib.Path(out) / ".ticache"))


def main(argv=None):
    from scipy.stats import binomtest

    from gebt.experiments.batch import run_local

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="/tmp/gebt-stress")
    args = ap.parse_args(argv)
    t0 = time.time()
    results = run_local(list(jobs(args.runs, args.out)), args.workers, retries=0)
    outcomes = collections.Counter("ok" if r["ok"] else f"signal {-r['exitcode']}" if r["exitcode"] < 0
                                   else f"exit {r['exitcode']}" for r in results)
    crashes = sum(v for k, v in outcomes.items() if k.startswith("signal"))
    ci = binomtest(crashes, len(results)).proportion_ci()
    print(f"{len(results)} runs in {time.time() - t0:.0f} s: {dict(outcomes)}; crash rate {crashes}/{len(results)} "
          f"(95 % interval {100 * ci.low:.2f}-{100 * ci.high:.2f} %)")
    return 1 if crashes else 0


if __name__ == "__main__":
    sys.exit(main())
