"""The tree model: canonical JSON, validation, Forest, random trees and the exports."""

import json
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import DATA, require_tool

from gebt.bt.tree import Action, Condition, Forest, Selector, Sequence, Tree, from_json, from_phenotype, random_forest
from gebt.errors import GebtError, InternalError
from gebt.kernels import bytecode as bc


def vector_trees():
    out = []
    for path in sorted(DATA.glob("ponyge2_map_*.json")):
        for v in json.loads(path.read_text())["vectors"]:
            if not v["invalid"]:
                out.append(v["tree"])
    assert len(out) > 20
    return out


FORAGING = Tree(Selector(
    Sequence(Condition("NeighbourObjects", "Hub"), Action("CompositeDrop", "Food")),
    Sequence(Condition("NeighbourObjects", "Sites"), Condition("NeighbourObjects", "Food"),
             Condition("IsCarrying", "Food", invert=True), Action("CompositeSingleCarry", "Food")),
    Selector(Sequence(Condition("IsCarrying", "Food"), Action("MoveTowards", "Hub")),
             Sequence(Condition("IsVisitedBefore", "Sites", invert=True), Action("Explore"))),
))


def test_json_round_trip_on_mapper_vectors():
    for d in vector_trees():
        t = from_json(d)
        assert t.to_json() == d
        assert from_json(json.dumps(d)) == t


def test_objects_and_views():
    t = FORAGING
    assert t.size == 16 and t.depth == 4 and len(t.leaves()) == 10
    assert [leaf.label for leaf in t.leaves()][:3] == ["NeighbourObjects Hub", "CompositeDrop Food",
                                                       "NeighbourObjects Sites"]
    assert t.behaviours() == ["NeighbourObjects", "IsVisitedBefore", "IsCarrying", "MoveTowards",
                              "Explore", "CompositeSingleCarry", "CompositeDrop"]
    assert from_json(t.to_json()) == t and hash(from_json(t.to_json())) == hash(t)
    assert Tree(Condition("IsCarrying", "Food")) != Tree(Condition("IsCarrying", "Food", invert=True))
    leaf = {"type": "action", "behavior": "Explore", "object": None, "invert": False}
    assert from_json(leaf).size == 1  # a lone leaf is a tree
    with pytest.raises(AttributeError):
        t.root.children = ()


@pytest.mark.parametrize("bad, message", [
    ({"type": "loop", "children": []}, "tree: \"type\" must be one of"),
    ({"type": "sequence", "children": []}, "tree: a sequence needs a non-empty list"),
    ({"type": "selector"}, "needs a non-empty list of children"),
    ({"type": "sequence", "children": [{"type": "condition", "behavior": "Explore"}]},
     "tree.children[0]: unknown condition 'Explore'"),
    ({"type": "sequence", "children": [{"type": "action", "behavior": "Fly"}]}, "unknown action 'Fly'"),
    ({"type": "action", "behavior": "MoveTowards", "object": "Moon"}, "unknown object 'Moon'"),
    ({"type": "action", "behavior": "Explore", "invert": True}, "only conditions can be inverted"),
    ({"type": "condition", "behavior": "IsCarrying", "invert": "yes"}, "must be true or false"),
    ({"type": "condition", "behavior": "IsCarrying", "colour": 3}, "unexpected key(s) colour"),
    ({"type": "condition"}, "needs a \"behavior\""),
    ([1, 2], "must be a JSON object"),
    ("{not json", "not valid JSON"),
])
def test_validation_messages(bad, message):
    with pytest.raises(GebtError) as exc:
        from_json(bad)
    assert message in str(exc.value)
    assert "\n" not in str(exc.value)


def test_from_phenotype():
    class Result:
        def __init__(self, invalid, tree):
            self.invalid, self.tree = invalid, tree

    d = FORAGING.to_json()
    assert from_phenotype(Result(False, d)) == FORAGING
    assert from_phenotype(d) == FORAGING
    with pytest.raises(GebtError, match="invalid"):
        from_phenotype(Result(True, None))


def test_forest_round_trip_take_and_concat():
    trees = [from_json(d) for d in vector_trees()] + [FORAGING]
    f = Forest.from_trees(trees).validate()
    assert f.n_trees == len(trees) and f.sizes.tolist() == [t.size for t in trees]
    assert f.trees() == trees
    idx = np.array([3, 0, len(trees) - 1, 3])
    assert f.take(idx).trees() == [trees[i] for i in idx]
    assert Forest.concat([f.take([1]), f.take([0, 2])]).trees() == [trees[1], trees[0], trees[2]]
    # depth and kind arrays match a direct walk
    assert f.tree(len(trees) - 1).to_json() == FORAGING.to_json()


@pytest.mark.parametrize("field, index, value, message", [
    ("depth", 1, 3, "exceed the previous node's by one"),
    ("kind", 1, bc.KIND_CONDITION, "a leaf with children"),
    ("kind", 15, bc.KIND_SEQUENCE, "control node without children"),
    ("behaviour", 2, bc.B_EXPLORE, "behaviour id does not match"),
    ("invert", 3, 1, "only conditions can be inverted"),
    ("obj", 2, 9, "unknown object id"),
    ("role", 0, bc.ROLE_CONSTRAINT, "a role on a control node"),
    ("role", 2, 3, "unknown role"),
])
def test_forest_validation(field, index, value, message):
    f = Forest.from_trees([FORAGING])
    getattr(f, field)[index] = value
    with pytest.raises(InternalError, match=message):
        f.validate()


ROLES = Tree(Selector(Condition("NeighbourObjects", "Food", role="postcondition"),
                     Sequence(Condition("CanMove", role="constraint"), Action("Explore"))))


def test_a_leaf_role_round_trips_and_counts_in_equality():
    d = ROLES.to_json()
    assert d["children"][0]["role"] == "postcondition" and d["children"][1]["children"][0]["role"] == "constraint"
    assert "role" not in d["children"][1]["children"][1]  # written only when set
    assert "role" not in json.dumps(FORAGING.to_json())
    assert from_json(d) == ROLES and from_json(json.dumps(d)) == ROLES
    plain = Tree(Selector(Condition("NeighbourObjects", "Food"),
                          Sequence(Condition("CanMove", role="constraint"), Action("Explore"))))
    assert plain != ROLES and hash(plain) != hash(ROLES)
    assert "(C) CanMove [constraint]" in ROLES.to_ascii()
    from gebt.bt.btcpp import from_btcpp_xml

    xml = ROLES.to_btcpp_xml()
    assert '<Condition ID="CanMove" object="None" _role="constraint"/>' in xml and from_btcpp_xml(xml) == ROLES
    inverted = Tree(Selector(Condition("IsCarrying", "Food", invert=True, role="postcondition"), Action("Explore")))
    assert from_btcpp_xml(inverted.to_btcpp_xml()) == inverted
    f = Forest.from_trees([ROLES, FORAGING]).validate()
    assert f.role[:5].tolist() == [0, bc.ROLE_POSTCONDITION, 0, bc.ROLE_CONSTRAINT, 0] and not f.role[5:].any()
    assert f.trees() == [ROLES, FORAGING] and f.take([1, 0]).trees() == [FORAGING, ROLES]
    assert Forest.concat([f.take([1]), f.take([0])]).trees() == [FORAGING, ROLES]
    with pytest.raises(GebtError, match="role of CanMove must be one of postcondition, constraint or null"):
        Condition("CanMove", role="precondition")
    with pytest.raises(GebtError, match="role of CanMove"):
        from_json({"type": "condition", "behavior": "CanMove", "role": "Constraint"})


def test_random_forest_shape():
    rng = np.random.default_rng(3)
    f = random_forest(rng, 2000, max_depth=6, node_range=(1, 40)).validate()
    assert f.n_trees == 2000
    assert f.sizes.max() <= 40 and f.depth.max() == 5  # depth 0..5: six levels
    assert (f.kind[f.starts[:-1]] < bc.KIND_CONDITION).all()  # roots are control nodes
    leaf = f.kind >= bc.KIND_CONDITION
    assert 0.2 < f.invert[f.kind == bc.KIND_CONDITION].mean() < 0.4
    assert set(np.unique(f.behaviour[leaf])) == set(range(len(bc.BEHAVIOURS)))
    assert set(np.unique(f.obj[leaf])) == set(range(len(bc.OBJECTS)))
    # reproducible
    g = random_forest(np.random.default_rng(3), 2000, max_depth=6, node_range=(1, 40))
    assert np.array_equal(f.depth, g.depth) and np.array_equal(f.behaviour, g.behaviour)
    # a node range is honoured
    h = random_forest(rng, 500, children=(2, 4), node_range=(20, 40))
    assert h.sizes.min() >= 20 and h.sizes.max() <= 40
    # trees from the forest pass the object model's validation too
    for t in f.take(np.arange(50)).trees():
        assert from_json(t.to_json()) == t


def test_dot_figure5_style():
    dot = FORAGING.to_dot()
    nodes = [ln for ln in dot.splitlines() if "[label=" in ln]
    edges = [ln.strip() for ln in dot.splitlines() if "->" in ln]
    kinds = [n.kind for n in FORAGING.nodes()]
    assert len(nodes) == FORAGING.size and len(edges) == FORAGING.size - 1
    for line, kind in zip(nodes, kinds):
        shape = {"selector": "shape=hexagon", "sequence": "shape=box"}.get(kind, "shape=ellipse")
        assert shape in line
    assert sum("hexagon" in n for n in nodes) == 2 and sum("shape=box" in n for n in nodes) == 4
    assert 'label="RootSelector"' in nodes[0] and 'label="NOT IsCarrying Food"' in dot
    # edges: parent -> children in order
    assert edges[:3] == ["n0 -> n1;", "n1 -> n2;", "n1 -> n3;"] and "n0 -> n4;" in edges
    assert dot.startswith("digraph BT {") and dot.rstrip().endswith("}")


def test_svg_png_need_dot(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(GebtError, match="Graphviz program 'dot'"):
        FORAGING.to_svg()
    with pytest.raises(GebtError, match="not installed"):
        FORAGING.to_png()


def test_svg_png_with_dot():
    require_tool(shutil.which("dot") is not None, "Graphviz dot not installed")
    svg = FORAGING.to_svg().decode()
    assert "<svg" in svg and "RootSelector" in svg and "polygon" in svg
    assert FORAGING.to_png()[:8] == b"\x89PNG\r\n\x1a\n"


def _tree_from_btcpp(elem):
    """Rebuild a tree from BT.CPP XML: an independent reading of the export."""
    tag = elem.tag
    if tag in ("Sequence", "ReactiveFallback"):
        kids = [_tree_from_btcpp(c) for c in elem]
        return Sequence(*kids) if tag == "Sequence" else Selector(*kids)
    if tag == "Inverter":
        (child,) = list(elem)
        assert child.tag == "Condition"
        return Condition(child.get("ID"), None if child.get("object") == "None" else child.get("object"), True)
    cls = {"Condition": Condition, "Action": Action}[tag]
    obj = elem.get("object")
    return cls(elem.get("ID"), None if obj == "None" else obj)


def test_btcpp_v4_xml():
    for t in [FORAGING] + [from_json(d) for d in vector_trees()[:10]]:
        xml = t.to_btcpp_xml(tree_id="Forage")
        root = ET.fromstring(xml)
        assert root.tag == "root" and root.get("BTCPP_format") == "4"
        assert root.get("main_tree_to_execute") == "Forage"
        (bt,) = root.findall("BehaviorTree")
        assert bt.get("ID") == "Forage" and len(bt) == 1
        # The structural rules of BT.CPP's XML parser, and ports declared in the model.
        model = {e.get("ID"): e for e in root.find("TreeNodesModel")}
        for e in bt.iter():
            if e.tag in ("Action", "Condition"):
                assert len(e) == 0 and e.get("ID") in model and model[e.get("ID")].tag == e.tag
                ports = {p.get("name") for p in model[e.get("ID")].findall("input_port")}
                assert set(e.attrib) - {"ID", "name"} <= ports
                assert (e.tag == "Condition") == (bc.BEHAVIOUR_ID[e.get("ID")] < len(bc.CONDITIONS))
            elif e.tag == "Inverter":
                assert len(e) == 1
            elif e.tag in ("Sequence", "ReactiveFallback"):
                assert len(e) >= 1
            else:
                assert e.tag == "BehaviorTree"
        assert Tree(_tree_from_btcpp(bt[0])) == t
        assert set(model) == set(t.behaviours())


def test_ascii():
    t = Tree(Selector(Sequence(Condition("IsCarrying", "Food", invert=True),
                               Action("CompositeSingleCarry", "Food")), Action("Explore")))
    assert t.to_ascii() == (
        "[?] selector\n"
        " |-- [->] sequence\n"
        " |    |-- (C) NOT IsCarrying Food\n"
        " |    `-- (A) CompositeSingleCarry Food\n"
        " `-- (A) Explore\n"
    )
    text = FORAGING.to_ascii()
    assert text.isascii() and len(text.splitlines()) == FORAGING.size


def test_to_py_trees():
    py_trees = pytest.importorskip("py_trees")
    made = []
    root = FORAGING.to_py_trees(lambda leaf, k: made.append((leaf.label, k)) or
                                py_trees.behaviours.Success(name=leaf.label))
    assert [k for _, k in made] == list(range(10))
    assert isinstance(root, py_trees.composites.Selector) and root.memory is False
    assert root.children[0].memory is True
    inv = root.children[1].children[2]
    assert isinstance(inv, py_trees.decorators.Inverter) and inv.decorated.name == "NOT IsCarrying Food"


# -- a root Parallel (BeTr-GEESE's static test gives an agent its sampled trees under one) ----

PAR = {"type": "parallel", "children": [
    {"type": "sequence", "children": [
        {"type": "condition", "behavior": "IsCarrying", "object": "Food", "invert": True},
        {"type": "action", "behavior": "Explore", "object": None, "invert": False}]},
    {"type": "action", "behavior": "MoveTowards", "object": "Hub", "invert": False}]}


def test_a_parallel_root_round_trips_and_exports():
    from gebt.bt.btcpp import from_btcpp_xml
    from gebt.bt.compiler import compile_tree, decompile, disassemble

    t = from_json(PAR)
    assert t.to_json() == PAR and t.size == 5 and t.depth == 3 and len(t.leaves()) == 3
    assert Forest.from_trees([t]).tree(0) == t
    code = compile_tree(t)
    assert decompile(code) == t
    kind, inv, _, _, children = bc.unpack_node(code[0])
    assert (int(kind), int(inv), int(children)) == (bc.KIND_PARALLEL, 0, 2)
    listing = disassemble(code).splitlines()
    assert listing[0].split() == ["0", "parallel", "end=5", "children=2"]
    # Each child is compiled as a tree of its own: its links end its tick, and its first
    # leaf's chain counts only the child's own control nodes.
    assert listing[2].endswith("S->FAILURE F->3 chain=1") and listing[3].endswith("S->SUCCESS F->FAILURE chain=0")
    assert listing[4].endswith("S->SUCCESS F->FAILURE chain=0")
    assert t.to_ascii().splitlines()[0] == "[=] parallel"
    dot = t.to_dot()
    assert 'n0 [label="RootParallel", shape=parallelogram' in dot and "n0 -> n4;" in dot
    xml = t.to_btcpp_xml()
    assert '<Parallel name="RootParallel" success_count="-1" failure_count="1">' in xml
    assert from_btcpp_xml(xml) == t
    assert type(t.to_py_trees(lambda leaf, k: __import__("py_trees").behaviours.Success())).__name__ == "Parallel"


@pytest.mark.parametrize("make, message", [
    (lambda: from_json({"type": "sequence", "children": [PAR]}), "tree.children[0]: a parallel can only be the root"),
    (lambda: Selector(from_json(PAR).root), "a parallel can only be the root of a tree, not a child"),
    (lambda: from_json({"type": "parallel", "children": []}), "a parallel needs a non-empty list of children"),
])
def test_a_parallel_below_the_root_is_refused(make, message):
    with pytest.raises(GebtError, match=message.replace("[", r"\[").replace("]", r"\]")):
        make()


def test_forest_refuses_a_parallel_below_the_root_and_xml_other_parallel_ports():
    from gebt.bt.btcpp import from_btcpp_xml

    f = Forest.from_trees([from_json(PAR)])
    f.kind[1] = bc.KIND_PARALLEL
    with pytest.raises(InternalError, match="a parallel below the root"):
        f.validate()
    xml = from_json(PAR).to_btcpp_xml().replace('success_count="-1"', 'success_count="1"')
    with pytest.raises(GebtError, match="a Parallel with success_count='1' is not this project's Parallel"):
        from_btcpp_xml(xml)
    nested = ('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><Parallel><Action ID="Explore"/></Parallel>'
              '</Sequence></BehaviorTree></root>')
    with pytest.raises(GebtError, match="a Parallel can only be the root of a tree"):
        from_btcpp_xml(nested)
