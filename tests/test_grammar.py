import re
import warnings

import pytest

from gebt.errors import GebtError, GrammarError
from gebt.ge.grammar import load_grammar, parse_grammar

# docs/MODEL.md §2, written out independently of the shipped files: rule -> alternatives.
_BT = {
    "<s>": ["<cf>"],
    "<cf>": ["<sequence>", "<selector>"],
    "<sequence>": ["Sequence(<execution>)", "Sequence(<cf> <cf>)", "Sequence(<sequence> <cf>)"],
    "<selector>": ["Selector(<execution>)", "Selector(<cf> <cf>)", "Selector(<selector> <cf>)"],
    "<execution>": ["<conditions> <action>"],
    "<conditions>": ["<condition> <conditions>", "<condition>"],
    "<condition>": [
        "NeighbourObjects", "IsDropable <sobjects>", "NeighbourObjects <objects>",
        "NeighbourObjects <objects> invert", "IsVisitedBefore <sobjects>",
        "IsVisitedBefore <sobjects> invert", "IsCarrying <dobjects>", "IsCarrying <dobjects> invert",
        "IsInPartialAttached <dobjects>", "IsInPartialAttached <dobjects> invert",
    ],
    "<action>": [
        "MoveTowards <sobjects>", "Explore", "CompositeSingleCarry <dobjects>", "CompositeDrop <dobjects>",
        "MoveAway <sobjects>", "CompositeMultipleCarry <dobjects>", "CompositeDropPartial <dobjects>",
        "CompositeDropCue <sobjects>", "CompositePickCue Cue", "CompositeSendSignal <sobjects>",
        "CompositeReceiveSignal Signal",
    ],
    "<sobjects>": ["Hub", "Sites", "Obstacles"],
    "<dobjects>": ["Food", "Debris"],
    "<cobjects>": ["Signal", "Cue"],
    "<objects>": ["<sobjects>", "<dobjects>"],
}
_SF_CONDITIONS = _BT["<condition>"][:8]
_SF_ACTIONS = _BT["<action>"][:5]
_CT_CONDITIONS = [
    "NeighbourObjects", "NeighbourObjects <objects>", "NeighbourObjects <objects> invert",
    "IsVisitedBefore <sobjects>", "IsVisitedBefore <sobjects> invert",
    "IsInPartialAttached <dobjects>", "IsInPartialAttached <dobjects> invert",
]
_CT_ACTIONS = ["MoveTowards <sobjects>", "Explore", "MoveAway <sobjects>",
               "CompositeMultipleCarry <dobjects>", "CompositeDropPartial <dobjects>"]


def _reduced(conditions, actions, sobjects, dobjects):
    rules = {k: v for k, v in _BT.items() if k != "<cobjects>"}
    rules.update({"<condition>": conditions, "<action>": actions, "<sobjects>": sobjects, "<dobjects>": dobjects})
    return rules


EXPECTED = {
    "bt": _BT,
    "sf": _reduced(_SF_CONDITIONS, _SF_ACTIONS, ["Hub", "Sites"], ["Food"]),
    "nm": _reduced(_SF_CONDITIONS, _SF_ACTIONS, ["Obstacles", "Hub"], ["Debris"]),
    "ct": _reduced(_CT_CONDITIONS, _CT_ACTIONS, ["Hub", "Sites"], ["Food"]),
}


def _spelled(alt):
    return re.sub(r"\s+", " ", "".join(s.text for s in alt)).strip()


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_shipped_grammars_are_the_spec(name):
    g = load_grammar(name)
    assert g.start == "<s>"
    got = {rule: [_spelled(alt) for alt in r.choices] for rule, r in g.rules.items()}
    assert got == EXPECTED[name]
    assert list(got) [:6] == ["<s>", "<cf>", "<sequence>", "<selector>", "<execution>", "<conditions>"]


def test_analysis_of_the_full_grammar():
    g = load_grammar("bt")
    assert g.recursive == ["<cf>", "<conditions>", "<selector>", "<sequence>"]
    # Levels: <condition> -> terminal is 2; <conditions> -> <condition> -> t is 3; ...
    assert g.min_depth["<condition>"] == 2
    assert g.min_depth["<objects>"] == 3
    assert g.min_depth["<execution>"] == 4
    assert g.min_depth["<s>"] == 7
    assert g.unreachable == ["<cobjects>"]
    assert len(g.behaviours) == 16
    assert load_grammar("sf").behaviours == [
        "NeighbourObjects", "IsDropable", "IsVisitedBefore", "IsCarrying",
        "MoveTowards", "Explore", "CompositeSingleCarry", "CompositeDrop", "MoveAway",
    ]
    assert "CompositeMultipleCarry" in load_grammar("ct").behaviours
    assert "IsCarrying" not in load_grammar("ct").behaviours


def test_ponyge2_syntax_features():
    text = """# leading comment
<e> ::= <e> "|" <e>   # a quoted bar is a terminal, this is a comment
      | '<' <v> '>'
      | "a#b"
<v> ::= GE_RANGE:3 | x
"""
    g = parse_grammar(text)
    alts = [[(s.text, s.nt) for s in a] for a in g.rules["<e>"].choices]
    assert alts == [
        [("<e>", True), (" | ", False), ("<e>", True)],
        [("< ", False), ("<v>", True), (" >", False)],  # bare spaces join the quoted text
        [("a#b", False)],
    ]
    assert [_spelled(a) for a in g.rules["<v>"].choices] == ["0", "1", "2", "x"]
    assert g.recursive == ["<e>"]
    assert g.min_depth == {"<e>": 2, "<v>": 2}


@pytest.mark.parametrize(
    "text, line, fragment",
    [
        ("<a> ::= <b>\n", 1, "undefined non-terminal <b>"),
        ("<a> ::= x\n<b> ::= y |\n   | z\n", 2, "empty alternative"),
        ("<a> ::= x | <b>\n\n<b> ::= <b> y\n", 3, "can never terminate"),
        ("junk\n<a> ::= x\n", 1, "text before the first rule"),
        ("<a> ::= x\n<a> ::= y\n", 2, "defined twice"),
        ("<a> ::= GE_RANGE:n\n", 1, "GE_RANGE needs a positive integer"),
        ("<a> ::= 'open\n", 1, "unterminated"),
    ],
)
def test_malformed_grammars_name_file_line_and_problem(tmp_path, text, line, fragment):
    path = tmp_path / "broken.bnf"
    path.write_text(text)
    with pytest.raises(GrammarError) as info:
        load_grammar(str(path))
    assert info.value.line == line
    assert fragment in str(info.value)
    assert str(info.value).startswith(f"{path}:{line}: ")


def test_unreachable_rule_is_a_warning(tmp_path):
    path = tmp_path / "g.bnf"
    path.write_text("<a> ::= x\n<b> ::= y\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        g = load_grammar(str(path))
    assert g.unreachable == ["<b>"]
    assert any("<b> is unreachable" in str(w.message) for w in caught)


def test_unknown_grammar_is_a_user_error(tmp_path):
    with pytest.raises(GebtError, match="unknown grammar"):
        load_grammar("no-such-grammar")
    with pytest.raises(GebtError, match="directory"):
        load_grammar(str(tmp_path))


def test_a_broken_escape_is_a_grammar_error(tmp_path):
    # Found by the CLI fuzzer (tests/_fuzz.py): a backslash at the end of a terminal.
    from gebt.errors import GebtError
    from gebt.ge.grammar import load_grammar

    path = tmp_path / "bad.bnf"
    path.write_text("<s> ::= <a>\n<a> ::= x\\\n")
    with pytest.raises(GebtError) as err:
        load_grammar(str(path))
    assert "bad.bnf:2: bad escape" in str(err.value) and "in rule <a>" in str(err.value)


def test_the_ppa_grammar_derives_ppa_trees():
    # BeTr-GEESE's foraging grammar: every action is the last child of a Sequence that is the
    # second of exactly two children of a Selector (a PPA node), whose first child is the
    # postcondition (DummyNode, a Sequence of conditions, or a nested PPA Selector).
    import numpy as np

    from gebt.ge.mapper import map_batch

    rng = np.random.default_rng(4)
    genomes = [list(rng.integers(0, 2000, int(rng.integers(20, 100)))) for _ in range(3000)]
    batch = map_batch("ppa_foraging", genomes, max_depth=17)
    trees = [r.tree for r in batch.results() if not r.invalid]
    assert len(trees) > 500
    seen = set()

    def check(node, parent=None, grand=None):
        if node["type"] in ("sequence", "selector"):
            for c in node["children"]:
                check(c, node, parent)
            return
        seen.add(node["behavior"])
        if node["type"] == "action":
            assert parent["type"] == "sequence" and parent["children"][-1] is node
            assert grand["type"] == "selector" and len(grand["children"]) == 2 and grand["children"][1] is parent
            first = grand["children"][0]
            assert (first["type"] == "condition" and first["behavior"] == "DummyNode") or first["type"] in (
                "sequence", "selector")

    for t in trees:
        check(t)
    assert seen == {"NeighbourObjects", "IsCarrying", "IsVisitedBefore", "IsDropable", "CanMove", "IsCarryable",
                    "DummyNode", "MoveTowards", "Explore", "CompositeSingleCarry", "CompositeDrop", "MoveAway"}


def test_behaviours_glued_to_objects_by_underscores_are_read_as_spaced_ones():
    # The authors' grammars (BeTr-GEESE's grammars/forge.bnf) write MoveTowards_<sobjects>:
    # the behaviour masks that genome selection and the 2019 breeding read must not lose it.
    spaced = parse_grammar("<s> ::= MoveTowards <o> | CompositeDrop <d> | Explore\n<o> ::= Hub\n<d> ::= Food\n")
    glued = parse_grammar("<s> ::= MoveTowards_<o> | CompositeDrop_<d> | Explore\n<o> ::= Hub\n<d> ::= Food\n")
    assert glued.behaviours == spaced.behaviours == ["MoveTowards", "Explore", "CompositeDrop"]
    assert glued.prod_behaviours.tolist() == spaced.prod_behaviours.tolist()
