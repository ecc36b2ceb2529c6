"""Job targets for the batch's crash handling (run in spawned processes, so module level)."""

import os
import pathlib
import signal


def _finish(job):
    out = pathlib.Path(job.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "DONE").write_text("")


def _log(log):
    pathlib.Path(log).parent.mkdir(parents=True, exist_ok=True)
    pathlib.Path(log).write_text("stacks\n")  # as gebt.experiments.batch._child's faulthandler file


def crash_once(job, slot=None, log=None):
    _log(log)
    marker = pathlib.Path(job.out).parent / f"{pathlib.Path(job.out).name}.crashed"
    if not marker.exists():
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text("")
        os.kill(os.getpid(), signal.SIGSEGV)
    _finish(job)


def always_crash(job, slot=None, log=None):
    _log(log)
    os.kill(os.getpid(), signal.SIGSEGV)
