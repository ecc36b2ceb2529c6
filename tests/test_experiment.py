import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest
import yaml

from gebt.cli import main
from gebt.runfolder import atomic_write
from tests._tiny import tiny

TINY = tiny()


def _tiny(tmp_path, sweep=""):
    p = tmp_path / "tiny.yaml"
    p.write_text(TINY + sweep)
    return p


def test_gebt_run_writes_a_complete_run_folder(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(_tiny(tmp_path)), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "evolved" in printed and "handcoded" in printed and "plot:" in printed
    names = {p.name for p in out.iterdir()}
    assert {"config.yaml", "meta.json", "history.csv", "test_scores.csv", "summary.json", "sampled", "DONE",
            "figures"} <= names
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["seed"] == 5 and cfg["evolution"]["steps"] == 20 and cfg["ge"]["grammar"] == "sf"
    meta = json.loads((out / "meta.json").read_text())
    assert {"seed", "versions", "git", "threads", "timings"} <= set(meta) and meta["versions"]["taichi"] == "1.7.4"
    rows = (out / "test_scores.csv").read_text().splitlines()
    assert rows[0] == "team,arena,run,step,score" and len(rows) == 1 + 2 * 2 * 2  # teams x runs x records
    assert len(list((out / "sampled").glob("*.json"))) == len(list((out / "sampled").glob("*.dot"))) >= 1
    assert (out / "figures" / "test_scores.png").stat().st_size > 1000
    summary = json.loads((out / "summary.json").read_text())
    assert summary["final_scores"]["handcoded"]["n"] == 2
    assert not list(out.rglob(".*.*"))  # no temporary files left behind
    # A finished run folder is never overwritten.
    assert main(["run", str(_tiny(tmp_path)), "-o", str(out)]) == 2


def test_atomic_write_replaces_whole_files(tmp_path):
    p = tmp_path / "f.txt"
    atomic_write(p, "one")
    atomic_write(p, b"two")
    assert p.read_text() == "two" and [x.name for x in tmp_path.iterdir()] == ["f.txt"]


SWEEP = "sweep:\n  ge.genome_selection: [diversity, random]\n"


def _done_times(root):
    return {str(p.parent.relative_to(root)): p.stat().st_mtime_ns for p in root.rglob("DONE")}


def test_batch_on_a_local_pool_skips_finished_runs_and_matches_dask(tmp_path, capsys):
    cfg = _tiny(tmp_path, SWEEP)
    local = tmp_path / "local"
    # One seed a point (the seeds of a point are covered by tests/test_batch_folder.py's --list).
    assert main(["batch", str(cfg), "--runs", "1", "--workers", "2", "-o", str(local)]) == 0
    first = _done_times(local)
    assert sorted(first) == sorted(f"runs/ge.genome_selection={s}/seed-5" for s in ("diversity", "random"))
    assert main(["batch", str(cfg), "--runs", "1", "--workers", "2", "-o", str(local)]) == 0
    assert "0 run(s) done now" in capsys.readouterr().out
    assert _done_times(local) == first
    dask = tmp_path / "dask"
    assert main(["batch", str(cfg), "--runs", "1", "--workers", "2", "--dask", "local", "-o", str(dask)]) == 0
    for rel in first:
        for name in ("test_scores.csv", "history.csv"):
            assert (local / rel / name).read_text() == (dask / rel / name).read_text(), (rel, name)
    # And the figures and the summary table of the batch.
    assert main(["plot", str(local)]) == 0
    out = capsys.readouterr().out
    assert "ge.genome_selection=random" in out and (local / "figures" / "sweep.png").exists()
    assert (local / "figures" / "summary.csv").read_text().count("\n") == 3


def test_a_killed_batch_loses_only_the_runs_in_flight(tmp_path):
    cfg = _tiny(tmp_path, "sweep:\n  seed: [1, 2, 3]\n")
    out = tmp_path / "b"
    cmd = [sys.executable, "-m", "gebt", "batch", str(cfg), "--workers", "2", "--threads", "1", "-o", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 300
        while time.time() < deadline and not list(out.rglob("DONE")):
            time.sleep(0.2)
        assert list(out.rglob("DONE")), "no run finished"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    before = _done_times(out)
    assert 1 <= len(before) < 3
    assert subprocess.run(cmd, capture_output=True, timeout=600).returncode == 0
    after = _done_times(out)
    assert len(after) == 3 and all(after[k] == v for k, v in before.items())


def test_config_errors_are_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("task: foraging\nevolutoin: {steps: 3}\n")
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "evolutoin" in err and "evolution" in err
    assert main(["batch", str(_tiny(tmp_path)), "--workers", "1", "--set", "test.runs=-1"]) == 2
    assert "test.runs" in capsys.readouterr().err
    assert main(["plot", str(tmp_path / "nothing")]) == 2


def test_a_batch_starts_its_longest_runs_first(tmp_path):
    from gebt.config import load_config
    from gebt.experiments.batch import expand, schedule

    path = _tiny(tmp_path, """sweep:
  - {name: small, vary: {evolution.steps: [20, 40]}, runs: 2}
  - {name: big, set: {arenas: 8}, vary: {task: [foraging]}, runs: 1}
""")
    jobs, _ = expand(yaml.safe_load(TINY), load_config(path).sweep, 1, tmp_path)
    order = [(j.point, j.seed) for j in schedule(jobs)]
    # 8 arenas x 20 steps > 1 arena x 40 steps > 1 arena x 20 steps; seeds stay in order
    assert order == [("arenas=8__task=foraging", 5), ("evolution.steps=40", 5), ("evolution.steps=40", 6),
                     ("evolution.steps=20", 5), ("evolution.steps=20", 6)]


def test_a_run_that_dies_of_a_signal_is_started_once_more(tmp_path, capsys):
    import _crashing_jobs

    from gebt.experiments.batch import Job, run_local

    jobs = [Job({}, (), s, str(tmp_path / "runs" / "p" / f"seed-{s}"), "p") for s in (0, 1)]
    results = run_local(jobs, 2, retries=1, target=_crashing_jobs.crash_once)
    assert sorted((r["seed"], r["ok"], r["tries"]) for r in results) == [(0, True, 2), (1, True, 2)]
    # Without a terminal (a log file) the batch says one line per finished run, not per try.
    done = [line for line in capsys.readouterr().err.splitlines() if "runs finished" in line]
    assert [line.split(" runs finished")[0] for line in done] == ["gebt batch: 1/2", "gebt batch: 2/2"]
    assert sorted(line.rsplit(": ", 1)[1] for line in done) == ["p seed 0", "p seed 1"]
    logs = tmp_path / "runs" / "p"
    # the crashed attempt's stacks are kept; the successful attempt leaves no log
    assert sorted(p.name for p in logs.glob("*.log")) == ["seed-0.crash-1.log", "seed-1.crash-1.log"]
    results = run_local(jobs[:1], 1, retries=1, target=_crashing_jobs.always_crash)
    assert [(r["ok"], r["tries"], r["exitcode"]) for r in results] == [(False, 2, -11)]
    assert re.fullmatch(r"gebt batch: 1/1 runs finished after \d+\.\d min: p seed 0 \(failed\)",
                        capsys.readouterr().err.splitlines()[-1])
    assert (logs / "seed-0.crash-2.log").read_text() == "stacks\n"


def test_labelled_sweep_values_name_their_points(tmp_path):
    from gebt.config import load_config
    from gebt.errors import GebtError
    from gebt.experiments.batch import expand

    path = _tiny(tmp_path, """sweep:
  - name: rows
    vary:
      compat:
        clean: {}
        trunc: {truncate_positions: true}
      seed: [5, 6]
""")
    jobs, groups = expand(yaml.safe_load(TINY), load_config(path).sweep, 1, tmp_path)
    assert groups[0]["points"] == ["clean__seed=5", "clean__seed=6", "trunc__seed=5", "trunc__seed=6"]
    trunc = [j for j in jobs if j.point.startswith("trunc")][0]
    assert 'compat={"truncate_positions": true}' in trunc.overrides
    assert load_config(path, list(trunc.overrides)).compat.truncate_positions
    bad = _tiny(tmp_path, "sweep:\n  compat:\n    'bad label': {}\n")
    with pytest.raises(GebtError, match="value label 'bad label'"):
        load_config(bad)
    # Two groups whose different points carry one label: the folders would collide.
    clash = _tiny(tmp_path, """sweep:
  - {name: a, vary: {compat: {x: {}}}}
  - {name: b, vary: {compat: {x: {truncate_positions: true}}}}
""")
    with pytest.raises(GebtError, match="both named 'x'"):
        expand(yaml.safe_load(TINY), load_config(clash).sweep, 1, tmp_path)


def test_each_arena_is_judged_and_recorded_at_the_end_of_evolution(tmp_path):
    # Food strewn over the world lies in the hub from step 0 in different amounts per arena,
    # so every row tells the arenas apart: arena_history.csv's rows are each arena's course,
    # their means are history.csv's task score, and the last rows are summary.json's arenas.
    # 25 steps, records every 10: the end of evolution (step 25) is a record of its own, and
    # summary.json judges each arena there (learning_summary's rule is tested below; the
    # arenas' scores are the world's, tests/test_fitness.py).
    p = tmp_path / "tiny.yaml"
    p.write_text(tiny(steps=25, test_runs=1, tail="arenas: 3\n"))
    out = tmp_path / "run"
    strewn = ["--set", "world.items=[{type: food, count: null, weight: 5, placement: uniform}]",
              "--set", "world.hubs=[{position: [0, 0], radius: 20}]"]
    assert main(["run", str(p), "-o", str(out), *strewn]) == 0
    table = [r.split(",") for r in (out / "history.csv").read_text().splitlines()]
    assert [r[0] for r in table[1:]] == ["0", "10", "20", "25"] and table[0][1] == "task_score"
    assert "delivered" not in table[0]  # history.csv keeps its columns
    history = table[1:]
    lines = (out / "arena_history.csv").read_text().splitlines()
    assert lines[0] == "step,arena,task_score,delivered"
    rows = [r.split(",") for r in lines[1:]]
    assert [(r[0], r[1]) for r in rows] == [(h[0], str(k)) for h in history for k in range(3)]
    for i, h in enumerate(history):
        scores = [float(r[2]) for r in rows[3 * i: 3 * i + 3]]
        assert sum(scores) / 3 == pytest.approx(float(h[1]), abs=1e-6)
    assert len({r[2] for r in rows[:3]}) > 1  # the arenas differ, so a mix-up would show
    evo = json.loads((out / "summary.json").read_text())["evolution"]
    assert [(float(r[2]), float(r[3])) for r in rows[-3:]] == [(a["task_score"], a["delivered"]) for a in evo["arenas"]]
    # Each arena judged at the end, and the run by the mean of its arenas.
    scores = [a["task_score"] for a in evo["arenas"]]
    assert [a["arena"] for a in evo["arenas"]] == [0, 1, 2] and all(0 <= s <= 100 for s in scores)
    assert [a["learning_success"] for a in evo["arenas"]] == [s > 5.0 for s in scores]
    assert evo["task_score"] == pytest.approx(sum(scores) / 3) == pytest.approx(float(history[-1][1]), abs=1e-6)
    assert evo["learning_success"] == (evo["task_score"] > 5)
    # The weight delivered rides along: per arena, and its mean.
    moved = [a["delivered"] for a in evo["arenas"]]
    assert all(0 <= v <= 100 for v in moved) and evo["delivered"] == pytest.approx(sum(moved) / 3)
    assert [a["delivered_success"] for a in evo["arenas"]] == [v > 5.0 for v in moved]
    # One arena: history.csv says it all, and no arena_history.csv is written.
    one = tmp_path / "one"
    p.write_text(tiny(steps=5, test_runs=1))
    assert main(["run", str(p), "-o", str(one)]) == 0
    assert not (one / "arena_history.csv").exists()


def test_a_learning_trial_succeeds_above_five_percent():
    from gebt.experiments.protocol import learning_summary

    got = learning_summary({"task_score": 5.5, "arena_task_scores": [5.0, 6.0]})
    assert got == {"task_score": 5.5, "learning_success": True,
                   "arenas": [{"arena": 0, "task_score": 5.0, "learning_success": False},
                              {"arena": 1, "task_score": 6.0, "learning_success": True}]}
    assert learning_summary({"task_score": 5.0})["arenas"] == [{"arena": 0, "task_score": 5.0, "learning_success": False}]
    # With the weight delivered so far (the BeTr-GEESE scripts' measure), beside each score.
    got = learning_summary({"task_score": 1.0, "arena_task_scores": [0.0, 2.0], "delivered": 5.5,
                            "arena_delivered": [4.0, 7.0]})
    assert got["delivered"] == 5.5 and got["delivered_success"] is True and got["learning_success"] is False
    assert [(a["delivered"], a["delivered_success"], a["learning_success"]) for a in got["arenas"]] == [
        (4.0, False, False), (7.0, True, False)]


def test_sampled_trees_combined_under_a_parallel_root(tmp_path, monkeypatch):
    # sampling.combine: parallel gives every test agent all of an arena's sampled trees under
    # one Parallel root, in its own shuffled order, drawn from the seed and the arena. With one
    # sampled tree (method best) that is the tree itself: the evolved team's test scores are
    # those of dealing it out.
    from gebt.config import config_from_dict, load_config
    from gebt.experiments.protocol import parallel_trees

    cfg = config_from_dict({"task": "foraging"}, ["test.agents=6", "seed=3"])
    trees = [{"type": "action", "behavior": "Explore", "object": None, "invert": False, "id": i} for i in range(4)]
    got = parallel_trees(cfg, trees, arena=0)
    assert len(got) == 6 and all(t["type"] == "parallel" for t in got)
    orders = [tuple(c["id"] for c in t["children"]) for t in got]
    assert all(sorted(o) == [0, 1, 2, 3] for o in orders) and len(set(orders)) > 1
    assert [tuple(c["id"] for c in t["children"]) for t in parallel_trees(cfg, trees, arena=0)] == orders
    assert [tuple(c["id"] for c in t["children"]) for t in parallel_trees(cfg, trees, arena=1)] != orders

    import gebt.experiments.protocol as protocol

    calls = []
    real = protocol.simulate

    def spy(cfg, tree, **kw):
        calls.append((kw.get("trees"), kw.get("parallel_slots", 0)))
        return real(cfg, tree, **kw)

    monkeypatch.setattr(protocol, "simulate", spy)
    p = tmp_path / "parallel.yaml"
    p.write_text(tiny(tail="sampling: {method: best, combine: parallel}\n"))
    assert main(["run", str(p), "-o", str(tmp_path / "parallel")]) == 0
    evolved = calls[0]  # the arena's sampled tree; then the hand-coded team
    assert evolved[1] == 1 and len(evolved[0]) == 100  # one Parallel per test agent (agents.count)
    assert all(t["type"] == "parallel" and len(t["children"]) == 1 for t in evolved[0])
    # A Parallel over one tree runs as the tree itself (tests/test_tasks.py), so the evolved
    # team's scores are those of the sampled tree dealt out, tested here in the same worlds.
    from gebt.experiments.protocol import seed_for_tests
    from gebt.sim.simulate import simulate

    sampled = json.loads((tmp_path / "parallel" / "sampled" / "arena000_rank000.json").read_text())["tree"]
    cfg = load_config(p)
    dealt = simulate(cfg, None, trees=[sampled], seed=seed_for_tests(cfg))
    rows = [line.split(",") for line in (tmp_path / "parallel" / "test_scores.csv").read_text().splitlines()[1:]]
    finals = [float(r[4]) for r in rows if r[0] == "evolved" and int(r[3]) == cfg.test.steps]
    assert finals == [r["final_score"] for r in dealt["runs"]]


def test_meta_records_the_revision_the_run_started_with(tmp_path, monkeypatch):
    # A checkout may move while a long run goes on: the revision is the one read at the start.
    import gebt.experiments.protocol as protocol
    import gebt.provenance as provenance

    checkout = {"rev": "at-start"}
    monkeypatch.setattr(provenance, "git_revision", lambda: checkout["rev"])
    run_all = protocol.run_all

    def moving(*args, **kw):  # the checkout moves while the run goes on
        out = run_all(*args, **kw)
        checkout["rev"] = "later"
        return out

    monkeypatch.setattr(protocol, "run_all", moving)
    p = tmp_path / "tiny.yaml"
    p.write_text(tiny(steps=10, test_runs=1))
    assert main(["run", str(p), "-o", str(tmp_path / "run"), "--no-plots"]) == 0
    assert json.loads((tmp_path / "run" / "meta.json").read_text())["git"] == "at-start"
