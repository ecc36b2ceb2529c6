"""The error policy (gebt/errors.py): the user's input is one line and exit status 2; a failed
internal check (a bug in gebt) is its traceback and exit status 1."""

import json

import pytest

from gebt.bt.tree import Forest
from gebt.cli import main
from gebt.errors import GebtError, InternalError
from gebt.tasks import handcoded_tree


def test_internal_error_is_not_a_user_error():
    assert not issubclass(InternalError, GebtError)
    assert issubclass(InternalError, RuntimeError)


def test_bad_config_key_is_one_line_exit_2(capsys, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("task: foraging\nagnets: {count: 10}\n")
    rc = main(["run", str(cfg), "-o", str(tmp_path / "out")])
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("gebt run: error: ")
    assert "agnets" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_missing_file_is_one_line_exit_2(capsys, tmp_path):
    rc = main(["tree", str(tmp_path / "missing.json")])
    _, err = capsys.readouterr()
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("gebt tree: error: ") and "Traceback" not in err


def _corrupt_forest_render(tree, fmt):
    f = Forest.from_trees([tree])
    f.kind[1] = 99  # an unknown node kind: Forest.validate's own check fails
    f.validate()


@pytest.mark.parametrize("fail", [_corrupt_forest_render, lambda tree, fmt: 1 // 0])
def test_internal_check_prints_traceback_exit_1(capsys, tmp_path, monkeypatch, fail):
    import gebt.cli.commands.tree as tree_cmd

    path = tmp_path / "t.json"
    path.write_text(json.dumps(handcoded_tree("foraging")))
    monkeypatch.setattr(tree_cmd, "render", fail)
    rc = main(["tree", str(path)])
    _, err = capsys.readouterr()
    assert rc == 1
    assert "Traceback (most recent call last)" in err
    assert ("InternalError: forest: unknown node kind" in err) or ("ZeroDivisionError" in err)
    assert "gebt tree: error:" not in err
    assert err.rstrip().splitlines()[-1].startswith("gebt tree: internal error: this is a bug in gebt")
