"""``gebt batch CONFIG``: a sweep of runs on a local process pool or on Dask."""

import pathlib
import sys

import yaml

from gebt.cli.commands import add_checkpoint_argument, add_set_argument

NAME = "batch"
HELP = "run a batch: the config's sweep (cartesian product) x seeds, locally or on Dask; reruns skip finished runs"


def add_arguments(parser):
    parser.add_argument("config", metavar="CONFIG", help="YAML config file with an optional sweep: block")
    parser.add_argument("--runs", type=int, default=None, metavar="N",
                        help="seeds per sweep point (default 1; a sweep group's own runs: wins)")
    parser.add_argument("--workers", type=int, default=None, metavar="W", help="worker processes (default: CPU cores)")
    parser.add_argument("--dask", metavar="local|ADDRESS", help="run on Dask: a local cluster of W workers, or a scheduler")
    parser.add_argument("--threads", type=int, metavar="K", help="Taichi threads per worker (default: cores / workers)")
    parser.add_argument("-o", "--out", metavar="DIR", help="batch folder (default: results/<config name>)")
    parser.add_argument("--rerun-changed", action="store_true",
                        help="run again the finished runs whose config changed (otherwise a resume with a "
                             "changed config stops before running anything)")
    parser.add_argument("--retries", type=int, default=1, metavar="R",
                        help="start a run whose process crashed (or, on Dask, ran past --job-timeout) up to R "
                             "more times (default 1)")
    parser.add_argument("--job-timeout", type=float, metavar="S",
                        help="on Dask: a run's process is killed after S seconds and retried (default: no limit)")
    parser.add_argument("--list", action="store_true", help="print the batch's jobs, one a line with its index, and exit")
    parser.add_argument("--job-index", type=int, metavar="I",
                        help="run exactly job I (see --list) into the batch folder: one task of a SLURM array "
                             "or any scheduler; many may run in one shared folder at once")
    add_checkpoint_argument(parser)
    add_set_argument(parser)


def run(args):
    from gebt.cli.commands.evolve import note_preset_shadows
    from gebt.config import load_config
    from gebt.errors import GebtError
    from gebt.experiments.batch import run_batch

    cfg = load_config(args.config, args.set)  # validates the file, the overrides and the sweep
    note_preset_shadows(args.config, args.set)
    raw = yaml.safe_load(pathlib.Path(args.config).read_text()) or {}
    raw.pop("sweep", None)
    import os

    runs = args.runs if args.runs is not None else 1
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if runs < 1 or workers < 1:
        raise GebtError("--runs and --workers must be at least 1")
    if args.retries < 0 or (args.job_timeout is not None and not args.job_timeout > 0):
        raise GebtError("--retries must be at least 0 and --job-timeout above 0")
    out = pathlib.Path(args.out or f"results/{pathlib.Path(args.config).stem}")
    if args.list:
        from gebt.experiments.batch import batch_jobs

        jobs, _ = batch_jobs(raw, cfg.sweep, runs, out, args.threads, args.set, workers)
        for i, job in enumerate(jobs):
            print(f"{i}\t{job.point}\tseed-{job.seed}\t{job.out}")
        return 0
    if args.job_index is not None:
        from gebt.experiments.batch import run_job_index

        results = run_job_index(raw, cfg.sweep, runs, out, args.job_index, threads=args.threads,
                                overrides=args.set, rerun_changed=args.rerun_changed,
                                checkpoint_minutes=args.checkpoint_minutes)
        failed = [r for r in results if r.get("ok") is False]
        state = "failed" if failed else ("done now" if results else "finished before")
        print(f"job {args.job_index}: {state}")
        return 1 if failed else 0
    results = run_batch(raw, cfg.sweep, runs, out, workers=workers, dask=args.dask, threads=args.threads,
                        overrides=args.set, rerun_changed=args.rerun_changed,
                        retries=args.retries, job_timeout=args.job_timeout,
                        checkpoint_minutes=args.checkpoint_minutes)
    done = sum(1 for r in results if not r.get("skipped") and r.get("ok", True))
    failed = [r for r in results if r.get("ok") is False]
    print(f"batch folder: {out}: {done} run(s) done now, the others were finished before")
    if failed:
        print(f"{len(failed)} run(s) failed; run the same command again to retry them", file=sys.stderr)
        return 1
    print(f"next: gebt plot {out}")
    return 0
