"""A real Dask scheduler and workers on 127.0.0.1 (issue 16 item 5, issue 19 item 2): a batch
through --dask ADDRESS, a worker killed with SIGKILL mid-batch, a failing run reported while
the others finish, and a per-job timeout. Every process is bounded in time and cleaned up."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

from gebt.cli import main
from tests._tiny import tiny

DASK = shutil.which("dask") or pytest.fail("the dask CLI is part of the dev extra")

def _start(cmd, log):
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and two single-threaded workers without nannies (a killed worker stays dead),
    shared by the tests of this module; the test that kills a worker runs last."""
    tmp_path = tmp_path_factory.mktemp("dask")
    sched_file = tmp_path / "scheduler.json"
    log = open(tmp_path / "dask.log", "w")
    env_cmd = [DASK]
    procs = [_start([*env_cmd, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                     "--scheduler-file", str(sched_file)], log)]
    deadline = time.time() + 60
    while not sched_file.exists() and time.time() < deadline:
        time.sleep(0.2)
    address = json.loads(sched_file.read_text())["address"]
    workers = [_start([*env_cmd, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                       "--host", "127.0.0.1", "--name", f"w{i}"], log) for i in range(2)]
    procs += workers
    from distributed import Client

    with Client(address, timeout=30) as c:
        c.wait_for_workers(2, timeout=60)
    try:
        yield address, workers
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=30)
        log.close()


def _cfg(tmp_path, steps=20, seeds=4):
    p = tmp_path / f"tiny{steps}.yaml"
    p.write_text(tiny(steps=steps, tail=f"sweep:\n  seed: {list(range(1, seeds + 1))}\n"))
    return p


def _folders(out):
    return sorted(str(p.relative_to(out)) for p in (out / "runs").glob("*/seed-*") if p.is_dir())


def test_a_failing_run_is_reported_and_the_others_finish(tmp_path, cluster, capsys):
    address, _ = cluster
    out = tmp_path / "b"
    blocked = out / "runs" / "seed=2" / "seed-2"
    blocked.parent.mkdir(parents=True)
    blocked.write_text("a file where the run folder should be")  # the run cannot write its folder
    cfg = tmp_path / "two.yaml"
    cfg.write_text(tiny(tail="sweep:\n  seed: [1, 2]\n"))
    assert main(["batch", str(cfg), "--dask", address, "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert f"run {blocked} failed" in err
    assert sorted(p.parent.name for p in out.rglob("DONE")) == ["seed-1"]


def test_a_run_past_its_time_is_killed_retried_and_reported(tmp_path, cluster, capsys):
    address, _ = cluster
    out = tmp_path / "b"
    t0 = time.time()
    assert main(["batch", str(_cfg(tmp_path, steps=100000)), "--dask", address, "-o", str(out),
                 "--job-timeout", "3", "--retries", "1"]) == 1
    assert time.time() - t0 < 120
    err = capsys.readouterr().err
    assert err.count("time limit") >= 4 and not list(out.rglob("DONE"))


def test_a_batch_survives_a_worker_killed_mid_batch(tmp_path, cluster):
    address, workers = cluster
    out = tmp_path / "b"
    # Three runs on two workers: one is in flight on the killed worker, and the other runs it again.
    cmd = [sys.executable, "-m", "gebt", "batch", str(_cfg(tmp_path, steps=150, seeds=3)), "--dask", address, "-o",
           str(out)]
    batch = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        # Kill a worker while it runs a job: once a run folder exists and is not finished.
        deadline = time.time() + 240
        while time.time() < deadline and not any((p / "meta.json").exists() is False and p.is_dir()
                                                 for p in (out / "runs").glob("*/seed-*")):
            time.sleep(0.1)
        os.kill(workers[0].pid, signal.SIGKILL)
        stdout, stderr = batch.communicate(timeout=600)
    finally:
        if batch.poll() is None:
            os.killpg(batch.pid, signal.SIGKILL)
    assert batch.returncode == 0, stderr
    assert _folders(out) == [f"runs/seed={s}/seed-{s}" for s in (1, 2, 3)]
    for f in _folders(out):
        assert (out / f / "DONE").exists() and (out / f / "test_scores.csv").exists()
    assert not list(out.rglob(".*.*.tmp*")) and not [p for p in out.rglob(".*") if p.name.startswith((".test", ".hist"))]
    # (That a Dask batch gives the local pool's results file by file: tests/test_experiment.py.)
