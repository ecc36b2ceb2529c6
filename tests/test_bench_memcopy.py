"""`gebt bench world` and `gebt bench evolve` report each step against a memory-copy pass over
the same state, timed in the same run (issue 18, item 3)."""

import json

import pytest

from gebt.cli import main


def _rows(capsys, args):
    assert main(args) == 0
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def test_bench_world_reports_its_step_against_a_copy_of_the_world_state(ti_cpu, capsys):
    rows = _rows(capsys, ["bench", "world", "--agents", "100,200", "--steps", "3", "--warmup", "1", "--repeats", "1",
                          "--json"])
    assert [r["agents"] for r in rows] == [100, 200]
    for r in rows:
        assert r["memcopy_s"] > 0 and r["state_bytes"] > 100 * r["agents"]  # at least 100 B an agent
        assert r["step_over_memcopy"] == pytest.approx(r["agents"] / r["agent_steps_per_s"] / r["memcopy_s"])
    assert rows[1]["state_bytes"] > rows[0]["state_bytes"]


def test_bench_evolve_reports_its_step_against_a_copy_of_the_evolution_state(ti_cpu, capsys):
    (r,) = _rows(capsys, ["bench", "evolve", "--agents", "100", "--blocks", "1", "--json"])
    assert r["agents"] == 100 and r["memcopy_s"] > 0
    assert r["state_bytes"] == pytest.approx(r["bytes_per_agent"] * r["agents"])
    assert r["step_over_memcopy"] == pytest.approx(r["agents"] / r["agent_steps_per_s"] / r["memcopy_s"])
