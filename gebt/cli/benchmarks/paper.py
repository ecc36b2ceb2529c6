"""``gebt bench paper``: how long the whole paper takes, and whether its results stayed the same.

Runs what a user runs, as a user runs it: ``gebt batch CONFIG -o DIR`` and then ``gebt plot
DIR``, each as a fresh ``python -m gebt`` process, ``--repeats`` times, each time into a new
empty folder ``OUT/repeat-K`` (so every repetition compiles its kernels from cold: a batch
keeps its Taichi caches in its own folder). The figure is the median of the repetitions'
wall times, batch plus plot.

With ``--reference REF`` (a batch folder of the same config made by another revision), each
repetition's ``test_scores.csv`` and ``history.csv`` are compared with REF's, run by run and
byte for byte (``gebt diff``); a difference is listed and makes the command exit 1. A run is
a pure function of its config and seed, so a change that only makes the batch faster leaves
every file identical.
"""

import pathlib
import shutil
import statistics
import subprocess
import sys
import time

HELP = "the paper batch and its plots from an empty folder, timed (median of repeats), compared byte for byte with a reference"


def add_arguments(parser):
    parser.add_argument("--config", default="configs/paper.yaml", help="batch config (default configs/paper.yaml)")
    parser.add_argument("-o", "--out", default="results/bench-paper",
                        help="folder for the repetitions' batch folders (default results/bench-paper)")
    parser.add_argument("--repeats", type=int, default=3, help="repetitions (default 3)")
    parser.add_argument("--workers", type=int, default=0, help="batch workers (default: CPU cores)")
    parser.add_argument("--reference", metavar="REF", help="a batch folder to compare every repetition with")
    parser.add_argument("--keep", action="store_true", help="keep every repetition's folder (default: the last only)")


def _timed(cmd, log):
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        rc = subprocess.call(cmd, stdout=fh, stderr=subprocess.STDOUT)
    return rc, time.perf_counter() - t0


def run(args):
    import os

    from gebt.analysis.diff import diff_folders
    from gebt.cli.commands import print_json
    from gebt.errors import GebtError

    if args.repeats < 1:
        raise GebtError("--repeats must be at least 1")
    if args.reference and not pathlib.Path(args.reference).is_dir():
        raise GebtError(f"--reference {args.reference}: no such folder")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    workers = args.workers or os.cpu_count() or 1
    gebt = [sys.executable, "-m", "gebt"]
    rows = []
    for k in range(1, args.repeats + 1):
        folder = out / f"repeat-{k}"
        if folder.exists():
            shutil.rmtree(folder)  # from an empty folder, every time
        print(f"gebt bench paper: repetition {k} of {args.repeats} into {folder}", file=sys.stderr, flush=True)
        rc, batch_s = _timed(gebt + ["batch", args.config, "-o", str(folder), "--workers", str(workers)],
                             out / f"repeat-{k}.batch.log")
        if rc:
            raise GebtError(f"gebt batch failed (exit code {rc}); see {out / f'repeat-{k}.batch.log'}")
        rc, plot_s = _timed(gebt + ["plot", str(folder)], out / f"repeat-{k}.plot.log")
        if rc:
            raise GebtError(f"gebt plot failed (exit code {rc}); see {out / f'repeat-{k}.plot.log'}")
        row = {"repeat": k, "batch_s": batch_s, "plot_s": plot_s, "total_s": batch_s + plot_s}
        if args.reference:
            same, problems = diff_folders(args.reference, folder)
            row.update(identical_files=same, differences=problems)
        rows.append(row)
        if k > 1 and not args.keep:
            shutil.rmtree(out / f"repeat-{k - 1}", ignore_errors=True)
    median = statistics.median(r["total_s"] for r in rows)
    bad = [p for r in rows for p in r.get("differences", [])]
    result = {"config": args.config, "workers": workers, "repeats": rows, "median_total_s": median}
    if args.json:
        print_json(result)
    else:
        print(f"{args.config}: gebt batch + gebt plot from an empty folder, {workers} workers")
        print(f"{'repeat':>6}  {'batch s':>8}  {'plot s':>7}  {'total s':>8}" + ("  identical files" if args.reference else ""))
        for r in rows:
            same = f"  {r['identical_files']}, {len(r['differences'])} differ" if args.reference else ""
            print(f"{r['repeat']:>6}  {r['batch_s']:>8.1f}  {r['plot_s']:>7.1f}  {r['total_s']:>8.1f}{same}")
        print(f"median total: {median:.1f} s ({median / 60:.1f} min)")
        for p in sorted(set(bad)):
            print(f"  differs from {args.reference}: {p}")
    return 1 if bad else 0
