import json
import subprocess
import sys

import pytest

from gebt.cli import main

GENOME = "73368,63554,35121,57756,10321,94839,62682,33632,21895,80120"


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_map_one_genome(capsys):
    code, out, err = _run(capsys, "map", "--grammar", "bt", "--genome", GENOME)
    assert code == 0 and err == ""
    (line,) = out.splitlines()
    obj = json.loads(line)
    assert set(obj) == {"invalid", "used_codons", "depth", "nodes", "phenotype", "tree"}
    assert obj["invalid"] is False and obj["used_codons"] == 9 and obj["depth"] == 8 and obj["nodes"] == 11
    assert obj["phenotype"] == "Sequence(IsInPartialAttached Food invert CompositeMultipleCarry Debris)"
    assert obj["tree"]["children"][0] == {
        "type": "condition", "behavior": "IsInPartialAttached", "object": "Food", "invert": True}


def test_map_genomes_from_a_file(tmp_path, capsys):
    f = tmp_path / "g.txt"
    f.write_text(f"# a comment\n{GENOME}\n\n0\n1,2,3\n")
    code, out, _ = _run(capsys, "map", "--grammar", "bt", "--genomes", str(f), "--max-depth", "12")
    lines = [json.loads(x) for x in out.splitlines()]
    assert code == 0 and len(lines) == 3
    assert lines[1] == {"invalid": True, "used_codons": 2, "depth": 2, "nodes": 3, "phenotype": None, "tree": None}


def test_map_genomes_from_stdin(monkeypatch, capsys):
    import io

    monkeypatch.setattr(sys, "stdin", io.StringIO(GENOME + "\n" + GENOME + "\n"))
    code, out, _ = _run(capsys, "map", "--grammar", "sf", "--genomes", "-")
    assert code == 0 and len(out.splitlines()) == 2


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["map", "--grammar", "bt", "--genome", "1,x,3"], "codon 2 is not an integer"),
        (["map", "--grammar", "nope", "--genome", "1"], "unknown grammar"),
        (["map", "--grammar", "bt", "--genomes", "/no/such/file"], "cannot read genomes"),
        (["grammar", "/no/such.bnf"], "unknown grammar"),
    ],
)
def test_bad_input_is_one_line_and_status_2(capsys, argv, fragment):
    code, out, err = _run(capsys, *argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and fragment in err


def test_malformed_grammar_file_via_the_console_script(tmp_path):
    bad = tmp_path / "bad.bnf"
    bad.write_text("<a> ::= x\n<b> ::= <c>\n")
    proc = subprocess.run(
        [sys.executable, "-m", "gebt", "map", "--grammar", str(bad), "--genome", "1"],
        capture_output=True, text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0
    assert f"{bad}:2: undefined non-terminal <c>" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_grammar_command(capsys):
    code, out, _ = _run(capsys, "grammar", "bt")
    assert code == 0
    assert "<cobjects>" in out and "unreachable" in out and "behaviours (16)" in out
    assert "by max_depth (ge.max_depth; the mapper rejects deeper trees, but for their last leaf): 7: 1, 8: 1, 9: 2, 10: 3, 11: 5," in out
    code, out, _ = _run(capsys, "grammar", "ct", "--json")
    info = json.loads(out)
    assert info["start"] == "<s>" and "CompositeMultipleCarry" in info["behaviours"]
    assert info["rules"]["<conditions>"]["recursive"] is True
    assert list(info["most_actions"])[0] == "7" and info["most_actions"]["10"] == 3
