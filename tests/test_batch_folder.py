"""A batch folder holds one batch: resumes check their config, and an OS lock keeps a second
batch out (issue 16, items 1 and 2)."""

import os
import signal
import subprocess
import sys
import time

import pytest

from gebt.cli import main
from gebt.experiments.batch import LOCK, first_difference
from tests._tiny import tiny

TINY = tiny(steps="STEPS", tail="sweep:\n  ge.genome_selection: [diversity, random]\n")


def _config(tmp_path, steps=20):
    p = tmp_path / f"tiny{steps}.yaml"
    p.write_text(TINY.replace("STEPS", str(steps)))
    return p


def _done_times(root):
    return {str(p.parent.relative_to(root)): p.stat().st_mtime_ns for p in root.rglob("DONE")}


def test_first_difference_names_the_dotted_key_and_ignores_threads():
    old = {"seed": 1, "threads": 1, "evolution": {"steps": 20, "agents": 12}, "ge": {"grammar": "sf"}}
    assert first_difference(old, {**old, "threads": 2}) is None
    new = {**old, "evolution": {"steps": 21, "agents": 13}}
    assert first_difference(old, new) == ("evolution.steps", 20, 21)
    assert first_difference(old, {**old, "ge": {}}) == ("ge.grammar", "sf", "<absent>")
    assert first_difference({"seed": 1}, {"seed": 1, "arch": "cuda"}) == ("arch", "<absent>", "cuda")
    assert first_difference({"seed": 1}, {"seed": 1, "arch": "cpu"}) is None  # absent, and at its default


def test_a_resume_with_a_changed_config_stops_before_running_anything(tmp_path, capsys):
    out = tmp_path / "b"
    assert main(["batch", str(_config(tmp_path)), "--workers", "2", "-o", str(out)]) == 0
    first = _done_times(out)
    assert len(first) == 2
    capsys.readouterr()
    # Another thread count is provenance, not a change: nothing runs again.
    assert main(["batch", str(_config(tmp_path)), "--workers", "1", "--threads", "2", "-o", str(out)]) == 0
    assert "0 run(s) done now" in capsys.readouterr().out and _done_times(out) == first
    # A changed key: exit 2, one line naming a run folder and the key, and nothing ran.
    changed = _config(tmp_path, steps=30)
    assert main(["batch", str(changed), "--workers", "2", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "evolution.steps" in err[0] and "20" in err[0] and "30" in err[0]
    assert str(out / "runs") in err[0] and "--rerun-changed" in err[0]
    assert _done_times(out) == first
    # The same through --set.
    assert main(["batch", str(_config(tmp_path)), "--workers", "2", "-o", str(out),
                 "--set", "test.runs=3"]) == 2
    assert "test.runs" in capsys.readouterr().err
    # --rerun-changed redoes exactly the changed runs: here both, with the new config.
    assert main(["batch", str(changed), "--workers", "2", "-o", str(out), "--rerun-changed"]) == 0
    assert "2 run(s) done now" in capsys.readouterr().out
    after = _done_times(out)
    assert sorted(after) == sorted(first) and all(after[k] != first[k] for k in first)
    for rel in after:
        assert "steps: 30" in (out / rel / "config.yaml").read_text()
    # And now the folder agrees with the changed config.
    assert main(["batch", str(changed), "--workers", "2", "-o", str(out)]) == 0
    assert _done_times(out) == after


def test_rerun_changed_leaves_unchanged_runs_alone(tmp_path, capsys):
    out = tmp_path / "b"
    cfg = _config(tmp_path)
    assert main(["batch", str(cfg), "--workers", "2", "-o", str(out)]) == 0
    first = _done_times(out)
    # A sweep point's own key changes for one point only: the random point's selection.
    cfg.write_text(cfg.read_text().replace("[diversity, random]", "[diversity, simplified]"))
    assert main(["batch", str(cfg), "--workers", "2", "-o", str(out), "--rerun-changed"]) == 0
    after = _done_times(out)
    kept = "runs/ge.genome_selection=diversity/seed-5"
    assert after[kept] == first[kept] and "runs/ge.genome_selection=simplified/seed-5" in after


HOLD = """
import sys, time, pathlib
from gebt.experiments.batch import folder_lock
with folder_lock(pathlib.Path(sys.argv[1])):
    print("held", flush=True)
    time.sleep(120)
"""


def _holder(out):
    out.mkdir(parents=True, exist_ok=True)
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(out)], stdout=subprocess.PIPE, text=True,
                            start_new_session=True)
    assert proc.stdout.readline().strip() == "held"
    return proc


def test_a_second_batch_on_a_held_folder_exits_2_naming_the_holder(tmp_path):
    out = tmp_path / "b"
    holder = _holder(out)
    try:
        cmd = [sys.executable, "-m", "gebt", "batch", str(_config(tmp_path)), "--workers", "1", "-o", str(out)]
        t0 = time.time()
        second = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        assert second.returncode == 2 and time.time() - t0 < 60
        lines = second.stderr.strip().splitlines()
        assert len(lines) == 1 and f"pid {holder.pid}" in lines[0] and "Traceback" not in second.stderr
        assert not (out / "runs").exists()  # it ran nothing
    finally:
        os.killpg(holder.pid, signal.SIGKILL)
        holder.wait()
    # The killed holder's lock died with it: the folder is free again.
    assert main(["batch", str(_config(tmp_path)), "--workers", "2", "-o", str(out)]) == 0
    assert len(_done_times(out)) == 2 and (out / LOCK).read_text().strip() == str(os.getpid())


@pytest.mark.parametrize("flag", ["--rerun-changed"])
def test_the_flag_is_in_the_help(flag, capsys):
    with pytest.raises(SystemExit):
        main(["batch", "--help"])
    assert flag in capsys.readouterr().out


def test_list_and_job_index_run_exactly_one_job_each(tmp_path, capsys):
    cfg = _config(tmp_path)
    out = tmp_path / "b"
    assert main(["batch", str(cfg), "--runs", "2", "--list", "-o", str(out)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [ln.split("\t")[0] for ln in lines] == ["0", "1", "2", "3"] and not out.exists()
    listed = [ln.split("\t")[3] for ln in lines]
    assert listed == [str(out / "runs" / f"ge.genome_selection={s}" / f"seed-{n}")
                      for s in ("diversity", "random") for n in (5, 6)]
    # One seed a point from here on: jobs 0 (diversity) and 1 (random).
    assert main(["batch", str(cfg), "--job-index", "1", "-o", str(out)]) == 0
    assert sorted(_done_times(out)) == ["runs/ge.genome_selection=random/seed-5"]
    assert main(["batch", str(cfg), "--job-index", "1", "-o", str(out)]) == 0
    assert "finished before" in capsys.readouterr().out
    assert main(["batch", str(cfg), "--job-index", "2", "-o", str(out)]) == 2
    assert "jobs 0-1" in capsys.readouterr().err
    # The indexed run is the run the whole batch would make: the whole batch takes it as
    # finished (a resume refuses a finished run whose config it would not run now; the
    # bytes of a config's run are the same in any process, tests/test_golden.py), leaves it
    # alone and runs the other job only.
    before = _done_times(out)
    assert main(["batch", str(cfg), "--workers", "2", "-o", str(out)]) == 0
    after = _done_times(out)
    assert sorted(after) == sorted(f"runs/ge.genome_selection={s}/seed-5" for s in ("diversity", "random"))
    assert after["runs/ge.genome_selection=random/seed-5"] == before["runs/ge.genome_selection=random/seed-5"]


def test_kernel_caches_live_under_gebt_kernel_cache_else_in_the_batch_folder(tmp_path, monkeypatch):
    from gebt.config import default_config, to_dict
    from gebt.experiments.batch import KERNEL_CACHE_ENV, batch_jobs

    base = to_dict(default_config("foraging"))
    monkeypatch.delenv(KERNEL_CACHE_ENV, raising=False)
    jobs, _ = batch_jobs(base, None, 2, tmp_path / "b")
    assert [(j.cache_root, j.cache_shared) for j in jobs] == [(str(tmp_path / "b" / ".ticache"), False)] * 2
    monkeypatch.setenv(KERNEL_CACHE_ENV, str(tmp_path / "kept"))
    jobs, _ = batch_jobs(base, None, 2, tmp_path / "b")
    assert [(j.cache_root, j.cache_shared) for j in jobs] == [(str(tmp_path / "kept"), True)] * 2


def test_the_jobs_of_one_dask_worker_share_its_kernel_cache(tmp_path, monkeypatch):
    # run_job_process (a Dask worker's side) names the worker for the job's process, and the
    # job (execute) compiles into <root>/<that name>; a local pool's slot comes first.
    import dataclasses
    import socket

    from gebt.experiments import batch, protocol
    from gebt.sim import runtime

    seen = {}

    class FakeProcess:
        def __init__(self, cmd, preexec_fn=None, env=None):
            seen["env"] = env

        def wait(self, timeout=None):
            return 0

    monkeypatch.setattr(subprocess, "Popen", FakeProcess)
    job = batch.Job(config={}, overrides=(), seed=1, out=str(tmp_path / "runs" / "seed-1"), point="",
                    cache_root=str(tmp_path / "kc"))
    batch.run_job_process(job)  # outside a Dask worker: named by host and pid
    slot = seen["env"]["GEBT_KERNEL_CACHE_SLOT"]
    assert slot == f"{socket.gethostname()}-pid{os.getpid()}"

    class Worker:  # inside one: by host and worker name (a LocalCluster's are 0, 1, ...)
        name = "tcp://127.0.0.1:4242"

    import distributed

    monkeypatch.setattr(distributed, "get_worker", lambda: Worker)
    batch.run_job_process(job)
    assert seen["env"]["GEBT_KERNEL_CACHE_SLOT"] == f"{socket.gethostname()}-tcp___127.0.0.1_4242"

    caches = []
    monkeypatch.setattr(runtime, "set_offline_cache", lambda path: caches.append(str(path)))
    monkeypatch.setattr(runtime, "init_taichi", lambda *a, **k: None)
    monkeypatch.setattr(protocol, "run_protocol", lambda cfg, out, progress=False, checkpoint_minutes=None: {})
    from gebt.config import default_config, to_dict

    job = batch.Job(config=to_dict(default_config("foraging")), overrides=(), seed=1,
                    out=str(tmp_path / "runs" / "seed-2"), point="", cache_root=str(tmp_path / "kc"))
    monkeypatch.setenv("GEBT_KERNEL_CACHE_SLOT", slot)
    batch.execute(job)
    batch.execute(job, slot=1)
    monkeypatch.delenv("GEBT_KERNEL_CACHE_SLOT")
    batch.execute(job)
    batch.execute(dataclasses.replace(job, cache_shared=True), slot=1)  # GEBT_KERNEL_CACHE: the root itself
    assert caches == [str(tmp_path / "kc" / slot), str(tmp_path / "kc" / "slot1"),
                      str(tmp_path / "kc" / f"pid{os.getpid()}"), str(tmp_path / "kc")]


def test_a_key_newer_than_a_finished_run_is_no_change_at_its_default():
    # A run folder written before a key existed lacks it. At the key's schema default the
    # resumed config runs what that run ran (no change); set otherwise, it is a change.
    from gebt.config import config_from_dict, to_dict
    from gebt.experiments.batch import first_difference

    new = to_dict(config_from_dict({"task": "foraging"}))
    old = {k: (dict(v) if isinstance(v, dict) else v) for k, v in new.items()}
    del old["fitness"]["progress_weight"], old["sampling"]["rank"]
    assert first_difference(old, new) is None
    changed = to_dict(config_from_dict({"task": "foraging"}, ["sampling.rank=task"]))
    assert first_difference(old, changed) == ("sampling.rank", "<absent>", "task")
    # A key the new config lacks, or a changed value, is a change as before.
    assert first_difference(new, old) == ("fitness.progress_weight", 0.0, "<absent>")
    assert first_difference(old, to_dict(config_from_dict({"task": "foraging"}, ["fitness.beta=0.5"])))[0] == "fitness.beta"
