"""``gebt bench paper``: a timed batch + plot from an empty folder, compared with a reference."""

import json
import pathlib

from gebt.cli import main
from tests._tiny import tiny


def _config(tmp_path):
    p = tmp_path / "tiny.yaml"
    p.write_text(tiny(steps=20, tail="sweep:\n  ge.genome_selection: [diversity, random]\n"))
    return p


def test_the_paper_bench_times_each_repeat_and_finds_a_changed_file(tmp_path, capsys):
    cfg, out = _config(tmp_path), tmp_path / "bench"
    args = ["bench", "paper", "--config", str(cfg), "-o", str(out), "--repeats", "2", "--workers", "1", "--keep", "--json"]
    assert main(args) == 0
    doc = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    rows = doc["repeats"]
    assert [r["repeat"] for r in rows] == [1, 2]
    for r in rows:
        assert 0 < r["batch_s"] and 0 < r["plot_s"]
        assert abs(r["total_s"] - (r["batch_s"] + r["plot_s"])) < 1e-9
    totals = sorted(r["total_s"] for r in rows)
    assert doc["median_total_s"] == (totals[0] + totals[1]) / 2
    for k in (1, 2):  # every repetition made a finished batch and its figures from nothing
        runs = sorted((out / f"repeat-{k}" / "runs").glob("*/seed-*/DONE"))
        assert len(runs) == 2
        assert (out / f"repeat-{k}" / "figures" / "summary.csv").exists()

    # Against the first repetition as the reference: the same batch again is identical ...
    ref = out / "repeat-1"
    assert main(["bench", "paper", "--config", str(cfg), "-o", str(tmp_path / "again"), "--repeats", "1",
                 "--workers", "1", "--reference", str(ref), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert doc["repeats"][0]["differences"] == [] and doc["repeats"][0]["identical_files"] == 4
    # ... and one byte changed in the reference is found, named, and fails the command.
    scores = sorted(ref.glob("runs/*/seed-*/test_scores.csv"))[0]
    scores.write_bytes(scores.read_bytes() + b"\n")
    assert main(["bench", "paper", "--config", str(cfg), "-o", str(tmp_path / "again"), "--repeats", "1",
                 "--workers", "1", "--reference", str(ref)]) == 1
    text = capsys.readouterr().out
    rel = pathlib.Path(scores).parent.relative_to(ref).as_posix()
    assert f"{rel}/test_scores.csv: differs" in text
    assert "3, 1 differ" in text
