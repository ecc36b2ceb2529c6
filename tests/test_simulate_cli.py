"""``gebt simulate``: fixed-tree test runs from the command line, and its JSON shape."""

import json
import os
import pathlib
import subprocess
import sys

import pytest

from gebt.cli import main
from gebt.tasks import handcoded_tree

ROOT = pathlib.Path(__file__).resolve().parents[1]
FORAGING = str(ROOT / "configs" / "foraging.yaml")


def test_json_output_is_one_clean_object():
    # A fresh process: Taichi's banner and init line must not reach stdout.
    env = dict(os.environ, TI_SKIP_VERSION_CHECK="ON")
    env.pop("ENABLE_TAICHI_HEADER_PRINT", None)
    proc = subprocess.run(
        [sys.executable, "-m", "gebt", "simulate", FORAGING, "--bt", "handcoded", "--runs", "2", "--steps", "300",
         "--threads", "2", "--json"],
        capture_output=True, text=True, cwd=ROOT, env=env, timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout)  # the whole of stdout is the object
    assert set(out) == {"runs", "steps_per_s"} and out["steps_per_s"] > 0
    assert len(out["runs"]) == 2
    for run in out["runs"]:
        assert set(run) == {"final_score", "scores"}
        assert len(run["scores"]) == 3 and run["final_score"] == run["scores"][-1]
        assert 0 <= run["scores"][0] <= run["scores"][-1] <= 100


def _simulate(capsys, *argv):
    code = main(["simulate", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_tree_file_seed_and_overrides(ti_cpu, capsys, tmp_path):
    tree = tmp_path / "tree.json"
    tree.write_text(json.dumps(handcoded_tree("foraging")))
    args = [FORAGING, "--runs", "2", "--steps", "200", "--json"]
    code, out, _ = _simulate(capsys, *args, "--bt", str(tree))
    assert code == 0
    from_file = json.loads(out)
    code, out, _ = _simulate(capsys, *args, "--bt", "handcoded")
    assert [r["scores"] for r in json.loads(out)["runs"]] == [r["scores"] for r in from_file["runs"]]
    # A run folder's sampled tree file (the tree with its fitness and genome) runs as its tree.
    sampled = tmp_path / "arena000_rank000.json"
    sampled.write_text(json.dumps({"tree": handcoded_tree("foraging"), "fitness": 1.5, "genome": [1, 2]}))
    code, out, _ = _simulate(capsys, *args, "--bt", str(sampled))
    assert code == 0 and json.loads(out)["runs"] == from_file["runs"]
    code, out, _ = _simulate(capsys, *args, "--bt", "handcoded", "--seed", "5")
    assert [r["scores"] for r in json.loads(out)["runs"]] != [r["scores"] for r in from_file["runs"]]
    code, out, _ = _simulate(capsys, *args, "--bt", "handcoded", "--set", "record_every=50")
    assert [len(r["scores"]) for r in json.loads(out)["runs"]] == [4, 4]
    code, out, _ = _simulate(capsys, FORAGING, "--runs", "2", "--steps", "200", "--bt", "handcoded")
    assert code == 0 and "final score: median" in out and out.count("run ") == 2


@pytest.mark.parametrize(
    "extra,needle",
    [
        (["--bt", "missing.json"], "tree file not found: missing.json"),
        (["--bt", "handcoded", "--runs", "0"], "test.runs: 0 is out of range"),
        (["--bt", "handcoded", "--set", "world.sise=2"], "unknown key 'world.sise' (did you mean 'world.size'?)"),
        (["--bt", "handcoded", "--set", "nokey"], "expected dotted.key=value"),
    ],
)
def test_user_errors_exit_2_with_one_line(capsys, extra, needle):
    code, out, err = _simulate(capsys, FORAGING, *extra)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and needle in err


def test_a_bad_tree_file_is_a_user_error(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"type": "selector", "children": [{"type": "action", "behavior": "Fly"}]}')
    code, _, err = _simulate(capsys, FORAGING, "--bt", str(bad))
    assert code == 2 and "bad.json" in err and "Fly" in err
    bad.write_text("{not json")
    code, _, err = _simulate(capsys, FORAGING, "--bt", str(bad))
    assert code == 2 and "not valid JSON" in err


def test_simulate_runs_a_parallel_tree_file(tmp_path, capsys, ti_cpu):
    # A tree file whose root is a Parallel (over the hand-coded tree): the test world keeps
    # its child's state without being asked, and the runs are the hand-coded tree's own.
    import json

    from gebt.cli import main
    from gebt.tasks import handcoded_tree

    hc = handcoded_tree("foraging")
    path = tmp_path / "par.json"
    path.write_text(json.dumps({"type": "parallel", "children": [hc]}))
    base = ["simulate", "configs/foraging.yaml", "--runs", "2", "--steps", "200", "--json", "--set", "test.agents=20"]
    assert main(base + ["--bt", str(path)]) == 0
    par = json.loads(capsys.readouterr().out)
    assert main(base + ["--bt", "handcoded"]) == 0
    alone = json.loads(capsys.readouterr().out)
    assert [r["scores"] for r in par["runs"]] == [r["scores"] for r in alone["runs"]]
