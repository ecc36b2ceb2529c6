"""`gebt diff A B`: byte-identical results of two run or batch folders (issue 18, item 1)."""

import shutil

import pytest

from gebt.cli import main


def _run(folder, scores="team,run,step,score\nevolved,0,0,0.5\n", history="step,fitness\n0,1.0\n"):
    folder.mkdir(parents=True)
    (folder / "meta.json").write_text('{"elapsed_s": 1.0}')
    (folder / "test_scores.csv").write_text(scores)
    (folder / "history.csv").write_text(history)
    (folder / "DONE").write_text("")
    return folder


@pytest.fixture
def batch(tmp_path):
    root = tmp_path / "a"
    _run(root / "runs" / "task=foraging" / "seed-0")
    _run(root / "runs" / "task=foraging" / "seed-1", history="step,fitness\n0,2.0\n")
    return root


def test_identical_batches_agree_whatever_their_timings(batch, tmp_path, capsys):
    other = tmp_path / "b"
    shutil.copytree(batch, other)
    (other / "runs" / "task=foraging" / "seed-0" / "meta.json").write_text('{"elapsed_s": 9.0}')
    assert main(["diff", str(batch), str(other)]) == 0
    assert capsys.readouterr().out.strip() == "identical: 4 file(s)"


def test_one_changed_byte_is_found(batch, tmp_path, capsys):
    other = tmp_path / "b"
    shutil.copytree(batch, other)
    (other / "runs" / "task=foraging" / "seed-1" / "history.csv").write_text("step,fitness\n0,2.1\n")
    assert main(["diff", str(batch), str(other)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out == ["runs/task=foraging/seed-1/history.csv: differs", "differ: 1 difference(s), 3 identical file(s)"]


def test_a_run_on_one_side_only_and_a_missing_file_are_differences(batch, tmp_path, capsys):
    other = tmp_path / "b"
    shutil.copytree(batch, other)
    shutil.rmtree(other / "runs" / "task=foraging" / "seed-0")
    (other / "runs" / "task=foraging" / "seed-1" / "test_scores.csv").unlink()
    assert main(["diff", str(batch), str(other)]) == 1
    out = capsys.readouterr().out
    assert f"runs/task=foraging/seed-0: only in {batch}" in out
    assert f"runs/task=foraging/seed-1/test_scores.csv: only in {batch}" in out


def test_unfinished_runs_are_not_compared_and_nothing_compared_is_not_agreement(tmp_path, capsys):
    a, b = _run(tmp_path / "a"), _run(tmp_path / "b")
    (a / "DONE").unlink()
    (b / "DONE").unlink()
    assert main(["diff", str(a), str(b)]) == 1
    assert "0 identical" in capsys.readouterr().out


def test_two_lone_run_folders_and_a_chosen_file(tmp_path, capsys):
    a = _run(tmp_path / "a")
    b = _run(tmp_path / "b", history="step,fitness\n0,7.0\n")
    assert main(["diff", str(a), str(b), "--file", "test_scores.csv"]) == 0
    assert main(["diff", str(a), str(b)]) == 1
    assert "./history.csv: differs" in capsys.readouterr().out


def test_a_folder_that_does_not_exist_is_refused(tmp_path, capsys):
    assert main(["diff", str(tmp_path), str(tmp_path / "nope")]) == 2
    assert "no such results folder" in capsys.readouterr().err


def test_a_gzipped_record_is_compared_by_its_contents(batch, tmp_path, capsys):
    """docs/study keeps runs with gzipped CSVs: gebt diff checks such a record against the runs."""
    import gzip

    record = tmp_path / "record"
    shutil.copytree(batch, record)
    for f in sorted(record.glob("runs/*/seed-*/*.csv")):
        f.with_name(f.name + ".gz").write_bytes(gzip.compress(f.read_bytes()))
        f.unlink()
    assert main(["diff", str(batch), str(record)]) == 0
    assert capsys.readouterr().out.strip() == "identical: 4 file(s)"
    packed = record / "runs" / "task=foraging" / "seed-1" / "history.csv.gz"
    packed.write_bytes(gzip.compress(b"step,fitness\n0,2.1\n"))
    assert main(["diff", str(batch), str(record)]) == 1
    assert capsys.readouterr().out.splitlines()[0] == "runs/task=foraging/seed-1/history.csv: differs"


def test_common_compares_only_the_runs_both_hold(batch, tmp_path, capsys):
    """A rerun of one job of a batch, checked against the batch's record (README)."""
    other = tmp_path / "b"
    shutil.copytree(batch, other)
    shutil.rmtree(other / "runs" / "task=foraging" / "seed-0")
    assert main(["diff", str(batch), str(other), "--common"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [f"left out (--common): 1 run(s) only in {batch}", "identical: 2 file(s)"]
    (other / "runs" / "task=foraging" / "seed-1" / "history.csv").write_text("step,fitness\n0,2.1\n")
    assert main(["diff", str(batch), str(other), "--common"]) == 1
    assert "runs/task=foraging/seed-1/history.csv: differs" in capsys.readouterr().out
    shutil.rmtree(other / "runs" / "task=foraging" / "seed-1")
    _run(other / "runs" / "task=maintenance" / "seed-0")
    assert main(["diff", str(batch), str(other), "--common"]) == 1  # nothing in common: no agreement
    assert "0 identical" in capsys.readouterr().out
