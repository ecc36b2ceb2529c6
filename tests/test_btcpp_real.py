"""The BehaviorTree.CPP export run in BehaviorTree.CPP 4 itself (issue 16), through the PyPI
bindings ``behaviortreepy``, next to this project's tree semantics.

Random trees (as in ``tests/test_differential.py``: depth up to 6, up to 40 nodes, inverted
conditions) are exported with :meth:`gebt.bt.tree.Tree.to_btcpp_xml`, loaded with
``BehaviorTreeFactory.create_tree_from_text`` and ticked with ``Tree.tick_exactly_once`` for 6
ticks. Every leaf returns a scripted status per tick (SUCCESS / FAILURE / RUNNING; an inverted
condition's script is the status of the condition under the ``Inverter``). The reference is
the project's semantics as :meth:`Tree.to_py_trees` builds them (``Sequence(memory=True)``,
``Selector(memory=False)``, ``Inverter``), which ``tests/test_differential.py`` holds equal
to the bytecode interpreter. The root status and the ordered list of leaves ticked (preorder
leaf numbers) must agree on every tick of every tree.

How the ``object`` port is handled: the bindings register Python nodes only through
``register_simple_condition`` / ``register_simple_stateful_action``, which declare no ports,
and BT.CPP refuses an XML attribute that is not a declared port. So the leaves of the export
are rewritten from ``<Condition ID="IsCarrying" object="Food"/>`` to ``<Condition
ID="IsCarrying__Food"/>`` (nothing else in the XML changes, ``<TreeNodesModel>`` included),
and one node type is registered per (behaviour, object) pair: conditions as simple
conditions (BT.CPP lets them return RUNNING), actions as stateful actions (a simple action is
a ``SyncActionNode``, which may not return RUNNING), ``on_start`` and ``on_running`` both
returning the script. A leaf knows its preorder number from its ``uid()``: BT.CPP numbers the
nodes of a tree consecutively in document order, so ``uid - root uid`` is the XML element's
preorder index; each callback checks that the leaf so found has its behaviour and object.

Differences found: none. The candidate one, a ``ReactiveFallback`` whose RUNNING child
changes between ticks (BT.CPP can throw "only a single child can return RUNNING"), does not
show: BT.CPP 4 as bound here has that exception off, halts the other children and returns
RUNNING, as this project does. The test asserts agreement on those ticks too (and that they
occur), so it fails if BT.CPP starts throwing there.
"""

import re

import numpy as np
import pytest

bt = pytest.importorskip("behaviortreepy")
py_trees = pytest.importorskip("py_trees")

from gebt.bt.tree import Composite, random_forest  # noqa: E402
from gebt.kernels import bytecode as bc  # noqa: E402

SEED = 20250916
N_TREES = 300
N_TICKS = 6
S, F, R = 0, 1, 2  # gebt.kernels.bytecode SUCCESS / FAILURE / RUNNING
BT = {S: bt.NodeStatus.SUCCESS, F: bt.NodeStatus.FAILURE, R: bt.NodeStatus.RUNNING}
FROM_BT = {v: k for k, v in BT.items()}
PT = {S: py_trees.common.Status.SUCCESS, F: py_trees.common.Status.FAILURE,
      R: py_trees.common.Status.RUNNING}
FROM_PT = {v: k for k, v in PT.items()}
LEAF = re.compile(r'<(Condition|Action) ID="(\w+)" object="(\w+)"/>')


class Script:
    """The scripted statuses of the tree being ticked, the tick, and the leaves ticked."""

    def __init__(self):
        self.table = self.leaves = self.index = None
        self.base = self.tick = 0
        self.log = []


class ScriptLeaf(py_trees.behaviour.Behaviour):
    def __init__(self, ordinal, script):
        super().__init__(f"leaf{ordinal}")
        self.ordinal, self.script = ordinal, script

    def update(self):
        self.script.log.append(self.ordinal)
        return PT[int(self.script.table[self.ordinal, self.script.tick])]


def make_factory(script):
    """One node type per (behaviour, object) pair, returning the script of the leaf ticked."""
    factory = bt.BehaviorTreeFactory()

    def callback(behaviour, obj):
        def tick(node):
            k = script.index[node.uid() - script.base]  # the leaf's preorder number
            leaf = script.leaves[k]
            assert (leaf.behaviour, leaf.object or "None") == (behaviour, obj)
            script.log.append(k)
            return BT[int(script.table[k, script.tick])]
        return tick

    for b, behaviour in enumerate(bc.BEHAVIOURS):
        for obj in bc.OBJECTS:
            name = f"{behaviour}__{obj}"
            if b < len(bc.CONDITIONS):
                factory.register_simple_condition(name, callback(behaviour, obj))
            else:
                cb = callback(behaviour, obj)
                factory.register_simple_stateful_action(name, cb, cb, lambda node: None)
    return factory


def element_index(tree):
    """XML element preorder index -> leaf preorder number (an inverted leaf is two elements)."""
    index, element, ordinal = {}, 0, 0
    for node, _depth in tree.walk():
        if isinstance(node, Composite):
            element += 1
            continue
        element += 1 + bool(node.invert)
        index[element - 1] = ordinal
        ordinal += 1
    return index


def test_btcpp_agrees_with_the_project_semantics():
    rng = np.random.default_rng(SEED)
    forest = random_forest(rng, N_TREES, max_depth=6, children=(1, 4),
                           leaf_prob=(0.0, 0.3, 0.45, 0.6, 0.75), p_invert=0.35,
                           node_range=(1, 40))
    trees = forest.trees()
    n_leaves = max(len(t.leaves()) for t in trees)
    tables = rng.choice([S, F, R], p=[0.45, 0.35, 0.2], size=(N_TREES, n_leaves, N_TICKS))

    script = Script()
    factory = make_factory(script)
    compared = switches = after_running = 0
    for i, tree in enumerate(trees):
        script.table, script.leaves, script.index = tables[i], tree.leaves(), element_index(tree)
        xml = tree.to_btcpp_xml()
        rewritten, n = LEAF.subn(r'<\1 ID="\2__\3"/>', xml)
        assert n == len(script.leaves)
        cpp = factory.create_tree_from_text(rewritten)
        script.base = cpp.root_node().uid()
        ref = tree.to_py_trees(lambda leaf, k: ScriptLeaf(k, script))
        selectors = [n for n in ref.iterate() if isinstance(n, py_trees.composites.Selector)]
        running = {}  # selector -> its RUNNING child after the last tick
        for tick in range(N_TICKS):
            script.tick = tick
            script.log = []
            ticked = {id(n) for n in ref.tick()}
            want = (FROM_PT[ref.status], script.log)
            script.log = []
            got = (FROM_BT[cpp.tick_exactly_once()], script.log)
            if got != want:
                pytest.fail(f"tree {i}, tick {tick}: project (status, leaves) {want}, BT.CPP {got}\n"
                            f"tree: {tree.to_json_str()}\nstatuses[leaf][tick]: {tables[i].tolist()}")
            compared += 1
            after_running += tick > 0 and want[0] == R
            # The candidate difference: a ReactiveFallback, RUNNING since the last tick, whose
            # RUNNING child is another one now.
            now = {id(s): s.current_child for s in selectors
                   if id(s) in ticked and s.status == py_trees.common.Status.RUNNING}
            switches += sum(1 for s, c in now.items() if s in running and running[s] is not c)
            running = now

    assert compared == N_TREES * N_TICKS
    assert after_running > N_TREES // 2
    # The ticks where BT.CPP could refuse two RUNNING children of a ReactiveFallback occur,
    # and agree.
    assert switches > 20, switches


def test_btcpp_parallel_differs_only_by_stopping_at_the_first_failed_child():
    """A root Parallel exports as ``<Parallel success_count="-1" failure_count="1">``. BT.CPP
    returns FAILURE as soon as one child fails, without ticking the children after it; the
    project (py_trees' SuccessOnAll) ticks them all first. Every tick agrees but for exactly
    that: the same status, and BT.CPP's leaves are the project's up to the end of the first
    child that failed (the export's docstring says so)."""
    from gebt.bt.tree import Parallel, Tree

    rng = np.random.default_rng(SEED + 1)
    n = 150
    parts = random_forest(rng, 4 * n, max_depth=4, children=(1, 3), leaf_prob=(0.0, 0.4, 0.6),
                          p_invert=0.35, node_range=(1, 12)).trees()
    k = rng.integers(2, 5, n)
    cuts = np.concatenate([[0], np.cumsum(k)])
    trees = [Tree(Parallel(*(t.root for t in parts[cuts[i]:cuts[i + 1]]))) for i in range(n)]
    n_leaves = max(len(t.leaves()) for t in trees)
    tables = rng.choice([S, F, R], p=[0.6, 0.15, 0.25], size=(n, n_leaves, N_TICKS))

    script = Script()
    factory = make_factory(script)
    same = cut = 0
    for i, tree in enumerate(trees):
        script.table, script.leaves, script.index = tables[i], tree.leaves(), element_index(tree)
        xml = tree.to_btcpp_xml()
        assert '<Parallel name="RootParallel" success_count="-1" failure_count="1">' in xml
        cpp = factory.create_tree_from_text(LEAF.sub(r'<\1 ID="\2__\3"/>', xml))
        script.base = cpp.root_node().uid()
        ref = tree.to_py_trees(lambda leaf, k: ScriptLeaf(k, script))
        ends = np.cumsum([len(Tree(c).leaves()) for c in tree.root.children])  # leaf ordinals per child
        for tick in range(N_TICKS):
            script.tick = tick
            script.log = []
            list(ref.tick())
            want = (FROM_PT[ref.status], script.log)
            script.log = []
            got = (FROM_BT[cpp.tick_exactly_once()], script.log)
            failed = [j for j, c in enumerate(ref.children) if c.status == py_trees.common.Status.FAILURE]
            expect = want
            if failed:
                expect = (F, [k for k in want[1] if k < ends[failed[0]]])
            if got != expect:
                pytest.fail(f"tree {i}, tick {tick}: project {want}, expected of BT.CPP {expect}, BT.CPP {got}\n"
                            f"tree: {tree.to_json_str()}\nstatuses[leaf][tick]: {tables[i].tolist()}")
            same += got == want
            cut += got != want
    assert same > n and cut > n // 10, (same, cut)
