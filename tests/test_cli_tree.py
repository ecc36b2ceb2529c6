"""``gebt tree``: formats, input forms and errors (in-process, through gebt.cli.main)."""

import json
import shutil
import xml.etree.ElementTree as ET

import pytest
from conftest import DATA
from test_tree import FORAGING

from gebt.cli import main


@pytest.fixture
def tree_file(tmp_path):
    path = tmp_path / "forage.json"
    path.write_text(json.dumps(FORAGING.to_json()))
    return path


def run(capsys, *argv):
    rc = main(["tree", *map(str, argv)])
    out, err = capsys.readouterr()
    return rc, out, err


def test_ascii_is_the_default(capsys, tree_file):
    rc, out, err = run(capsys, tree_file)
    assert rc == 0 and err == ""
    assert out == FORAGING.to_ascii()


def test_json_dot_btcpp(capsys, tree_file):
    rc, out, _ = run(capsys, tree_file, "--format", "json")
    assert rc == 0 and json.loads(out) == FORAGING.to_json()
    rc, out, _ = run(capsys, tree_file, "-f", "dot")
    assert rc == 0 and out.startswith("digraph") and out.count("shape=hexagon") == 2
    rc, out, _ = run(capsys, tree_file, "-f", "btcpp")
    assert rc == 0 and ET.fromstring(out).get("BTCPP_format") == "4"


def test_output_file_and_mapper_result_input(capsys, tree_file, tmp_path):
    out_file = tmp_path / "out.xml"
    rc, out, _ = run(capsys, tree_file, "-f", "btcpp", "-o", out_file)
    assert rc == 0 and out == "" and out_file.read_text() == FORAGING.to_btcpp_xml()
    # a `gebt map` line ({"invalid": false, "tree": ...}) works as input too
    record = tmp_path / "mapped.json"
    record.write_text(json.dumps({"invalid": False, "used_codons": 9, "tree": FORAGING.to_json()}))
    rc, out, _ = run(capsys, record, "-f", "json")
    assert rc == 0 and json.loads(out) == FORAGING.to_json()


def test_stdin(capsys, monkeypatch):
    import io

    monkeypatch.setattr("sys.stdin", io.StringIO(json.dumps(FORAGING.to_json())))
    rc, out, _ = run(capsys, "-")
    assert rc == 0 and out == FORAGING.to_ascii()


def test_svg_png(capsys, tree_file, tmp_path, monkeypatch):
    if shutil.which("dot"):
        rc, _, _ = run(capsys, tree_file, "-f", "svg", "-o", tmp_path / "t.svg")
        assert rc == 0 and "<svg" in (tmp_path / "t.svg").read_text()
        rc, _, _ = run(capsys, tree_file, "-f", "png", "-o", tmp_path / "t.png")
        assert rc == 0 and (tmp_path / "t.png").read_bytes()[:4] == b"\x89PNG"
    monkeypatch.setattr(shutil, "which", lambda name: None)
    rc, out, err = run(capsys, tree_file, "-f", "svg")
    assert rc == 2 and out == "" and "Graphviz program 'dot'" in err and len(err.splitlines()) == 1


@pytest.mark.parametrize("content, message", [
    ("{not json", "not valid JSON"),
    (json.dumps({"type": "sequence", "children": []}), "non-empty list of children"),
    (json.dumps({"type": "action", "behavior": "Fly"}), "unknown action 'Fly'"),
    (json.dumps({"invalid": True, "tree": None}), "invalid"),
])
def test_bad_files(capsys, tmp_path, content, message):
    path = tmp_path / "bad.json"
    path.write_text(content)
    rc, out, err = run(capsys, path)
    assert rc == 2 and out == "" and message in err and err.startswith("gebt tree: error:")


def test_argument_errors(capsys, tree_file, tmp_path):
    rc, _, err = run(capsys, tmp_path / "missing.json")
    assert rc == 2 and "tree file not found" in err
    rc, _, err = run(capsys)
    assert rc == 2 and "give FILE.json" in err
    rc, _, err = run(capsys, tree_file, "--grammar", "sf", "--genome", "1,2")
    assert rc == 2 and "not both" in err
    with pytest.raises(SystemExit):
        main(["tree", str(tree_file), "--format", "gif"])


def _vectors(name):
    return [v for v in json.loads((DATA / f"ponyge2_map_{name}.json").read_text())["vectors"]]


@pytest.mark.parametrize("grammar", ["sf", "bt"])
def test_genome_through_the_mapper(capsys, grammar):
    pytest.importorskip("gebt.ge.mapper")
    checked = 0
    for v in _vectors(grammar):
        rc, out, err = run(capsys, "--grammar", grammar, "--genome", ",".join(map(str, v["genome"])),
                           "-f", "json")
        if v["invalid"]:
            assert rc == 2 and "invalid" in err
        else:
            assert rc == 0, err
            assert json.loads(out) == v["tree"]
            checked += 1
    assert checked >= 5


def test_bad_genome(capsys):
    pytest.importorskip("gebt.ge.mapper")
    rc, _, err = run(capsys, "--grammar", "sf", "--genome", "1,x,3")
    assert rc == 2 and "not an integer" in err


@pytest.mark.parametrize("content, suffix", [
    ("{not json", ".json"),
    (json.dumps({"type": "action", "behavior": "Fly"}), ".json"),
    (json.dumps({"invalid": True, "tree": None}), ".json"),
    ("<root><BehaviorTree/></root>", ".xml"),
])
def test_tree_and_simulate_read_tree_files_alike(capsys, tmp_path, content, suffix):
    # One reader (gebt.bt.tree.read_tree_file) serves both commands: the same bad file gives
    # the same one-line error, naming the file once.
    path = tmp_path / f"bad{suffix}"
    path.write_text(content)
    rc, _, err_tree = run(capsys, path)
    assert rc == 2
    rc = main(["simulate", "configs/foraging.yaml", "--bt", str(path), "--runs", "1", "--steps", "1"])
    err_sim = capsys.readouterr().err
    assert rc == 2
    tail = err_tree.split("error: ", 1)[1]
    assert err_sim.split("error: ", 1)[1] == tail and tail.count(str(path)) == 1 and len(tail.splitlines()) == 1
