"""The compiler: exact bytecode for a hand-worked tree, round trips, batching, and the links'
meaning checked against an independent recursive evaluation."""

import numpy as np
import pytest
from test_tree import FORAGING, vector_trees

from gebt.bt import compiler
from gebt.bt.compiler import compile_forest, compile_many, compile_tree, decompile, disassemble
from gebt.bt.tree import Action, Condition, Forest, Selector, Sequence, Tree, from_json, random_forest
from gebt.errors import GebtError, InternalError
from gebt.kernels import bytecode as bc

TS, TF = bc.TARGET_SUCCESS, bc.TARGET_FAILURE


def words(nodes):
    """Program words from hand-written (word0 args, links) pairs."""
    out = []
    for node, links in nodes:
        out += [int(bc.pack_node(*node)), int(bc.pack_links(*links))]
    return np.array(out, np.int32)


def test_hand_worked_program():
    # 0 Selector                                   end 5, first leaf 2
    # 1   Sequence                                 end 4, first leaf 2
    # 2     NOT IsCarrying Food   (leaf 0)  raw S -> inverted F -> Sequence fails -> 4
    #                                       raw F -> inverted S -> next sibling 3
    #                                       chain 2 (nodes 0, 1 are entered on the way)
    # 3     CompositeSingleCarry Food (1)   S -> Sequence S -> Selector S -> SUCCESS; F -> 4
    #                                       (its success completes 1 Selector)
    # 4   Explore                 (leaf 2)  S -> SUCCESS, F -> FAILURE (success: 1 Selector)
    # (Node 2's success goes on to its sibling: it completes no Selector.)
    t = Tree(Selector(Sequence(Condition("IsCarrying", "Food", invert=True),
                               Action("CompositeSingleCarry", "Food")), Action("Explore")))
    want = words([
        ((bc.KIND_SELECTOR,), (5, 2)),
        ((bc.KIND_SEQUENCE,), (4, 2)),
        ((bc.KIND_CONDITION, 1, bc.B_IS_CARRYING, bc.OBJ_FOOD, 0, 2), (4, 3)),
        ((bc.KIND_ACTION, 0, bc.B_COMPOSITE_SINGLE_CARRY, bc.OBJ_FOOD, 1, 0, 1), (TS, 4)),
        ((bc.KIND_ACTION, 0, bc.B_EXPLORE, bc.OBJ_NONE, 2, 0, 1), (TS, TF)),
    ])
    np.testing.assert_array_equal(compile_tree(t), want)
    assert compile_tree(t.to_json()).tolist() == want.tolist()  # JSON dicts compile too
    assert "S->SUCCESS F->4" in disassemble(want)


def test_sequence_in_sequence_links():
    # Sequence[ Sequence[A, B], C ]: B's success goes to C (the outer next sibling)
    t = Tree(Sequence(Sequence(Condition("IsCarrying"), Condition("IsDropable", "Hub")), Action("Explore")))
    want = words([
        ((bc.KIND_SEQUENCE,), (5, 2)),
        ((bc.KIND_SEQUENCE,), (4, 2)),
        ((bc.KIND_CONDITION, 0, bc.B_IS_CARRYING, 0, 0, 2), (3, TF)),
        ((bc.KIND_CONDITION, 0, bc.B_IS_DROPABLE, bc.OBJ_HUB, 1), (4, TF)),
        ((bc.KIND_ACTION, 0, bc.B_EXPLORE, 0, 2), (TS, TF)),
    ])
    np.testing.assert_array_equal(compile_tree(t), want)


def test_links_to_control_nodes_name_their_first_leaf():
    # 0 Selector                   end 7, first leaf 1
    # 1   A          chain 1       S -> SUCCESS; F -> the Sequence (2), whose first leaf is 4
    # 2   Sequence                 end 7, first leaf 4
    # 3     Selector               end 6, first leaf 4
    # 4       B      chain 2       S -> inner Selector S -> next of it: D (6); F -> C (5)
    # 5       C      chain 0       S -> D (6); F -> Selector F -> Sequence F -> root F
    # 6     D        chain 0       S -> SUCCESS; F -> FAILURE
    # Each leaf's success completes one Selector: A and D the root, B and C the inner one.
    A, B, C = Condition("IsCarrying"), Condition("IsDropable", "Hub"), Condition("IsVisitedBefore", "Hub")
    D = Action("Explore")
    t = Tree(Selector(A, Sequence(Selector(B, C), D)))
    want = words([
        ((bc.KIND_SELECTOR,), (7, 1)),
        ((bc.KIND_CONDITION, 0, bc.B_IS_CARRYING, 0, 0, 1, 1), (TS, 4)),
        ((bc.KIND_SEQUENCE,), (7, 4)),
        ((bc.KIND_SELECTOR,), (6, 4)),
        ((bc.KIND_CONDITION, 0, bc.B_IS_DROPABLE, bc.OBJ_HUB, 1, 2, 1), (6, 5)),
        ((bc.KIND_CONDITION, 0, bc.B_IS_VISITED_BEFORE, bc.OBJ_HUB, 2, 0, 1), (6, TF)),
        ((bc.KIND_ACTION, 0, bc.B_EXPLORE, 0, 3, 0, 1), (TS, TF)),
    ])
    np.testing.assert_array_equal(compile_tree(t), want)


def test_lone_leaf_program():
    np.testing.assert_array_equal(
        compile_tree(Tree(Condition("IsCarrying", "Debris", invert=True))),
        words([((bc.KIND_CONDITION, 1, bc.B_IS_CARRYING, bc.OBJ_DEBRIS, 0), (TF, TS))]))


def test_round_trip_vectors_and_random():
    trees = [from_json(d) for d in vector_trees()] + [FORAGING]
    forest = random_forest(np.random.default_rng(8), 3000)
    code, offsets, lengths = compile_many(forest)
    assert lengths.tolist() == forest.sizes.tolist()
    assert offsets.tolist() == (2 * forest.starts[:-1]).tolist()
    for i in range(0, 3000, 3):
        assert decompile(code[offsets[i]:offsets[i] + 2 * lengths[i]]) == forest.tree(i)
    for t in trees:
        assert decompile(compile_tree(t)) == t


def test_many_equals_one_by_one_and_chunking(monkeypatch):
    forest = random_forest(np.random.default_rng(9), 700)
    trees = forest.trees()
    code, offsets, lengths = compile_many(trees)
    singles = [compile_tree(t) for t in trees]
    np.testing.assert_array_equal(code, np.concatenate(singles))
    monkeypatch.setattr(compiler, "CHUNK_NODES", 97)
    code2, offsets2, lengths2 = compile_forest(forest)
    np.testing.assert_array_equal(code, code2)
    np.testing.assert_array_equal(offsets, offsets2)


def _eval(node, outcome, counter, trace):
    """Recursive reference tick (no RUNNING): returns (status, nodes ticked), records leaves."""
    if isinstance(node, (Sequence, Selector)):
        stop = bc.FAILURE if isinstance(node, Sequence) else bc.SUCCESS
        ticked = 1
        for i, c in enumerate(node.children):
            st, k = _eval(c, outcome, counter, trace)
            ticked += k
            if st == stop:
                counter[0] += sum(len(Tree(r).leaves()) for r in node.children[i + 1:])
                return st, ticked
        return (bc.SUCCESS if isinstance(node, Sequence) else bc.FAILURE), ticked
    k = counter[0]
    counter[0] += 1
    trace.append(k)
    st = outcome[k]
    return ((bc.FAILURE if st == bc.SUCCESS else bc.SUCCESS) if node.invert else st), 1


def _walk(code, outcome):
    """Follow a program's links in Python as the interpreter's fast path does: from the
    root's first leaf, leaf to leaf, counting each leaf's chain of control nodes."""
    kind, _, _, _, ordinal = bc.unpack_node(code[0::2])
    chain = bc.unpack_chain(code[0::2])
    on_s, on_f = bc.unpack_links(code[1::2])
    pc = 0 if kind[0] >= bc.KIND_CONDITION else int(on_f[0])  # a control node: its first leaf
    trace, ticked = [], 0
    while pc < bc.TARGET_FAILURE:
        assert kind[pc] >= bc.KIND_CONDITION  # links always name leaves
        ticked += 1 + int(chain[pc])
        trace.append(int(ordinal[pc]))
        pc = int(on_s[pc] if outcome[ordinal[pc]] == bc.SUCCESS else on_f[pc])
    return (bc.SUCCESS if pc == bc.TARGET_SUCCESS else bc.FAILURE), ticked, trace


def test_links_mean_what_the_tree_means():
    rng = np.random.default_rng(10)
    forest = random_forest(rng, 1500, p_invert=0.4)
    code, offsets, lengths = compile_many(forest)
    for i in range(forest.n_trees):
        tree = forest.tree(i)
        prog = code[offsets[i]:offsets[i] + 2 * lengths[i]]
        for _ in range(3):
            outcome = rng.integers(0, 2, len(tree.leaves()))
            trace = []
            status, ticked = _eval(tree.root, outcome, [0], trace)
            assert _walk(prog, outcome) == (status, ticked, trace)


def test_ordinals_and_ends():
    code = compile_tree(FORAGING)
    kind, _, _, _, ordinal = bc.unpack_node(code[0::2])
    end, _ = bc.unpack_links(code[1::2])
    leaf = kind >= bc.KIND_CONDITION
    assert ordinal[leaf].tolist() == list(range(10))
    # subtree ends from an independent count of descendants
    sizes = []

    def size(node):
        s = 1 + sum(size(c) for c in getattr(node, "children", ()))
        return s

    for node in FORAGING.nodes():
        sizes.append(size(node))
    idx = np.flatnonzero(~leaf)
    assert (end[idx] == idx + np.array(sizes)[idx]).all()


def test_too_many_nodes():
    n = bc.MAX_NODES + 1
    big = Forest(np.r_[bc.KIND_SEQUENCE, np.full(n - 1, bc.KIND_ACTION)], np.zeros(n),
                 np.r_[0, np.full(n - 1, bc.B_EXPLORE)], np.zeros(n), np.r_[0, np.ones(n - 1)], [0, n])
    with pytest.raises(GebtError, match="at most"):
        compile_many(big.validate())


def test_decompile_rejects_garbage():
    with pytest.raises(InternalError):
        decompile(np.array([1, 2, 3], np.int32))
    bad = compile_tree(FORAGING).copy()
    bad[1] = 99  # root end past the program
    with pytest.raises(InternalError):
        decompile(bad)
    bad = compile_tree(FORAGING).copy()
    bad[5] = int(bc.pack_links(5, 9))  # a leaf link to a wrong leaf
    with pytest.raises(InternalError, match="not the compiler's"):
        decompile(bad)


def test_chain_limit():
    deep = Condition("IsCarrying")
    for _ in range(bc.MAX_CHAIN + 1):
        deep = Sequence(deep)
    with pytest.raises(GebtError, match="in a row"):
        compile_tree(Tree(deep))
    ok = Condition("IsCarrying")
    for _ in range(bc.MAX_CHAIN):
        ok = Sequence(ok)
    assert bc.unpack_chain(compile_tree(Tree(ok))[2 * bc.MAX_CHAIN]) == bc.MAX_CHAIN


def test_a_leaf_s_role_rides_on_its_links_and_changes_nothing_else():
    with_roles = Tree(Selector(Condition("NeighbourObjects", "Food", role="postcondition"),
                               Sequence(Condition("CanMove", role="constraint"), Action("Explore"))))
    plain = Tree(Selector(Condition("NeighbourObjects", "Food"), Sequence(Condition("CanMove"), Action("Explore"))))
    code, bare = compile_tree(with_roles), compile_tree(plain)
    assert bc.unpack_role(code[1::2]).tolist() == [0, bc.ROLE_POSTCONDITION, 0, bc.ROLE_CONSTRAINT, 0]
    assert not bc.unpack_role(bare[1::2]).any()
    assert np.array_equal(code[0::2], bare[0::2])
    assert [x.tolist() for x in bc.unpack_links(code[1::2])] == [x.tolist() for x in bc.unpack_links(bare[1::2])]
    assert code[7] < 0 and code[3] & bc.POSTCONDITION_FLAG  # the constraint flag is the sign bit
    assert decompile(code) == with_roles and decompile(bare) == plain
    assert "CanMove  S->4 F->FAILURE chain=1 constraint" in disassemble(code)
