"""How many actions a tree can hold within a derivation depth (``Grammar.most_actions``), and
what that means for the paper's grammar: at max_depth 10 (the 2019 code's MAX_TREE_DEPTH, this
project's default) a tree has at most 3 actions, and the hand-coded foraging tree, written in
the grammar, needs 14 levels (docs/RESULTS.md, finding 13)."""

import json
import pathlib

import pytest

from gebt.bt.tree import from_json
from gebt.ge.grammar import load_grammar, parse_grammar
from gebt.ge.mapper import map_genome

ROOT = pathlib.Path(__file__).resolve().parents[1]

# Worked by hand: <s> (level 1) -> <a> (2) -> Explore (3), or <a> (2) <s> (2) -> ...: every
# further action takes one level more. PonyGE2's mapper checks the depth before each pop, so
# the last symbol popped (the rightmost leaf, here the last Explore) may lie one level below
# the limit: D levels hold D - 1 actions. MoveTowards needs one level more than Explore (its
# <o> and that rule's terminal).
_CHAIN = """
<s> ::= <a> | <a> <s>
<a> ::= Explore | MoveTowards <o>
<o> ::= Hub
"""


def _explores(n):
    """The chain genome of n Explores: n - 1 times <s> -> <a> <s>, <a> -> Explore, then <s> -> <a>."""
    return [1, 0] * (n - 1) + [0, 0]


def test_most_actions_of_a_chain_grammar_worked_by_hand():
    g = parse_grammar(_CHAIN)
    assert [g.most_actions(d) for d in range(1, 8)] == [-1, 1, 2, 3, 4, 5, 6]


@pytest.mark.parametrize("depth", [2, 5, 10])
def test_the_chain_bound_is_what_the_mapper_accepts(depth):
    # D - 1 Explores are valid at max_depth D (the last one a level deeper), D are not.
    g = parse_grammar(_CHAIN)
    most = g.most_actions(depth)
    r = map_genome(g, _explores(most), max_depth=depth)
    assert not r.invalid and r.depth == depth + 1 and r.phenotype.split() == ["Explore"] * most
    assert map_genome(g, _explores(most + 1), max_depth=depth).invalid


def test_only_the_last_leaf_may_lie_below_the_limit():
    # <s> -> Explore <d>, <d> -> Food: Food, the last pop, may sit at level 3 under a limit of 2;
    # written the other way round, Food is not last, and the same tree needs 3 levels.
    last = parse_grammar("<s> ::= Explore <d>\n<d> ::= Food\n")
    first = parse_grammar("<s> ::= <d> Explore\n<d> ::= Food\n")
    assert last.most_actions(2) == 1 and first.most_actions(2) == -1 and first.most_actions(3) == 1
    assert not map_genome(last, [0, 0], max_depth=2).invalid
    assert map_genome(first, [0, 0], max_depth=2).invalid


def test_a_condition_of_actions_does_not_count():
    g = parse_grammar("<s> ::= IsCarrying <d> Explore | Explore Explore\n<d> ::= Food\n")
    assert g.most_actions(2) == 2 and g.most_actions(3) == 2
    g = parse_grammar("<s> ::= CompositeDrop <d> Explore\n<d> ::= Food\n")
    assert g.most_actions(2) == -1 and g.most_actions(3) == 2  # <d>'s terminal sits at level 3


def test_an_action_glued_to_its_object_by_an_underscore_counts():
    # The authors' grammars write MoveTowards_<sobjects> (BeTr-GEESE's grammars/forge.bnf).
    g = parse_grammar("<s> ::= MoveTowards_<o> Explore | Explore\n<o> ::= Hub\n")
    assert g.most_actions(2) == 1 and g.most_actions(3) == 2


# The bound is attained: Sequence(Sequence(Sequence(NO Explore) Sequence(NO Explore))
# Sequence(NO Explore)), NO the bare NeighbourObjects, the shallowest condition there is.
_THREE = [0, 0, 2, 2, 0, 0, 1, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1, 0, 1]


def _actions(tree):
    return sum(leaf.kind == "action" for leaf in from_json(tree).leaves())


def test_the_paper_s_grammar_holds_at_most_three_actions_at_depth_ten():
    g = load_grammar("bt")
    assert [g.most_actions(d) for d in range(6, 13)] == [-1, 1, 1, 2, 3, 5, 8]
    for name in ("sf", "nm", "ct"):  # the 2019 code's reduced grammars: the same control rules
        assert load_grammar(name).most_actions(10) == 3
    r = map_genome("bt", _THREE, max_depth=10)
    assert not r.invalid and r.depth == 10 and _actions(r.tree) == 3
    assert map_genome("bt", _THREE, max_depth=9).invalid


def test_the_ppa_grammars_hold_one_action_at_depth_ten():
    # BeTr-GEESE's MAX_TREE_DEPTH is 10 too (../shared/BETR.md; parameters/forge.txt).
    for name in ("ppa_foraging", "ppa_nest"):
        g = load_grammar(name)
        assert g.most_actions(10) == 1 and g.most_actions(12) == 3


# The hand-coded foraging tree (gebt/tasks/foraging.json) in the grammar: its root Selector of
# three children is Selector(Selector(drop, pick up) Selector(go home, explore)), the same
# behaviour (a Selector returns its first child that does not fail, and no leaf runs). Codons
# are the alternatives' indices, one for every non-terminal, leftmost first (docs/MODEL.md §2).
_HANDCODED_FORAGING = [0, 1, 1, 1, 1,
                       0, 0, 0, 1, 2, 0, 0, 3, 0,  # NeighbourObjects Hub, CompositeDrop Food
                       0, 0, 0, 0, 2, 0, 1, 0, 2, 1, 0, 1, 7, 0, 2, 0,  # ... CompositeSingleCarry Food
                       1, 1,
                       0, 0, 0, 1, 6, 0, 0, 0,  # IsCarrying Food, MoveTowards Hub
                       0, 0, 0, 1, 5, 1, 1]  # NOT IsVisitedBefore Sites, Explore


def _flatten(node):
    """Nested control nodes of one type merged into their parent (the same behaviour without
    RUNNING, which no GEESE leaf returns)."""
    if "children" not in node:
        return node
    kids = []
    for child in map(_flatten, node["children"]):
        kids.extend(child["children"] if child.get("type") == node["type"] else [child])
    return {"type": node["type"], "children": kids}


@pytest.mark.parametrize("depth, valid", [(10, False), (13, False), (14, True)])
def test_the_hand_coded_foraging_tree_needs_fourteen_levels(depth, valid):
    r = map_genome("bt", _HANDCODED_FORAGING, max_depth=depth)
    assert r.invalid != valid
    if valid:
        assert r.used_codons == len(_HANDCODED_FORAGING) == 47 and r.depth == 14
        hand = json.loads((ROOT / "gebt" / "tasks" / "foraging.json").read_text())
        assert from_json(r.tree) != from_json(hand)  # other nesting, ...
        assert _flatten(from_json(r.tree).to_json()) == _flatten(from_json(hand).to_json())  # ... same behaviour
        assert _actions(r.tree) == 4
