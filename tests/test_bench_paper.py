"""``gebt bench paper``: a timed batch + plot from an empty folder, compared with a reference.

Two ``gebt bench paper`` calls of a one-run batch (each batch is a fresh ``gebt batch`` and
``gebt plot`` process pair, the suite's costliest kind of call): the first makes the
reference, the second repeats it twice against a copy of it with one byte changed.
"""

import json
import shutil

from gebt.analysis.diff import diff_folders
from gebt.cli import main
from tests._tiny import tiny


def test_the_paper_bench_times_each_repeat_and_finds_a_changed_file(tmp_path, capsys):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(tiny(steps=20))
    first = tmp_path / "first"
    assert main(["bench", "paper", "--config", str(cfg), "-o", str(first), "--repeats", "1", "--workers", "1"]) == 0
    text = capsys.readouterr().out
    assert f"{cfg}: gebt batch + gebt plot from an empty folder, 1 workers" in text
    assert "median total:" in text and "identical files" not in text  # no reference, no column
    ref = first / "repeat-1"
    assert len(sorted(ref.glob("runs/*/seed-*/DONE"))) == 1 and (ref / "figures" / "summary.csv").exists()

    # A copy of the reference with one byte changed in one of its two compared files.
    changed = tmp_path / "changed"
    shutil.copytree(ref, changed)
    (scores,) = changed.glob("runs/*/seed-*/test_scores.csv")
    scores.write_bytes(scores.read_bytes() + b"\n")
    rel = scores.parent.relative_to(changed).as_posix()
    assert diff_folders(ref, changed) == (1, [f"{rel}/test_scores.csv: differs"])

    out = tmp_path / "bench"
    args = ["bench", "paper", "--config", str(cfg), "-o", str(out), "--repeats", "2", "--workers", "1",
            "--reference", str(changed), "--json"]
    assert main(args) == 1  # a difference fails the command
    doc = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    rows = doc["repeats"]
    assert [r["repeat"] for r in rows] == [1, 2] and doc["workers"] == 1
    for r in rows:
        assert 0 < r["batch_s"] and 0 < r["plot_s"]
        assert abs(r["total_s"] - (r["batch_s"] + r["plot_s"])) < 1e-9
        # history.csv is identical, the changed test_scores.csv is found and named.
        assert r["identical_files"] == 1 and r["differences"] == [f"{rel}/test_scores.csv: differs"]
    totals = sorted(r["total_s"] for r in rows)
    assert doc["median_total_s"] == (totals[0] + totals[1]) / 2
    # Without --keep only the last repetition's folder stays, a finished batch made from nothing.
    assert not (out / "repeat-1").exists()
    assert len(sorted((out / "repeat-2").glob("runs/*/seed-*/DONE"))) == 1
    assert (out / "repeat-2" / "figures" / "summary.csv").exists()
    # The two repetitions and the first call made the same bytes: the unchanged reference.
    assert diff_folders(ref, out / "repeat-2") == (2, [])


def test_the_paper_bench_refuses_no_repeats_and_a_missing_reference(tmp_path, capsys):
    # Each is refused before anything runs: one line on stderr, exit status 2, no folder made.
    for extra, message in ((["--repeats", "0"], "--repeats must be at least 1"),
                           (["--reference", str(tmp_path / "nowhere")], "no such folder")):
        assert main(["bench", "paper", "--config", "configs/paper.yaml", "-o", str(tmp_path / "b"), *extra]) == 2
        err = capsys.readouterr().err
        assert err.startswith("gebt bench: error:") and message in err and len(err.splitlines()) == 1
        assert not (tmp_path / "b").exists()
