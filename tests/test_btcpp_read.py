"""BehaviorTree.CPP v4 XML read back (issue 19, item 5): the export's round trip, Groot2's
ways of saving, and one-line errors for what this grammar cannot express."""

import json

import numpy as np
import pytest

from gebt.bt.btcpp import from_btcpp_xml
from gebt.bt.tree import Tree, from_json, node_to_json, random_forest
from gebt.cli import main
from gebt.errors import GebtError


def test_json_to_xml_to_json_is_the_identity_on_1000_random_trees():
    forest = random_forest(np.random.default_rng(7), 1000, max_depth=6, p_invert=0.4)
    trees = forest.trees()
    assert len(trees) == 1000 and sum(any(leaf.invert for leaf in t.leaves()) for t in trees) > 100
    for t in trees:
        data = node_to_json(t.root)
        back = from_btcpp_xml(from_json(data).to_btcpp_xml())
        assert node_to_json(back.root) == data


GROOT = """<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="Edited" _fullpath="">
    <ReactiveFallback name="choose">
      <Sequence>
        <Inverter><IsCarrying object="Food" name="not carrying"/></Inverter>
        <NeighbourObjects object="None"/>
        <CompositeSingleCarry object="Food" _uid="7"/>
      </Sequence>
      <Action ID="Explore"/>
    </ReactiveFallback>
  </BehaviorTree>
</root>
"""


def test_groot2_compact_leaves_without_a_nodes_model():
    tree = from_btcpp_xml(GROOT)
    assert node_to_json(tree.root) == {"type": "selector", "children": [
        {"type": "sequence", "children": [
            {"type": "condition", "behavior": "IsCarrying", "object": "Food", "invert": True},
            {"type": "condition", "behavior": "NeighbourObjects", "object": None, "invert": False},
            {"type": "action", "behavior": "CompositeSingleCarry", "object": "Food", "invert": False}]},
        {"type": "action", "behavior": "Explore", "object": None, "invert": False}]}


@pytest.mark.parametrize("xml, message", [
    ('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><Action ID="Fly" object="None"/></Sequence>'
     "</BehaviorTree></root>", "unknown leaf ID 'Fly'"),
    ('<root BTCPP_format="4"><BehaviorTree ID="T"><Fallback><Action ID="Explore"/></Fallback>'
     "</BehaviorTree></root>", "Fallback is a node this grammar cannot express"),
    ('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><Inverter><Action ID="Explore"/></Inverter>'
     "</Sequence></BehaviorTree></root>", "inverts only conditions"),
    ('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><Condition ID="Explore"/></Sequence>'
     "</BehaviorTree></root>", "Explore is an action, not <Condition>"),
    ('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><IsCarrying object="Gold"/></Sequence>'
     "</BehaviorTree></root>", "unknown object 'Gold'"),
    ('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><IsCarrying object="Food" speed="2"/></Sequence>'
     "</BehaviorTree></root>", "port 'speed'"),
    ('<root BTCPP_format="3"><BehaviorTree ID="T"><Sequence/></BehaviorTree></root>', "only BehaviorTree.CPP v4"),
    ("<root><BehaviorTree", "not valid XML"),
])
def test_what_this_grammar_cannot_express_is_a_one_line_error(xml, message):
    with pytest.raises(GebtError, match=message.replace("(", r"\(").replace(")", r"\)")) as err:
        from_btcpp_xml(xml)
    assert "\n" not in str(err.value)


def test_gebt_tree_and_simulate_read_xml(tmp_path, capsys):
    tree = from_btcpp_xml(GROOT)
    path = tmp_path / "edited.xml"
    path.write_text(GROOT)
    assert main(["tree", str(path), "--format", "json"]) == 0
    assert Tree(from_json(json.loads(capsys.readouterr().out))) == tree
    assert main(["simulate", "configs/foraging.yaml", "--bt", str(path), "--runs", "1", "--set", "test.steps=20",
                 "--set", "test.agents=10"]) == 0
    assert "final" in capsys.readouterr().out
    bad = tmp_path / "bad.xml"
    bad.write_text(GROOT.replace("Explore", "Fly"))
    assert main(["tree", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Fly" in err[0] and str(bad) in err[0]
