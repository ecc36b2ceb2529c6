"""Batches of runs: sweep expansion, jobs, and their executors (a local pool or Dask).

A batch config is an ordinary config plus a ``sweep:`` block mapping dotted keys to lists of
values; the batch is the full cartesian product of the lists, ``runs`` seeds per point (the
same seeds at every point, so points compare on the same worlds). Each job is one run folder
``runs/<point>/seed-<seed>``; a folder with a ``DONE`` marker is never run again, so a batch
killed midway loses at most the runs in flight and rerunning it finishes the rest. A job's
result depends only on its config and seed, never on the executor, the worker or the
thread count.

Executors: a pool of spawned local processes (default), or Dask.distributed (``dask="local"``
starts a LocalCluster of ``workers`` processes; any other value is a scheduler address).
Each worker initialises Taichi itself with its own thread count.
"""

import contextlib
import dataclasses
import itertools
import json
import os
import pathlib
import re
import shutil
import sys
import time

from gebt.errors import GebtError
from gebt.runfolder import DONE, is_done, write_json


@dataclasses.dataclass(frozen=True)
class Job:
    """One run of a batch: the base config (resolved mapping), the point's overrides, a seed."""

    config: dict
    overrides: tuple
    seed: int
    out: str
    point: str
    threads: int = 1
    cache_root: str = ""  # Taichi kernel caches, one per worker (see execute)
    cache_shared: bool = False  # every worker uses cache_root itself ($GEBT_KERNEL_CACHE)
    cost: float = 0.0  # estimated work (see job_cost): the longest jobs start first
    checkpoint_minutes: float | None = None  # how often the run saves its evolution (None: run_protocol's default)


def job_cost(cfg):
    """Agent-steps of the evolution plus a tenth of the test's (a test step is several times
    cheaper than an evolution step): an estimate to order jobs by, longest first, so that a
    batch does not end with one long run on one worker while the others sit idle."""
    tiles = cfg.world.tiles[0] * cfg.world.tiles[1]
    evolve = cfg.arenas * tiles * cfg.evolution_agents() * cfg.evolution.steps
    test = cfg.arenas * cfg.test.runs * tiles * cfg.agents_in_test() * cfg.test.steps * 2  # evolved and hand-coded
    return float(evolve + test / 10)


def schedule(jobs):
    """Longest (estimated) first; equal costs keep the sweep's order (the sort is stable)."""
    return sorted(jobs, key=lambda j: -j.cost)


def point_name(assignment):
    """A folder name for one sweep point, e.g. ``ge.genome_selection=random__fitness.beta=0.9``."""
    if not assignment:
        return "base"
    parts = [str(v) if isinstance(v, _Label) else f"{k}={_short(v)}" for k, v in assignment]
    return re.sub(r"[^A-Za-z0-9_.=,+-]", "-", "__".join(parts))[:200]


class _Label(str):
    """A labelled sweep value: named by its label alone."""


def _labelled(values):
    """A vary key's options as (label or None, value) pairs."""
    return list(values.items()) if isinstance(values, dict) else [(None, v) for v in values]


def _column(v):
    """A swept value as a table cell: scalars as they are, anything else as JSON."""
    return v if isinstance(v, (str, int, float, bool)) or v is None else json.dumps(v, sort_keys=True)


def _short(v):
    if isinstance(v, dict):
        return ",".join(f"{k}-{_short(x)}" for k, x in v.items())
    if isinstance(v, (list, tuple)):
        return "x".join(_short(x) for x in v)
    return str(v)


def expand(config, sweep, runs, out, threads=1, overrides=()):
    """The jobs of a batch and its groups: per group, the cartesian product of its ``vary``
    lists (with its ``set`` keys) times ``runs`` seeds.

    ``config`` is the raw config mapping (as in the file, without its sweep): each job
    resolves it anew with its point's overrides, so a sweep over ``preset`` or ``task`` gets
    that preset's or task's defaults. Points of different groups that resolve to the same
    config are one point (run once, listed in both groups).
    """
    from gebt.config import config_from_dict, sweep_groups, to_dict

    jobs: list = []
    groups: list = []
    seen: dict = {}
    used: set = set()
    for group in sweep_groups(sweep) or [{"name": "base", "title": "base", "set": {}, "vary": {}, "runs": None}]:
        keys = list(group["vary"])
        names, point_keys = [], {}
        options = [_labelled(group["vary"][k]) for k in keys]
        for chosen in itertools.product(*options) if keys else [()]:
            values = [v for _, v in chosen]
            assignment = list(group["set"].items()) + list(zip(keys, values))
            point_overrides = tuple(overrides) + tuple(f"{k}={json.dumps(v)}" for k, v in assignment)
            cfg = config_from_dict(config, list(point_overrides))
            resolved = to_dict(cfg)
            key = json.dumps(resolved, sort_keys=True)
            if key in seen:
                names.append(seen[key])
                continue
            name = point_name(list(group["set"].items()) + [(k, _Label(label) if label is not None else v)
                                                             for k, (label, v) in zip(keys, chosen)])
            if name in used:
                raise GebtError(f"sweep: two different points are both named {name!r} (give them different labels)")
            used.add(name)
            seen[key] = name
            names.append(name)
            # The point's swept keys as columns (runs.csv): a labelled value by its label.
            point_keys[name] = {**{k: _column(v) for k, v in group["set"].items()},
                                **{k: label if label is not None else _column(v) for k, (label, v) in zip(keys, chosen)}}
            first = int(resolved["seed"])  # seeds per point start at the point's seed
            for r in range(group.get("runs") or runs):
                seed = first + r
                jobs.append(Job(config, point_overrides, seed, str(pathlib.Path(out) / "runs" / name / f"seed-{seed}"),
                                name, threads, cost=job_cost(cfg)))
        groups.append({"name": group["name"], "title": group["title"], "points": names, "point_keys": point_keys})
    return jobs, groups


def execute(job, slot=None):
    """Run one job in this process (a pool or Dask worker); returns its summary.

    Taichi's offline kernel cache: with ``$GEBT_KERNEL_CACHE`` set, every worker of every
    batch uses that one folder (kept across batches: later batches of the same shapes start
    warm; Taichi locks its files, and a process that cannot take the lock at exit only skips
    saving). By default each worker compiles into its own folder, ``<batch>/.ticache/<slot>``,
    the slot being the local pool's slot or the Dask worker (host and worker name) that started
    the job's process, so a worker's jobs share a cache. Segfaults inside Taichi were first seen
    while two workers shared one cache, and the crash was later found elsewhere
    (docs/RELIABILITY.md), so the default is caution, not a known fix. It costs a cold compile
    (about 15 s on the 2-core VM for a small world) per worker and batch.
    """
    from gebt.config import config_from_dict
    from gebt.evolution.checkpoint import FILE
    from gebt.experiments.protocol import run_protocol
    from gebt.sim.runtime import init_taichi, set_offline_cache

    out = pathlib.Path(job.out)
    if is_done(out):
        return {"out": str(out), "skipped": True}
    if out.exists():  # a run that died midway: start it again, from its checkpoint if it has one
        for path in out.iterdir():
            if path.name != FILE:
                shutil.rmtree(path) if path.is_dir() else path.unlink()
    cfg = config_from_dict(job.config, overrides=list(job.overrides) + [f"seed={job.seed}", f"threads={job.threads}"])
    if job.cache_root:
        folder = pathlib.Path(job.cache_root)
        if not job.cache_shared:
            folder /= f"slot{slot}" if slot is not None else os.environ.get(_CACHE_SLOT_ENV) or f"pid{os.getpid()}"
        set_offline_cache(folder)
    init_taichi(cfg.arch, cfg.threads, reinit=True)  # a fresh runtime per job, also on Dask
    summary = run_protocol(cfg, out, progress=False, checkpoint_minutes=job.checkpoint_minutes)
    return {"out": str(out), "skipped": False, "point": job.point, "seed": job.seed, "summary": summary}


class _Progress:
    """Runs finished: a tqdm bar on a terminal; otherwise (a batch under nohup, a scheduler's
    log file) one line a run, so that a log shows how far a long batch has come."""

    def __init__(self, total, desc, stream=None):
        self.stream = sys.stderr if stream is None else stream
        self.total, self.desc, self.n = total, desc, 0
        self.t0 = time.monotonic()
        self.bar = None
        if self.stream.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=desc, unit="run", file=self.stream)

    def done(self, job, ok=True):
        self.n += 1
        if self.bar is not None:
            self.bar.update(1)
            return
        minutes = (time.monotonic() - self.t0) / 60
        print(f"gebt {self.desc}: {self.n}/{self.total} runs finished after {minutes:.1f} min: {job.point} "
              f"seed {job.seed}{'' if ok else ' (failed)'}", file=self.stream, flush=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()


def run_child(job, slot=None, log=None):
    """A batch job in this (fresh, spawned) process; with ``log``, Python stacks go there on a crash."""
    if log:
        # A crash inside Taichi's C++ (a signal) leaves the Python stacks here, not nothing.
        import faulthandler

        pathlib.Path(log).parent.mkdir(parents=True, exist_ok=True)
        faulthandler.enable(open(log, "w"), all_threads=True)  # the file stays open until the process ends
    execute(job, slot)


def fault_log(job):
    """The file a run's process writes its Python stacks to if it crashes (faulthandler)."""
    out = pathlib.Path(job.out)
    return out.parent / f"{out.name}.fault.log"


def crash_log(job, attempt):
    """Where the stacks of a crashed attempt are kept (beside the run folder, which a retry
    deletes)."""
    out = pathlib.Path(job.out)
    return out.parent / f"{out.name}.crash-{attempt}.log"


def run_local(jobs, workers, retries=1, target=run_child):
    """Jobs on up to ``workers`` spawned processes, a fresh one per job (Taichi hangs in a
    process forked after ti.init; a fresh process also gives each run a fresh Taichi).

    A job whose process is killed by a signal is started again up to ``retries`` times. The
    crash gebt itself once caused (reading a destroyed SNode tree, docs/RELIABILITY.md) is
    fixed; the retry is for causes outside gebt (the OOM killer, a node going away): a run is a
    pure function of its config and seed, so a retry gives the result the first try would
    have. A job that still fails is reported and the others go on; its run folder has no
    DONE, so the next ``gebt batch`` runs it again. The Python stacks of each crashed
    attempt are kept in ``seed-N.crash-K.log``. ``target(job, slot, log)`` runs a job
    (tests replace it)."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    todo = [(j, 0) for j in jobs]
    running: list = []
    results: list = []
    free = list(range(workers))
    with _Progress(len(jobs), "batch") as bar:
        while todo or running:
            while todo and free:
                (job, tries), slot = todo.pop(0), free.pop(0)
                proc = ctx.Process(target=target, args=(job, slot, str(fault_log(job))), daemon=False)
                proc.start()
                running.append((proc, job, slot, tries))
            for entry in list(running):
                proc, job, slot, tries = entry
                proc.join(timeout=0.05)
                if proc.exitcode is None:
                    continue
                running.remove(entry)
                free.append(slot)
                ok = proc.exitcode == 0 and is_done(job.out)
                kept = None
                if proc.exitcode < 0 and fault_log(job).exists():
                    kept = crash_log(job, tries + 1)
                    fault_log(job).replace(kept)
                fault_log(job).unlink(missing_ok=True)
                where = f", stacks in {kept}" if kept else ""
                if not ok and proc.exitcode < 0 and tries < retries:
                    print(f"gebt batch: run {job.out} died (signal {-proc.exitcode}{where}); starting it again",
                          file=sys.stderr)
                    todo.insert(0, (job, tries + 1))
                    continue
                results.append({"out": job.out, "point": job.point, "seed": job.seed, "skipped": False, "ok": ok,
                                "exitcode": proc.exitcode, "tries": tries + 1})
                if not ok:
                    print(f"gebt batch: run {job.out} failed (exit code {proc.exitcode}{where}); "
                          "rerun the batch to retry it", file=sys.stderr)
                bar.done(job, ok)
    return results


class JobCrashed(RuntimeError):
    """A job's process died of a signal or ran past its time (Dask retries such a job)."""


def _die_with_parent():
    # The job's process must not outlive a killed Dask worker: it would go on writing a run
    # folder that the retry on another worker starts afresh.
    import ctypes
    import signal

    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def _dask_cache_slot():
    """The kernel-cache slot of the Dask worker this runs on: its host and name (a LocalCluster
    names its workers 0, 1, ...: a later batch's workers find the caches warm), or its host
    and pid outside a worker."""
    import socket

    try:
        from distributed import get_worker

        name = str(get_worker().name)
    except (ImportError, ValueError):  # not inside a Dask worker
        name = f"pid{os.getpid()}"
    return re.sub(r"[^A-Za-z0-9._-]", "_", f"{socket.gethostname()}-{name}")


def run_job_process(job, timeout=None):
    """Run one job in a fresh Python process (``python -m gebt.experiments.job``), as the local
    path does, and wait at most ``timeout`` seconds. Returns the job's result; raises
    :class:`JobCrashed` if the process died of a signal or timed out (a Dask task that raises
    is retried). One run folder is written by one process at a time (a lock beside it)."""
    import pickle
    import subprocess
    import tempfile

    run = pathlib.Path(job.out)
    run.parent.mkdir(parents=True, exist_ok=True)
    # Waits (rather than refuses) while a killed worker's job process dies.
    with folder_lock(run, path=run_lock(run), what="run", wait=True):
        if is_done(run):
            return {"out": job.out, "point": job.point, "seed": job.seed, "skipped": True, "ok": True}
        with tempfile.NamedTemporaryFile(suffix=".job", delete=False) as fh:
            pickle.dump(job, fh)
        try:
            # The worker's jobs share one kernel cache (a fresh pid per job would compile cold every time).
            env = dict(os.environ, **{_CACHE_SLOT_ENV: _dask_cache_slot()})
            proc = subprocess.Popen([sys.executable, "-m", "gebt.experiments.job", fh.name, str(fault_log(job))],
                                    preexec_fn=_die_with_parent, env=env)
            try:
                code = proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
                raise JobCrashed(f"run {job.out} ran past its {timeout:g} s time limit") from None
        finally:
            os.unlink(fh.name)
        if code < 0:
            raise JobCrashed(f"run {job.out} died (signal {-code}; stacks in {fault_log(job)})")
        return {"out": job.out, "point": job.point, "seed": job.seed, "skipped": False,
                "ok": code == 0 and is_done(run), "exitcode": code}


def run_dask(jobs, workers, address, retries=1, timeout=None):
    """Jobs on Dask.distributed: a LocalCluster of ``workers`` processes, or a scheduler.

    Each job runs in its own fresh process on a worker (:func:`run_job_process`), is retried
    up to ``retries`` times when that process crashes or runs past ``timeout`` seconds (and by
    Dask when a worker is lost), and a job that still fails is reported while the others go
    on."""
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise GebtError("Dask is not installed: pip install 'gebt[dask]'") from None
    cluster = None
    if address == "local":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        try:
            client = Client(address, timeout=30)
        except OSError as exc:
            raise GebtError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    results = []
    try:
        futures = {client.submit(run_job_process, job, timeout, retries=retries, pure=False,
                                 key=f"gebt-run-{i}-{job.point[:60]}-seed{job.seed}"): job
                   for i, job in enumerate(jobs)}
        with _Progress(len(jobs), "batch (dask)") as bar:
            for f in as_completed(list(futures)):
                job = futures[f]
                try:
                    r = f.result()
                except Exception as exc:  # the job's own failure, after its retries: report it, go on
                    r = {"out": job.out, "point": job.point, "seed": job.seed, "skipped": False, "ok": False,
                         "error": f"{type(exc).__name__}: {exc}"}
                if not r.get("ok", True):
                    why = r.get("error") or f"exit code {r.get('exitcode')}"
                    print(f"gebt batch: run {job.out} failed ({why}); rerun the batch to retry it", file=sys.stderr)
                results.append(r)
                bar.done(job, r.get("ok", True))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return results


# Resolved-config keys that record how a run was computed, not what it computed: a run is
# bitwise the same on any thread count, so a resume with other threads is no change.
PROVENANCE = frozenset({"threads"})

LOCK = ".lock"


def job_config(job):
    """The resolved config (a mapping, as in the run folder's config.yaml) ``job`` runs."""
    from gebt.config import config_from_dict, to_dict

    return to_dict(config_from_dict(job.config, overrides=list(job.overrides) + [f"seed={job.seed}",
                                                                                  f"threads={job.threads}"]))


def first_difference(old, new, prefix="", _bare=None):
    """The first dotted key (in ``new``'s order, then keys only ``old`` has) where two resolved
    configs differ, with both values; None when they agree outside :data:`PROVENANCE`.

    A key the old config lacks is no change while the new value is that key's schema default:
    the old run was written by a gebt without the key, and a new key's default keeps what the
    code did before (a preset that sets it otherwise is a change)."""
    if _bare is None:
        from gebt.config import Config, to_dict

        _bare = to_dict(Config())
    for key in list(new) + [k for k in old if k not in new]:
        name = f"{prefix}{key}"
        if name in PROVENANCE:
            continue
        a, b = old.get(key, "<absent>"), new.get(key, "<absent>")
        bare = _bare.get(key, "<absent>") if isinstance(_bare, dict) else "<absent>"
        if isinstance(a, dict) and isinstance(b, dict):
            found = first_difference(a, b, f"{name}.", bare)
            if found:
                return found
        elif a == "<absent>" and b == bare:
            continue
        elif a != b:
            return name, a, b
    return None


def changed_runs(jobs):
    """The finished jobs whose run folder holds another config than they would run now, as
    (job, (key, old, new)) pairs. A folder without a readable config.yaml counts as changed."""
    import yaml

    changed = []
    for job in jobs:
        if not is_done(job.out):
            continue
        path = pathlib.Path(job.out) / "config.yaml"
        try:
            old = yaml.safe_load(path.read_text())
        except (OSError, yaml.YAMLError):
            old = None
        if not isinstance(old, dict):
            changed.append((job, ("config.yaml", "<missing or unreadable>", "<the config>")))
            continue
        diff = first_difference(old, job_config(job))
        if diff:
            changed.append((job, diff))
    return changed


def run_lock(run):
    """The lock file of one run folder (beside it): ``--job-index`` tasks and Dask jobs."""
    run = pathlib.Path(run)
    return run.parent / f"{run.name}.lock"


@contextlib.contextmanager
def folder_lock(out, path=None, what="batch folder", wait=False):
    """Hold an OS lock (flock) on ``out/.lock`` (or ``path``) while a batch runs there. A
    second batch on the same folder gets a GebtError naming the holder's pid at once; the
    lock dies with its process, so a killed batch never leaves a folder blocked. With ``wait``
    it waits for the holder instead."""
    import fcntl

    fh = open(path or pathlib.Path(out) / LOCK, "a+")
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
    except OSError:
        fh.seek(0)
        pid = fh.read().strip() or "unknown"
        fh.close()
        raise GebtError(f"{what} {out} is in use by another gebt batch (pid {pid}); "
                        "wait for it to finish or use another folder") from None
    try:
        fh.seek(0)
        fh.truncate()
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        yield
    finally:
        fh.close()  # closing the file releases the lock


KERNEL_CACHE_ENV = "GEBT_KERNEL_CACHE"  # one Taichi cache for every worker of every batch
_CACHE_SLOT_ENV = "GEBT_KERNEL_CACHE_SLOT"  # set by a Dask worker for the job processes it starts


def kernel_cache_root(out):
    """Where a batch's workers keep their Taichi kernel caches (see :func:`execute`)."""
    return os.environ.get(KERNEL_CACHE_ENV) or str(pathlib.Path(out) / ".ticache")


def batch_jobs(config, sweep, runs, out, threads=None, overrides=(), workers=1, checkpoint_minutes=None):
    """The batch's jobs in their fixed order (the sweep's, seeds innermost) and its groups:
    ``gebt batch --list`` numbers them, ``--job-index I`` runs the I-th. ``checkpoint_minutes``:
    how often each run saves its evolution (None: the default, see
    :func:`gebt.experiments.protocol.run_protocol`)."""
    if threads is None:
        threads = max(1, (os.cpu_count() or 1) // max(1, workers))
    jobs, groups = expand(config, sweep, runs, pathlib.Path(out), threads, overrides)
    shared = bool(os.environ.get(KERNEL_CACHE_ENV))
    return [dataclasses.replace(j, cache_root=kernel_cache_root(out), cache_shared=shared,
                                checkpoint_minutes=checkpoint_minutes) for j in jobs], groups


def _check_changed(jobs, rerun_changed):
    changed = changed_runs(jobs)
    if changed and not rerun_changed:
        job, (key, old, new) = changed[0]
        more = f" (and {len(changed) - 1} other run(s))" if len(changed) > 1 else ""
        raise GebtError(f"{job.out} finished with another config{more}: first difference {key}: "
                        f"{old!r} then, {new!r} now; --rerun-changed runs the changed runs again, "
                        "or use a new folder")
    for job, _ in changed:
        (pathlib.Path(job.out) / DONE).unlink()  # execute starts an unfinished folder afresh


def run_job_index(config, sweep, runs, out, index, threads=None, overrides=(), rerun_changed=False,
                  checkpoint_minutes=None):
    """Run exactly job ``index`` of the batch into the (shared) batch folder ``out``, in a
    spawned process with the local path's crash retry: one task of a scheduler's job array.
    Many such tasks run in one folder at once, so each locks its own run (``seed-N.lock``
    beside the run folder), not the folder; a finished run is skipped, a changed one refused
    as in a resume."""
    out = pathlib.Path(out)
    jobs, groups = batch_jobs(config, sweep, runs, out, threads, overrides, checkpoint_minutes=checkpoint_minutes)
    if not 0 <= index < len(jobs):
        raise GebtError(f"--job-index {index}: the batch has jobs 0-{len(jobs) - 1} (gebt batch CONFIG --list)")
    job = jobs[index]
    run = pathlib.Path(job.out)
    run.parent.mkdir(parents=True, exist_ok=True)
    with folder_lock(run, path=run_lock(run), what="run"):
        _check_changed([job], rerun_changed)
        write_json(out / "batch.json", {"config": config, "sweep": sweep, "runs": runs, "jobs": len(jobs),
                                        "points": sorted({j.point for j in jobs}), "groups": groups})
        if is_done(job.out):
            return []
        try:
            return run_local([job], 1)
        finally:
            write_runs_table(out)


def write_runs_table(out):
    """``runs.csv``: one row per finished run of the batch folder (gebt.analysis.results)."""
    from gebt.analysis.results import RUNS_CSV, runs_rows
    from gebt.runfolder import write_csv

    rows = runs_rows(out)
    fields = list(dict.fromkeys(k for r in rows for k in r))
    write_csv(pathlib.Path(out) / RUNS_CSV, rows, fields)


def run_batch(config, sweep, runs, out, workers=1, dask=None, threads=None, overrides=(), rerun_changed=False,
              retries=1, job_timeout=None, checkpoint_minutes=None):
    """Run (or finish) a batch into ``out``; returns the results of the jobs it ran.

    A resume checks every finished run's config against the one it would run now: a change
    stops the batch before anything runs (GebtError naming the run and the first differing
    key), unless ``rerun_changed``, which runs exactly the changed runs again."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs, groups = batch_jobs(config, sweep, runs, out, threads, overrides, workers, checkpoint_minutes)
    with folder_lock(out):
        _check_changed(jobs, rerun_changed)
        write_json(out / "batch.json", {"config": config, "sweep": sweep, "runs": runs, "jobs": len(jobs),
                                        "points": sorted({j.point for j in jobs}), "groups": groups})
        todo = schedule(j for j in jobs if not is_done(j.out))
        if not todo:
            write_runs_table(out)
            return []
        try:
            if dask:
                return run_dask(todo, workers, dask, retries, job_timeout)
            return run_local(todo, max(1, workers), retries)
        finally:
            write_runs_table(out)
