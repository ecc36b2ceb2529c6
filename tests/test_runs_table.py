"""runs.csv and to_frame: a batch's tables, loaded in one line (issue 19, item 1)."""

import csv
import json

import numpy as np
import pandas as pd  # in the dev extra
import pytest

from gebt.analysis.results import to_frame
from gebt.cli import main
from tests._tiny import tiny

TINY = tiny(test_runs=3, tail="""sweep:
  - name: g
    set: {ge.stall_steps: 6}
    vary:
      ge.genome_selection: [diversity, random]
      compat: {clean: {}, trunc: {truncate_positions: true}}
""")


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs_table")
    cfg = root / "tiny.yaml"
    cfg.write_text(TINY)
    out = root / "b"
    assert main(["batch", str(cfg), "--workers", "2", "-o", str(out)]) == 0
    return out


def _finals(run_dir, team):
    rows = list(csv.DictReader(open(run_dir / "test_scores.csv")))
    last = max(int(r["step"]) for r in rows)
    return np.array([float(r["score"]) for r in rows if r["team"] == team and int(r["step"]) == last])


def test_runs_csv_has_a_row_per_run_with_the_swept_keys_as_columns(batch):
    rows = list(csv.DictReader(open(batch / "runs.csv")))
    assert len(rows) == 4
    head = list(rows[0])
    assert head[:4] == ["point", "ge.stall_steps", "ge.genome_selection", "compat"] and "seed" in head
    got = {(r["ge.genome_selection"], r["compat"]) for r in rows}
    assert got == {(s, c) for s in ("diversity", "random") for c in ("clean", "trunc")}
    for r in rows:
        assert r["ge.stall_steps"] == "6" and r["seed"] == "5" and r["taichi_version"] == "1.7.4"
        run = batch / r["path"]
        assert run.name == "seed-5" and run.parent.name == r["point"]
        for team in ("evolved", "handcoded"):
            f = _finals(run, team)
            q1, med, q3 = np.percentile(f, [25, 50, 75])
            assert float(r[f"{team}_median"]) == pytest.approx(med)
            assert float(r[f"{team}_q1"]) == pytest.approx(q1) and float(r[f"{team}_q3"]) == pytest.approx(q3)
            assert int(r[f"{team}_n"]) == len(f)
        assert float(r["evolution_s"]) > 0 and float(r["test_s"]) > 0
        evo = json.loads((run / "summary.json").read_text())["evolution"]
        assert float(r["evolution_task_score"]) == evo["task_score"] and r["learning_trials"] == "1"
        assert r["learning_successes"] == str(int(evo["arenas"][0]["learning_success"]))


def test_to_frame_gives_typed_tables(batch):
    runs = to_frame(batch)
    assert len(runs) == 4 and runs["seed"].dtype == np.int64 and runs["evolved_median"].dtype == np.float64
    assert runs["ge.stall_steps"].dtype == np.int64 and isinstance(runs["point"].dtype, pd.CategoricalDtype)
    scores = to_frame(batch, "test_scores")
    assert list(scores.columns[:3]) == ["point", "ge.stall_steps", "ge.genome_selection"]
    assert scores["step"].dtype == np.int64 and scores["score"].dtype == np.float64
    assert set(scores["team"].cat.categories) == {"evolved", "handcoded"}
    # Every record of every run: 4 runs x 2 teams x 3 test runs x 2 records.
    assert len(scores) == 4 * 2 * 3 * 2
    last = scores[scores.step == scores.step.max()]
    med = last[last.team == "evolved"].groupby(["ge.genome_selection", "compat"], observed=True)["score"].median()
    for _, r in runs.iterrows():
        assert med[(r["ge.genome_selection"], r["compat"])] == pytest.approx(r["evolved_median"])
    history = to_frame(batch, "history")
    assert history["genetic_steps"].dtype == np.int64 and len(history) == 4 * 3  # steps 0, 10, 20
    with pytest.raises(ValueError, match="runs, test_scores, history"):
        to_frame(batch, "nope")


@pytest.mark.parametrize("fmt, magic", [("pdf", b"%PDF"), ("svg", b"<?xml")])
def test_plot_writes_the_chosen_format(batch, tmp_path, capsys, fmt, magic):
    out = tmp_path / fmt
    assert main(["plot", str(batch), "--format", fmt, "-o", str(out)]) == 0
    figures = sorted(out.rglob(f"*.{fmt}"))
    assert figures and not list(out.rglob("*.png"))
    assert (out / f"g.{fmt}") in figures and len(list(out.rglob(f"best_tree.{fmt}"))) == 4
    assert all(p.read_bytes().startswith(magic) for p in figures)
