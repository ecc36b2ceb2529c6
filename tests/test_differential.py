"""Differential test: the bytecode interpreter against py_trees 2.x on random trees.

Random trees (depth up to 6 levels, up to 40 nodes, inverted conditions) are ticked for 6
ticks with scripted leaf statuses that include RUNNING, once by py_trees (``Sequence(memory=
True)``, ``Selector(memory=False)``, ``Inverter``; built here from the canonical JSON, not by
gebt) and once by the Taichi interpreter, all trees as the agents of one program buffer in one
launch per tick. The root status, the ordered list of leaves ticked and the number of nodes
ticked must agree on every tick of every tree.

    GEBT_DIFF_TREES=20000 GEBT_DIFF_SEED=7 python -m pytest -q -k differential
"""

import json
import os

import numpy as np
import pytest

py_trees = pytest.importorskip("py_trees")

from gebt.bt.compiler import compile_many  # noqa: E402
from gebt.bt.store import ProgramStore  # noqa: E402
from gebt.bt.tree import random_forest  # noqa: E402

SEED = int(os.environ.get("GEBT_DIFF_SEED", "20190810"))
N_TREES = int(os.environ.get("GEBT_DIFF_TREES", "1000"))
N_TICKS = 6
MAX_DEPTH = 6
MAX_NODES = 40
S, F, R = 0, 1, 2  # gebt.kernels.bytecode SUCCESS / FAILURE / RUNNING
PT = {S: py_trees.common.Status.SUCCESS, F: py_trees.common.Status.FAILURE,
      R: py_trees.common.Status.RUNNING}
FROM_PT = {v: k for k, v in PT.items()}


class ScriptLeaf(py_trees.behaviour.Behaviour):
    """Returns the scripted status of (its ordinal, the current tick) and logs its ticks;
    ``role`` is the tree leaf's (BeTr-GEESE's postcondition / constraint tag)."""

    def __init__(self, ordinal, table, clock, log, role=None):
        super().__init__(f"leaf{ordinal}")
        self.ordinal, self.table, self.clock, self.log, self.role = ordinal, table, clock, log, role

    def update(self):
        self.log.append(self.ordinal)
        return PT[int(self.table[self.ordinal, self.clock[0]])]


def build_py_trees(node, table, clock, log, counter):
    """py_trees from canonical JSON, numbering leaves in preorder as the bytecode does."""
    if node["type"] in ("sequence", "selector", "parallel"):
        kids = [build_py_trees(c, table, clock, log, counter) for c in node["children"]]
        if node["type"] == "sequence":
            return py_trees.composites.Sequence(name="seq", memory=True, children=kids)
        if node["type"] == "parallel":
            policy = py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=True)
            return py_trees.composites.Parallel(name="par", policy=policy, children=kids)
        return py_trees.composites.Selector(name="sel", memory=False, children=kids)
    leaf = ScriptLeaf(counter[0], table, clock, log, node.get("role"))
    counter[0] += 1
    return py_trees.decorators.Inverter(name="inv", child=leaf) if node["invert"] else leaf


def memoryless(node, table, t, counter, log):
    """A tick without any memory (what the trees would do if Sequences forgot): used only to
    show that the test exercises Sequence memory."""
    if node["type"] in ("sequence", "selector"):
        stop = F if node["type"] == "sequence" else S
        result = S if node["type"] == "sequence" else F
        for i, c in enumerate(node["children"]):
            st = memoryless(c, table, t, counter, log)
            if st == stop or st == R:
                # skip the remaining leaves' ordinals
                for rest in node["children"][i + 1:]:
                    counter[0] += _leaves(rest)
                return st
        return result
    k = counter[0]
    counter[0] += 1
    log.append(k)
    st = int(table[k, t])
    if node["invert"] and st != R:
        st = F if st == S else S
    return st


def _leaves(node):
    if node["type"] in ("sequence", "selector", "parallel"):
        return sum(_leaves(c) for c in node["children"])
    return 1


def _depth(node):
    if node["type"] in ("sequence", "selector", "parallel"):
        return 1 + max(_depth(c) for c in node["children"])
    return 1


def _py_trees_ticks(trees, table, roles=False):
    """Per tree, per tick: (root status, leaves ticked in order, nodes ticked, BT feedback) in
    py_trees. The feedback is the Selectors that returned SUCCESS; with ``roles`` also +1 per
    postcondition leaf that returned SUCCESS and -2 per constraint leaf that returned FAILURE
    (BeTr-GEESE's intended terms; a leaf's own status, under any Inverter). A node's return is
    its status when the tick yields it (a Parallel that finishes may set a still RUNNING
    child's subtree INVALID afterwards)."""
    clock = [0]
    expected = []
    for i, t in enumerate(trees):
        log = []
        root = build_py_trees(t, table[i], clock, log, [0])
        ticks = []
        for tick in range(N_TICKS):
            clock[0] = tick
            del log[:]
            count = won = 0
            for node in root.tick():
                count += not isinstance(node, py_trees.decorators.Inverter)
                won += isinstance(node, py_trees.composites.Selector) and node.status == py_trees.common.Status.SUCCESS
                if roles and isinstance(node, ScriptLeaf):
                    won += (node.role == "postcondition") * (node.status == py_trees.common.Status.SUCCESS)
                    won -= 2 * (node.role == "constraint") * (node.status == py_trees.common.Status.FAILURE)
            ticks.append((FROM_PT[root.status], list(log), count, won))
        expected.append(ticks)
    return expected


def _compare(trees, table, parallel_slots=0, roles=False):
    """Tick the trees in py_trees and in the interpreter (every tree an agent, one launch per
    tick, the parallel kernel on 2 threads); fail at the first difference. Returns py_trees'
    ticks. ``roles``: the feedback counts the leaves' roles too (``count_roles``)."""
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import ScriptedLeaves

    expected = _py_trees_ticks(trees, table, roles)
    n = len(trees)
    store = ProgramStore(n, parallel_slots=parallel_slots)
    store.set_programs(np.arange(n), compile_many(trees))
    leaves = ScriptedLeaves(table, record=True)
    interp = Interpreter(store.programs, leaves, serial_below=0, count_selectors=True, count_roles=roles)
    got_status, got_count, got_trace, got_sels = [], [], [], []
    for tick in range(N_TICKS):
        before = store.programs.visited.to_numpy()
        interp.tick(tick)
        got_status.append(store.programs.status.to_numpy())
        got_count.append(store.programs.visited.to_numpy() - before)
        got_trace.append(leaves.traces(tick))
        got_sels.append(store.programs.selectors.to_numpy())
    for i in range(n):
        for tick in range(N_TICKS):
            want = expected[i][tick]
            got = (int(got_status[tick][i]), got_trace[tick][i], int(got_count[tick][i]), int(got_sels[tick][i]))
            if got != want:
                pytest.fail(
                    f"tree {i}, tick {tick}: py_trees (status, leaves, nodes, selectors that succeeded) {want}, "
                    f"interpreter {got}\n"
                    f"tree: {json.dumps(trees[i])}\nstatuses[leaf][tick]: {table[i].tolist()}"
                )
    return expected


def test_differential_py_trees(ti_cpu):
    rng = np.random.default_rng(SEED)
    forest = random_forest(rng, N_TREES, max_depth=MAX_DEPTH, children=(1, 4),
                           leaf_prob=(0.0, 0.3, 0.45, 0.6, 0.75), p_invert=0.35,
                           node_range=(1, MAX_NODES))
    trees = [forest.tree(i).to_json() for i in range(N_TREES)]
    n_leaves = max(_leaves(t) for t in trees)
    table = rng.choice([S, F, R], p=[0.45, 0.35, 0.2], size=(N_TREES, n_leaves, N_TICKS)).astype(np.int32)

    # The trees are what the issue asks for.
    assert max(_depth(t) for t in trees) == MAX_DEPTH
    assert forest.sizes.max() <= MAX_NODES and forest.sizes.max() >= 35
    assert forest.invert.sum() > N_TREES // 4

    expected = _compare(trees, table)
    # The check is not vacuous: RUNNING happens, and after it Sequence memory changes
    # which leaves tick in a good share of ticks.
    after_running = differs = 0
    for i, t in enumerate(trees):
        for tick in range(1, N_TICKS):
            if expected[i][tick - 1][0] == R:
                after_running += 1
                log = []
                memoryless(t, table[i], tick, [0], log)
                differs += log != expected[i][tick][1]
    assert after_running > N_TREES
    assert differs > after_running // 20, (differs, after_running)
    # Several Selectors succeed in one tick in a good share of ticks.
    assert sum(tick[3] >= 2 for ticks in expected for tick in ticks) > N_TREES // 2


def test_differential_py_trees_root_parallel(ti_cpu):
    """A root Parallel (SuccessOnAll, synchronised) of 1-6 random trees, as a static test
    gives an agent its sampled trees: the same statuses, leaves and node counts as py_trees."""
    rng = np.random.default_rng(SEED + 1)
    n = max(200, N_TREES // 4)
    forest = random_forest(rng, 6 * n, max_depth=5, children=(1, 4), leaf_prob=(0.0, 0.35, 0.5, 0.65),
                           p_invert=0.35, node_range=(1, 20))
    parts = [forest.tree(i).to_json() for i in range(6 * n)]
    k = rng.integers(1, 7, n)
    k[:3] = [1, 6, 2]
    cuts = np.concatenate([[0], np.cumsum(k)])
    trees = [{"type": "parallel", "children": parts[cuts[i]:cuts[i + 1]]} for i in range(n)]
    n_leaves = max(_leaves(t) for t in trees)
    table = rng.choice([S, F, R], p=[0.6, 0.15, 0.25], size=(n, n_leaves, N_TICKS)).astype(np.int32)
    expected = _compare(trees, table, parallel_slots=6)
    # Not vacuous: a Parallel keeps RUNNING over ticks (children that succeeded are skipped,
    # running ones resume), and every status happens.
    statuses = [tick[0] for ticks in expected for tick in ticks]
    assert {statuses.count(s) > n // 10 for s in (S, F, R)} == {True}
    kept = sum(1 for ticks in expected for a, b in zip(ticks, ticks[1:]) if a[0] == R and b[0] == R)
    assert kept > n // 4


def test_a_store_without_parallel_slots_refuses_a_parallel(ti_cpu):
    from gebt.errors import GebtError

    tree = {"type": "parallel", "children": [{"type": "action", "behavior": "Explore", "object": None,
                                              "invert": False}] * 3}
    with pytest.raises(GebtError, match="root parallel has 3 children; this program buffer keeps the state of 2 per agent"):
        ProgramStore(2, parallel_slots=2).set_programs([0], compile_many([tree]))
    ProgramStore(2, parallel_slots=3).set_programs([0], compile_many([tree]))


def _with_roles(node, rng):
    """The tree with a random role on each leaf (a third each: none, postcondition, constraint)."""
    if node["type"] in ("sequence", "selector", "parallel"):
        return {**node, "children": [_with_roles(c, rng) for c in node["children"]]}
    role = (None, "postcondition", "constraint")[int(rng.integers(3))]
    return {**node, **({"role": role} if role else {})}


def test_differential_py_trees_intended_feedback(ti_cpu):
    """BT feedback with the leaves' roles (fitness.feedback: intended) on random trees with
    random roles and RUNNING leaves: the same feedback as counted over py_trees' tick."""
    rng = np.random.default_rng(SEED + 2)
    n = max(300, N_TREES // 3)
    forest = random_forest(rng, n, max_depth=MAX_DEPTH, children=(1, 4), leaf_prob=(0.0, 0.3, 0.45, 0.6, 0.75),
                           p_invert=0.35, node_range=(1, MAX_NODES))
    trees = [_with_roles(forest.tree(i).to_json(), rng) for i in range(n)]
    n_leaves = max(_leaves(t) for t in trees)
    table = rng.choice([S, F, R], p=[0.45, 0.35, 0.2], size=(n, n_leaves, N_TICKS)).astype(np.int32)
    expected = _compare(trees, table, roles=True)
    plain = _py_trees_ticks(trees, table)
    # Not vacuous: the role terms change the feedback in many ticks, both ways.
    diff = [e[3] - p[3] for es, ps in zip(expected, plain) for e, p in zip(es, ps)]
    assert sum(d > 0 for d in diff) > n and sum(d < 0 for d in diff) > n
