"""meta.json says how and where a run was computed (issue 19, item 3)."""

import json
import os
import platform
import subprocess
import sys

from gebt.config import config_from_dict
from gebt.provenance import machine, overrides
from tests._tiny import tiny

TINY = tiny(stall=False)


def test_overrides_are_the_keys_away_from_the_task_and_preset_defaults():
    cfg = config_from_dict({"task": "transport", "preset": "paper"},
                           ["evolution.steps=123", "compat.truncate_positions=true", "seed=9", "threads=2"])
    assert overrides(cfg) == {"evolution.steps": 123, "compat.truncate_positions": True}
    # A preset's own values are defaults, not overrides.
    assert overrides(config_from_dict({"task": "foraging", "preset": "geese2019"})) == {}


def test_machine_names_the_cpu_and_its_cores():
    m = machine("cpu")
    assert m["cores"] == os.cpu_count() and m["cpu"] and m["host"] and "gpu" not in m
    assert "gpu" in machine("cuda")  # None where there is no NVIDIA GPU
    # What the JIT tunes its code for, read from LLVM and the kernel, not made up: every x86-64
    # CPU this runs on has SSE4.2, and LLVM names a real model (never its fallback "generic").
    target = m["cpu_target"]
    if platform.machine() == "x86_64":
        assert "sse4_2" in target["vector"] and target["llvm"] not in (None, "", "generic")
    assert set(target["vector"]) <= {"sse4_2", "avx", "avx2", "fma", "avx512f", "avx512vl", "avx512bw", "avx512dq"}


def test_a_batch_run_records_the_batch_command_its_overrides_and_the_machine(tmp_path):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(TINY)
    out = tmp_path / "b"
    cmd = [sys.executable, "-m", "gebt", "batch", str(cfg), "--workers", "1", "-o", str(out),
           "--set", "ge.stall_steps=7"]
    subprocess.run(cmd, check=True, capture_output=True, timeout=600)
    (meta_path,) = out.rglob("meta.json")
    meta = json.loads(meta_path.read_text())
    assert meta["command"].startswith("gebt batch ") and "--set ge.stall_steps=7" in meta["command"]
    assert meta["overrides"] == {"ge.stall_steps": 7, "world.size": [60, 60], "evolution.steps": 20,
                                 "evolution.agents": 12, "test.steps": 20, "test.runs": 2, "record_every": 10}
    assert meta["machine"]["cores"] == os.cpu_count() and meta["machine"]["cpu"]
