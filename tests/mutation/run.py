"""Mutation testing of the evolution layer and the reported statistics (docs/TESTING.md).

    python tests/mutation/run.py [--modules breed,kernels.geese,...] [--workers 2]
                                 [--out results/mutation] [--count-only] [--resume]
                                 [--sample K [--seed S]] [--no-select] [--shards N]
                                 [--again EARLIER_OUT] [--report]

For each module it copies the committed tree (``--revision``, default HEAD) into a scratch
folder, so the checkout is never mutated, and runs cosmic-ray there: ``init``, the
operator and ``# pragma: no mutate`` filters, ``exec`` with the module's own test files
(``pytest -x``: the first failing test kills a mutant). Sessions of different modules run side
by side (``--workers``). Results: ``OUT/<module>.json`` (counts and every surviving mutant with
its diff) and ``OUT/summary.md``. ``--shards N`` splits each module's mutants into N sessions
(every N-th in source order), each with its own copy of the tree, so that one module keeps
every worker busy; their results are merged into the module's one score. ``--again
EARLIER_OUT`` runs only the survivors of an earlier full run of the same module source (its
mutants are then the same ones), with the tests of this revision: the earlier run's kills
plus these give this revision's score over the whole population (tests were only added, so
an earlier kill stands); ``OUT/<module>.json`` says so in ``again_of`` and ``score_full``.

The mutation operators are cosmic-ray's, cut down to one replacement per operator, as mutmut
makes them (``+`` -> ``-``, ``<`` -> ``<=``, ``and`` -> ``or``, numbers +-1, ...): the other
replacements of an operator are killed by the same tests and only multiply the run time.
Decorator removal is left out: removing ``@ti.kernel`` or ``@dataclass`` fails at import and
would only inflate the score.
"""

import argparse
import concurrent.futures
import json
import os
import pathlib
import shutil
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent

# module -> (file, the tests that exercise it, fastest and most telling first)
GOLDEN = "tests/test_golden.py::test_golden_case_is_byte_identical"
# module -> (file, the tests that exercise it, fastest and most telling first; one or two cases
# of the golden set catch any other change of results at a fraction of its time)
MODULES = {
    "stats": ("analysis/stats.py", ["tests/test_stats.py", "tests/test_tables.py"]),
    "tables": ("analysis/tables.py", ["tests/test_tables.py"]),
    "breed": ("gebt/evolution/breed.py", ["tests/test_genetic_step.py", "tests/test_breed.py", f"{GOLDEN}[maintenance-paper]"]),
    "breed2019": ("gebt/evolution/breed2019.py", ["tests/test_breed2019.py", "tests/test_compat.py"]),
    "geese": ("gebt/evolution/geese.py", ["tests/test_geese_host.py", "tests/test_betr.py",
                                "tests/test_fitness.py::test_bt_feedback_adds_the_selectors_of_the_last_tick",
                                "tests/test_geese.py", "tests/test_compat.py", "tests/test_breed.py", "tests/test_store.py",
                                "tests/test_experiment.py::test_each_arena_is_judged_and_recorded_at_the_end_of_evolution",
                                f"{GOLDEN}[maintenance-paper]", f"{GOLDEN}[foraging-geese2019]"]),
    "kernels.geese": ("kernels/geese.py", ["tests/test_betr.py", "tests/test_geese.py", "tests/test_compat.py", "tests/test_radius.py",
                                           "tests/test_geese_host.py::test_stamped_sampling_reads_each_arena_s_own_items_and_agents",
                                           "tests/test_geese_host.py::test_a_gathered_repository_marks_its_filled_slots_and_the_own_genome",
                                           "tests/test_geese_host.py::test_a_neighbour_replaced_within_the_exchange_range_is_received",
                                           "tests/test_geese_host.py::test_the_host_s_sender_key_is_the_device_s_in_a_second_arena",
                                           "tests/test_fitness.py::test_bt_feedback_adds_the_selectors_of_the_last_tick",
                                           "tests/test_progress.py::test_fitness_adds_the_weighted_progress",
                                           f"{GOLDEN}[maintenance-geese2019]"]),
    "fitness": ("kernels/fitness.py", ["tests/test_fitness.py", "tests/test_resolve.py", "tests/test_geese.py",
                                       "tests/test_compat.py", "tests/test_behaviours.py", "tests/test_tasks.py",
                                       f"{GOLDEN}[foraging-paper]"]),
    "resolve": ("kernels/resolve.py", ["tests/test_resolve.py", "tests/test_behaviours.py", "tests/test_invariants.py",
                                       "tests/test_compat.py", "tests/test_tasks.py", f"{GOLDEN}[maintenance-paper]",
                                       "tests/test_determinism.py"]),
}

KEEP = [
    *(f"ReplaceBinaryOperator_{p}" for p in ("Add_Sub", "Sub_Add", "Mul_Div", "Div_Mul", "FloorDiv_Div", "Mod_Div",
                                               "Pow_Mul", "LShift_RShift", "RShift_LShift", "BitAnd_BitOr",
                                               "BitOr_BitAnd", "BitXor_BitAnd")),
    *(f"ReplaceComparisonOperator_{p}" for p in ("Lt_LtE", "LtE_Lt", "Gt_GtE", "GtE_Gt", "Eq_NotEq", "NotEq_Eq",
                                                   "Is_IsNot", "IsNot_Is")),
    *(f"ReplaceUnaryOperator_{p}" for p in ("USub_UAdd", "Delete_USub", "Delete_Not", "Delete_Invert")),
    "NumberReplacer", "ReplaceTrueWithFalse", "ReplaceFalseWithTrue", "ReplaceAndWithOr", "ReplaceOrWithAnd",
    "ReplaceBreakWithContinue", "ReplaceContinueWithBreak", "ZeroIterationForLoop", "AddNot", "ExceptionReplacer",
]
EXCLUDE = "^(?!core/(?:" + "|".join(KEEP) + ")$)"

CONFIG = """[cosmic-ray]
module-path = "{module}"
timeout = {timeout}
excluded-modules = []
test-command = "{command}"

[cosmic-ray.distributor]
name = "local"

[cosmic-ray.filters.operators-filter]
exclude-operators = ['{exclude}']
"""


def copy_tree(dest, revision="HEAD"):
    """The committed tree of ``revision`` into ``dest`` (work in progress stays out); returns
    the commit's short hash."""
    archive = subprocess.run(["git", "archive", revision], cwd=ROOT, check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    return subprocess.run(["git", "rev-parse", "--short", revision], cwd=ROOT, check=True, capture_output=True,
                          text=True).stdout.strip()


def snapshot_revision(snapshot):
    return (snapshot / ".revision").read_text().strip()


def _bin(name):
    return str(pathlib.Path(sys.executable).with_name(name))


def _coverage_baseline(module, tests, work, repo, env):
    """The unmutated tests under coverage, every process of them (covhook/), each line put down
    to the tests that ran it: ``work/coverage-map.json`` = {"lines": {line: [node ids]},
    "order": [node ids in run order]} for the mutated module. Returns pytest's result."""
    cov = work / "coverage"
    shutil.rmtree(cov, ignore_errors=True)
    cov.mkdir()
    rc = cov / "rc"
    rc.write_text(f"[run]\nparallel = True\ndata_file = {cov / '.coverage'}\ninclude = */{module}\n")
    order = work / "order.txt"
    order.write_text("")
    cenv = dict(env, PYTHONPATH=f"{HERE / 'covhook'}{os.pathsep}{env['PYTHONPATH']}", COVERAGE_PROCESS_START=str(rc),
                MUTCOV_ORDER=str(order))
    base = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "_mutcov",
                           *tests], cwd=repo, env=cenv, capture_output=True, text=True)
    coverage = [sys.executable, "-m", "coverage"]
    subprocess.run([*coverage, "combine", f"--rcfile={rc}"], cwd=repo, env=env, check=True, capture_output=True)
    report = cov / "report.json"
    subprocess.run([*coverage, "json", f"--rcfile={rc}", "--show-contexts", "-o", str(report)], cwd=repo, env=env,
                   check=True, capture_output=True)
    files = json.loads(report.read_text())["files"]
    target = os.path.realpath(repo / module)
    lines = {}
    for path, data in files.items():
        if os.path.realpath(repo / path) == target:
            for line, ctx in data.get("contexts", {}).items():
                lines.setdefault(line, set()).update(ctx)
    seen = list(dict.fromkeys(order.read_text().split()))
    (work / "coverage-map.json").write_text(json.dumps({"lines": {k: sorted(v) for k, v in lines.items()},
                                                        "order": seen}))
    return base


def _wilson(k, n, z=1.96):
    """The 95 % Wilson interval of a proportion k / n (a sample's score)."""
    if n == 0:
        return None
    p = k / n
    mid = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * (p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5 / (1 + z * z / n)
    return [round(mid - half, 4), round(mid + half, 4)]


def _source_order(item):
    """A mutant's place in source order (file, position, operator, occurrence): the same
    revision gives the same order whatever ids cosmic-ray gave its mutants."""
    m = item.mutations[0]
    return (str(m.module_path), tuple(m.start_pos), m.operator_name, m.occurrence)


def _keep_pending(db, keep, why):
    """Mark skipped (with the reason ``why``) every pending mutant for which ``keep(i, item)``
    is false, ``i`` its index among the pending ones in source order; returns how many were
    pending."""
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import WorkerOutcome, WorkResult

    with use_db(str(db), WorkDB.Mode.open) as wdb:
        pending = sorted(wdb.pending_work_items, key=_source_order)
        for i, item in enumerate(pending):
            if not keep(i, item):
                wdb.set_result(item.job_id, WorkResult(worker_outcome=WorkerOutcome.SKIPPED, output=why))
    return len(pending)


def _keep_sample(db, k, seed):
    """Leave ``k`` of the pending mutants, drawn with ``seed`` from them in source order, and
    mark the rest skipped: an estimate of the score in a fraction of the time. Returns the
    population drawn from."""
    import random

    n = _n_pending(db)
    chosen = set(random.Random(seed).sample(range(n), k)) if k < n else set(range(n))
    return _keep_pending(db, lambda i, item: i in chosen, "not in the sample")


def _keep_shard(db, shard, shards):
    """Leave every ``shards``-th pending mutant in source order from the ``shard``-th on and
    mark the others skipped: the shards' sessions run disjoint parts, every mutant once."""
    _keep_pending(db, lambda i, item: i % shards == shard, f"in another shard than {shard} of {shards}")


def _keep_only(db, keys):
    """Leave the pending mutants whose (operator, occurrence) is in ``keys``, skip the rest."""
    _keep_pending(db, lambda i, item: (item.mutations[0].operator_name, item.mutations[0].occurrence) in keys,
                  "killed in the earlier run")


def _n_pending(db):
    from cosmic_ray.work_db import WorkDB, use_db

    with use_db(str(db), WorkDB.Mode.open) as wdb:
        return sum(1 for _ in wdb.pending_work_items)


def earlier_run(name, earlier, snapshot):
    """The finished full run of module ``name`` in folder ``earlier``, checked to have mutated
    the same source as ``snapshot`` holds."""
    module = MODULES[name][0]
    path = pathlib.Path(earlier) / f"{name}.json"
    if not path.exists():
        raise SystemExit(f"{name}: no earlier result {path}")
    prev = json.loads(path.read_text())
    if prev.get("pending") or prev.get("population") != prev.get("mutants") or prev.get("again_of"):
        raise SystemExit(f"{name}: {path} is not a finished full run")
    if (pathlib.Path(snapshot) / module).read_bytes() != subprocess.run(
            ["git", "show", f"{prev['revision']}:{module}"], cwd=ROOT, check=True, capture_output=True).stdout:
        raise SystemExit(f"{name}: {module} differs between {prev['revision']} and the snapshot: run it all again")
    return prev


def _work_dir(out, name, shard, shards):
    return out / "work" / (name if shards == 1 else f"{name}.shard{shard}")


def run_module(name, out, snapshot, count_only=False, timeout=None, resume=False, select=True, sample=None,
               seed=0, shard=0, shards=1, again=None):
    module, tests = MODULES[name]
    work = _work_dir(out, name, shard, shards)
    repo = work / "repo"
    db = work / "session.sqlite"
    cfg = work / "cosmic-ray.toml"
    env = dict(os.environ, PYTHONPATH=str(repo), TI_SKIP_VERSION_CHECK="ON",
               TI_OFFLINE_CACHE_FILE_PATH=str(work / "ticache"))
    if resume and (work / "done-init").exists():
        return _exec_and_collect(name, module, tests, out, snapshot, work, repo, cfg, db, env, shard, shards)
    if work.exists():
        shutil.rmtree(work)
    shutil.copytree(snapshot, repo)
    # Installed, kernels/ and analysis/ are gebt.kernels and gebt.analysis (pyproject.toml's
    # package-dir). The copy is imported through PYTHONPATH, where its gebt/ has neither, and
    # the checkout's editable install would map them to the checkout's own folders, not to
    # the mutated copy: link them into the copy's gebt/.
    for sub in ("kernels", "analysis"):
        (repo / "gebt" / sub).symlink_to(pathlib.Path("..") / sub, target_is_directory=True)
    t0 = time.time()
    if select:
        base = _coverage_baseline(module, tests, work, repo, env)
    else:
        base = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
                              cwd=repo, env=env, capture_output=True, text=True)
    if base.returncode != 0:
        raise SystemExit(f"{name}: the tests fail before any mutation:\n{base.stdout[-3000:]}")
    baseline = time.time() - t0
    if select:
        shutil.copy(repo / module, work / "pristine.py")
        command = " ".join([sys.executable, str(HERE / "selected.py"), str(work / "pristine.py"), str(repo / module),
                            str(work / "coverage-map.json"), *tests])
    else:
        command = f"{sys.executable} -m pytest -x -q -p no:cacheprovider -p no:randomly {' '.join(tests)}"
    cfg.write_text(CONFIG.format(module=module, timeout=timeout or max(120.0, 4 * baseline), command=command,
                                 exclude=EXCLUDE))
    _cr(repo, env, "init", cfg, db)
    _cr(repo, env, db, cfg, tool="cr-filter-operators")
    _cr(repo, env, db, tool="cr-filter-pragma")
    if sample:
        (work / "population").write_text(str(_keep_sample(db, sample, seed)))
    if again:
        pending = _n_pending(db)
        if pending != again["mutants"]:
            raise SystemExit(f"{name}: {pending} mutants here, {again['mutants']} in the earlier run")
        _keep_only(db, {(v["operator"], v["occurrence"]) for v in again["survivors"]})
        (work / "again").write_text(json.dumps({k: again[k] for k in ("revision", "mutants", "killed")}))
    if shards > 1:
        if not sample and not again:  # every shard names the whole module's population
            (work / "population").write_text(str(_n_pending(db)))
        _keep_shard(db, shard, shards)
    (work / "seconds").write_text(str(round(time.time() - t0)))
    (work / "done-init").write_text(snapshot_revision(snapshot))
    if count_only:
        pending = _n_pending(db)
        return {"module": module, "mutants": pending, "baseline_s": round(baseline, 1)}
    return _exec_and_collect(name, module, tests, out, snapshot, work, repo, cfg, db, env, shard, shards)


def _cr(repo, env, *args, tool="cosmic-ray"):
    subprocess.run([_bin(tool), *map(str, args)], cwd=repo, env=env, check=True, capture_output=True)


def _dump(repo, db):
    return [json.loads(line) for line in subprocess.run(
        [_bin("cosmic-ray"), "dump", str(db)], cwd=repo, capture_output=True, text=True, check=True).stdout.splitlines()]


def _exec_and_collect(name, module, tests, out, snapshot, work, repo, cfg, db, env, shard=0, shards=1,
                      run=True):
    """Run the mutants still pending (all of them, or those an interrupted run left; none with
    ``run=False``, a report of what is done so far) and write OUT/<name>.json
    (OUT/<name>.shard<i>.json for a shard). The time is summed over the runs that worked on
    the session."""
    if (work / "done-init").read_text().strip() != snapshot_revision(snapshot):
        raise SystemExit(f"{name}: its session mutates {(work / 'done-init').read_text().strip()}, "
                         f"the snapshot is {snapshot_revision(snapshot)}: run without --resume")
    if run:
        t0 = time.time()
        try:
            _cr(repo, env, "exec", cfg, db)
        finally:
            spent = float((work / "seconds").read_text()) + time.time() - t0
            (work / "seconds").write_text(str(round(spent)))
    rows = _dump(repo, db)
    pending = sum(1 for item, res in rows if res is None)
    outcome = {}
    survivors = []
    for item, res in rows:
        if res is None or res.get("worker_outcome") == "skipped":
            continue
        key = res.get("test_outcome") or res.get("worker_outcome")
        if res.get("worker_outcome") == "timeout":
            key = "timeout"
        outcome[key] = outcome.get(key, 0) + 1
        if res.get("test_outcome") == "survived":
            m = item["mutations"][0]
            survivors.append({"operator": m["operator_name"], "occurrence": m["occurrence"],
                              "line": m["start_pos"][0], "diff": res.get("diff", "")})
    total = sum(outcome.values())
    killed = total - outcome.get("survived", 0)
    population = int((work / "population").read_text()) if (work / "population").exists() else total
    result = {"module": module, "revision": snapshot_revision(snapshot), "tests": tests, "mutants": total,
              "population": population, "killed": killed, "outcomes": outcome,
              "seconds": round(float((work / "seconds").read_text())), "pending": pending,
              "survivors": sorted(survivors, key=lambda s: s["line"])}
    if (work / "again").exists():
        result["again_of"] = json.loads((work / "again").read_text())
        result["population"] = result["again_of"]["mutants"]
    _scored(result)
    if shards > 1:
        result["shard"] = [shard, shards]
    (out / (f"{name}.json" if shards == 1 else f"{name}.shard{shard}.json")).write_text(json.dumps(result, indent=1))
    return result


def _scored(result):
    """Add the score of ``result``'s counts, its 95 % interval and, for a run of an earlier
    run's survivors, the score over the whole population (``score_full``)."""
    killed, total = result["killed"], result["mutants"]
    result["score"] = killed / total if total else None
    result["interval_95"] = _wilson(killed, total)
    prev = result.get("again_of")
    if prev:
        result["score_full"] = (prev["killed"] + killed) / prev["mutants"]
    return result


def merge_shards(name, parts, out):
    """One module's result from its shards' (disjoint parts of one population): counts and
    core-seconds summed, survivors together; OUT/<name>.json."""
    parts = sorted(parts, key=lambda r: r["shard"][0])
    outcome = {}
    for r in parts:
        for k, v in r["outcomes"].items():
            outcome[k] = outcome.get(k, 0) + v
    result = {"module": parts[0]["module"], "revision": parts[0]["revision"], "tests": parts[0]["tests"],
              "mutants": sum(r["mutants"] for r in parts), "population": parts[0]["population"],
              "killed": sum(r["killed"] for r in parts), "outcomes": outcome,
              "seconds": sum(r["seconds"] for r in parts), "pending": sum(r["pending"] for r in parts),
              "shards": len(parts),
              "survivors": sorted((s for r in parts for s in r["survivors"]), key=lambda s: s["line"])}
    if "again_of" in parts[0]:
        result["again_of"] = parts[0]["again_of"]
    _scored(result)
    (out / f"{name}.json").write_text(json.dumps(result, indent=1))
    return result


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modules", default=",".join(MODULES))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "results" / "mutation"))
    ap.add_argument("--timeout", type=float, help="seconds a mutant's tests may take (default 4x the baseline)")
    ap.add_argument("--count-only", action="store_true", help="count the mutants, run nothing")
    ap.add_argument("--revision", default="HEAD", help="the commit whose code is mutated (default HEAD)")
    ap.add_argument("--no-select", action="store_true",
                    help="run each mutant on the module's whole test list, not only the tests that ran a line it "
                         "changed (the baseline's coverage map)")
    ap.add_argument("--sample", type=int, metavar="K",
                    help="run a random sample of K mutants per module (an estimate, with its interval)")
    ap.add_argument("--seed", type=int, default=0, help="the sample's seed (default 0)")
    ap.add_argument("--resume", action="store_true",
                    help="go on with the sessions of an earlier, interrupted run in OUT (same snapshot)")
    ap.add_argument("--shards", type=int, default=1, metavar="N",
                    help="split each module's mutants into N sessions run side by side (default 1)")
    ap.add_argument("--again", metavar="EARLIER_OUT",
                    help="run only the survivors of the finished full runs in EARLIER_OUT (same module source)")
    ap.add_argument("--report", action="store_true",
                    help="write OUT's results so far (an interrupted or running run), run nothing")
    args = ap.parse_args(argv)
    if args.shards < 1:
        ap.error("--shards must be at least 1")
    names = [m for m in args.modules.split(",") if m]
    unknown = [m for m in names if m not in MODULES]
    if unknown:
        ap.error(f"unknown module(s) {unknown}; expected some of {list(MODULES)}")
    import importlib.util

    needed = ["cosmic_ray"] + ([] if args.no_select else ["coverage"])  # coverage: the test selection
    missing = [m for m in needed if importlib.util.find_spec(m) is None]
    if missing:
        ap.error(f"missing {', '.join(missing)}: pip install cosmic-ray coverage")
    out = pathlib.Path(args.out)
    if args.report:
        return report(names, out, args.shards)
    out.mkdir(parents=True, exist_ok=True)
    # One snapshot of the tree for every module, taken now: later edits do not leak in.
    snapshot = out / "snapshot"
    if args.resume and (snapshot / ".revision").exists():
        revision = snapshot_revision(snapshot)
        print(f"resuming on the snapshot of {revision}", flush=True)
    else:
        if snapshot.exists():
            shutil.rmtree(snapshot)
        snapshot.mkdir()
        revision = copy_tree(snapshot, args.revision)
        (snapshot / ".revision").write_text(revision)
        print(f"snapshot of {revision}", flush=True)
    shards = 1 if args.count_only else args.shards
    again = {n: earlier_run(n, args.again, snapshot) for n in names} if args.again else {}
    with concurrent.futures.ThreadPoolExecutor(args.workers) as pool:
        futures = {pool.submit(run_module, n, out, snapshot, args.count_only, args.timeout, args.resume,
                               not args.no_select, args.sample, args.seed, s, shards, again.get(n)): (n, s)
                   for n in names for s in range(shards)}
        parts = {}
        results = {}
        for f in concurrent.futures.as_completed(futures):
            n, s = futures[f]
            r = f.result()
            parts.setdefault(n, []).append(r)
            print(json.dumps({k: v for k, v in r.items() if k != "survivors"}), flush=True)
            if len(parts[n]) == shards:
                results[n] = parts[n][0] if shards == 1 else merge_shards(n, parts[n], out)
    if not args.count_only:
        summary(names, results, out)
    return 0


def summary(names, results, out):
    lines = ["| module | mutants | killed | survived | score | pending | time |", "|---|---|---|---|---|---|---|"]
    for n in names:
        r = results[n]
        score = "-" if r["score"] is None else f"{100 * r['score']:.1f} %"
        if "score_full" in r:
            score += f" of the earlier survivors; {100 * r['score_full']:.1f} % of all {r['population']}"
        lines.append(f"| `{r['module']}` | {r['mutants']} | {r['killed']} | {r['outcomes'].get('survived', 0)} | "
                     f"{score} | {r.get('pending', 0)} | {r['seconds'] // 60} min |")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def report(names, out, shards):
    """Results so far of the sessions in OUT (each module's shards merged), written as a
    finished run's are; the sessions are read, not changed."""
    snapshot = out / "snapshot"
    results = {}
    for n in names:
        module, tests = MODULES[n]
        parts = []
        for s in range(shards):
            work = _work_dir(out, n, s, shards)
            if not (work / "done-init").exists():
                raise SystemExit(f"{n}: no session in {work}")
            parts.append(_exec_and_collect(n, module, tests, out, snapshot, work, work / "repo",
                                           work / "cosmic-ray.toml", work / "session.sqlite",
                                           dict(os.environ), s, shards, run=False))
        results[n] = parts[0] if shards == 1 else merge_shards(n, parts, out)
    summary(names, results, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
