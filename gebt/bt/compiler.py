"""Behaviour trees to bytecode (the format of :mod:`gebt.kernels.bytecode`).

The compiler works on a :class:`~gebt.bt.tree.Forest` (flat preorder arrays) so that many trees
compile together in a fixed number of numpy operations per tree *level*, whatever the number
of trees: a node's subtree end is the next node no deeper than itself, its parent the last
node one level up before it, and its successor for each status follows from its parent's
(top down, level by level)::

    child c of a Sequence:  on SUCCESS -> next sibling, or the Sequence's own SUCCESS successor
                            on FAILURE -> the Sequence's FAILURE successor
    child c of a Selector:  on FAILURE -> next sibling, or the Selector's own FAILURE successor
                            on SUCCESS -> the Selector's SUCCESS successor
    the root:               TARGET_SUCCESS / TARGET_FAILURE
    child c of a Parallel:  TARGET_SUCCESS / TARGET_FAILURE (the Parallel is a root, and its
                            children are ticked as trees of their own)

A link then names the first leaf of the node it goes to, and each leaf records how many
control nodes precede it in a row (its chain: they are entered on the way to it). An
inverted condition gets its two links swapped, so the interpreter never looks at the invert
bit. Leaves are numbered 0, 1, 2 ... in preorder (the ordinal scripted leaves use).
"""

import numpy as np

from gebt.bt.tree import Forest
from gebt.errors import GebtError, InternalError
from gebt.kernels import bytecode as bc


def _as_forest(trees):
    if isinstance(trees, Forest):
        return trees.validate()  # arrays from anywhere: check them (a few vector operations)
    return Forest.from_trees(trees)


# Forests are compiled in pieces of about this many nodes: the work is linear either way, but
# the gathers stay in cache (a million 30-node trees compile ~3x faster in pieces).
CHUNK_NODES = 1 << 20


def compile_forest(forest):
    """Compile every tree of a forest into one flat program array.

    Returns:
        ``(code, offsets, lengths)``: ``code`` the int32 words of all programs back to back,
        ``offsets[t]`` the index in ``code`` of tree ``t``'s first word, ``lengths[t]`` its
        number of nodes (``2 * lengths[t]`` words).
    """
    f = forest
    if f.n_nodes > CHUNK_NODES and f.n_trees > 1:
        cuts = np.unique(np.searchsorted(f.starts, np.arange(0, f.n_nodes, CHUNK_NODES)))
        cuts = np.append(cuts[cuts < f.n_trees], f.n_trees)
        code = np.empty(bc.WORDS_PER_NODE * f.n_nodes, bc.WORD_DTYPE)
        for a, b in zip(cuts[:-1], cuts[1:]):
            part = f.nodes(np.arange(f.starts[a], f.starts[b]), f.starts[a:b + 1] - f.starts[a])
            w = bc.WORDS_PER_NODE * f.starts[a]
            code[w:w + bc.WORDS_PER_NODE * part.n_nodes] = _compile_piece(part)
        return code, bc.WORDS_PER_NODE * f.starts[:-1], f.sizes.astype(np.int64)
    return _compile_piece(f), bc.WORDS_PER_NODE * f.starts[:-1], f.sizes.astype(np.int64)


def _compile_piece(f):
    n, sizes = f.n_nodes, f.sizes
    if n == 0:
        return np.zeros(0, bc.WORD_DTYPE)
    if sizes.max() > bc.MAX_NODES:
        raise GebtError(f"a tree has {int(sizes.max())} nodes; the bytecode holds at most {bc.MAX_NODES}")
    depth, kind = f.depth, f.kind
    start = np.repeat(f.starts[:-1], sizes)  # first node of each node's tree
    leaf = (kind == bc.KIND_CONDITION) | (kind == bc.KIND_ACTION)
    # A zone is what one tick walks through: a tree, or each child of a root Parallel.
    par_root = kind[start] == bc.KIND_PARALLEL
    zone_start = np.maximum.accumulate(np.where((depth == 0) | ((depth == 1) & par_root), np.arange(n), 0))

    # Nodes grouped by depth, in preorder within a depth (stable sort).
    order = np.argsort(depth, kind="stable")
    max_depth = int(depth[order[-1]])
    bounds = np.searchsorted(depth[order], np.arange(max_depth + 2))
    at = [order[bounds[d]:bounds[d + 1]] for d in range(max_depth + 1)]

    # end: the first later node no deeper than this one. The next tree's root (depth 0) is
    # such a node, so an end never crosses into the next tree; the last tree ends at n.
    end = np.empty(n, np.int64)
    not_deeper = np.zeros(n, bool)
    for d in range(max_depth + 1):
        not_deeper[at[d]] = True  # now: all nodes of depth <= d
        cand = np.flatnonzero(not_deeper)
        k = np.searchsorted(cand, at[d], side="right")
        end[at[d]] = np.append(cand, n)[k]

    # parent: the last node one level up before this one; successors top down. sels: how
    # many Selectors return SUCCESS when the node succeeds (its parent Selector, and so on up
    # while the success completes the parent: a Sequence's last child, a Selector's any).
    succ_s = np.full(n, bc.TARGET_SUCCESS, np.int64)
    succ_f = np.full(n, bc.TARGET_FAILURE, np.int64)
    sels = np.zeros(n, np.int64)
    for d in range(1, max_depth + 1):
        cur, up = at[d], at[d - 1]
        par = up[np.searchsorted(up, cur) - 1]
        has_next = end[cur] < end[par]
        nxt = end[cur] - start[cur]
        pk = kind[par]
        succ_s[cur] = np.where((pk == bc.KIND_SEQUENCE) & has_next, nxt, succ_s[par])
        succ_f[cur] = np.where((pk == bc.KIND_SELECTOR) & has_next, nxt, succ_f[par])
        sels[cur] = np.where(pk == bc.KIND_SELECTOR, 1 + sels[par],
                             np.where((pk == bc.KIND_SEQUENCE) & ~has_next, sels[par], 0))

    # Links name the first leaf of the node they go to (the control nodes on the way are
    # counted by that leaf's chain); every subtree holds a leaf, so the first leaf at or
    # after a node is inside its subtree.
    first_leaf = np.minimum.accumulate(np.where(leaf, np.arange(n), n)[::-1])[::-1]
    for succ in (succ_s, succ_f):
        go = succ < bc.TARGET_FAILURE
        succ[go] = first_leaf[(start + succ)[go]] - start[go]
    prev_leaf = np.maximum.accumulate(np.where(leaf, np.arange(n), -1))
    prev_leaf = np.concatenate([[-1], prev_leaf[:-1]])
    chain = np.where(leaf, np.arange(n) - np.maximum(prev_leaf + 1, zone_start), 0)
    if chain.max() > bc.MAX_CHAIN:
        raise GebtError(f"a tree nests more than {bc.MAX_CHAIN} control nodes in a row before a leaf")

    inv = f.invert.astype(bool) & leaf
    on_s = np.where(inv, succ_f, succ_s)
    on_f = np.where(inv, succ_s, succ_f)
    leaves_before = np.cumsum(leaf) - leaf  # leaves before each node, all trees
    ordinal = leaves_before - leaves_before[start]
    if ordinal.max(initial=0) >= bc.MAX_LEAVES:
        raise GebtError(f"a tree has more than {bc.MAX_LEAVES} leaves; the bytecode numbers at most that many")
    if sels.max(initial=0) > bc.MAX_SELECTORS:
        raise GebtError(f"a leaf's success completes more than {bc.MAX_SELECTORS} Selectors at once")
    # A Parallel's ordinal field holds its number of children (the nodes one level down).
    ordinal = np.where(kind == bc.KIND_PARALLEL, np.bincount(start[depth == 1], minlength=n), ordinal)
    if ordinal.max(initial=0) > bc.MAX_PARALLEL_CHILDREN:
        raise GebtError(f"a parallel has more than {bc.MAX_PARALLEL_CHILDREN} children")
    word0 = bc.pack_node(kind, inv, np.where(leaf, f.behaviour, 0), np.where(leaf, f.obj, bc.OBJ_NONE),
                         np.where(leaf | (kind == bc.KIND_PARALLEL), ordinal, 0), chain, np.where(leaf, sels, 0))
    word1 = np.where(leaf, bc.pack_links(on_s, on_f, f.role), bc.pack_links(end - start, first_leaf - start))
    code = np.empty(2 * n, bc.WORD_DTYPE)
    code[0::2] = word0
    code[1::2] = word1
    return code


def compile_many(trees):
    """Compile many trees (:class:`~gebt.bt.tree.Tree`, canonical JSON dicts, or a Forest).

    Returns:
        ``(code, offsets, lengths)`` as :func:`compile_forest`: one flat ``int32`` array with
        the programs back to back, each program's first word, and each program's node count.
    """
    return compile_forest(_as_forest(trees))


def compile_tree(tree):
    """Compile one tree (:class:`~gebt.bt.tree.Tree`, node, or canonical JSON dict or string)."""
    code, _, _ = compile_forest(Forest.from_trees([tree]))
    return code


def decompile(code):
    """The :class:`~gebt.bt.tree.Tree` of one program (inverse of :func:`compile_tree`).

    Rebuilds the tree from the node kinds and subtree ends, then checks that every word is
    what the compiler makes of that tree (InternalError otherwise): a validator for programs
    read back from the device.
    """
    code = np.asarray(code, np.int64)
    if code.ndim != 1 or len(code) % 2 or len(code) == 0:
        raise InternalError("a program is a non-empty flat array of 2 words per node")
    kind, inv, beh, obj, _ = bc.unpack_node(code[0::2])
    end, _ = bc.unpack_links(code[1::2])
    n = len(kind)
    depth = np.zeros(n, np.int32)
    open_ends = []  # ends of the control nodes enclosing the current node
    for i in range(n):
        while open_ends and open_ends[-1] <= i:
            open_ends.pop()
        depth[i] = len(open_ends)
        if kind[i] in (bc.KIND_SEQUENCE, bc.KIND_SELECTOR, bc.KIND_PARALLEL):
            if not i < end[i] <= (open_ends[-1] if open_ends else n):
                raise InternalError(f"node {i}: subtree end {int(end[i])} out of range")
            open_ends.append(int(end[i]))
    if depth[1:].min(initial=1) == 0:
        raise InternalError("a program holds more than one tree")
    role = np.where(np.isin(kind, (bc.KIND_CONDITION, bc.KIND_ACTION)), bc.unpack_role(code[1::2]), bc.ROLE_NONE)
    tree = Forest(kind, inv, beh, obj, depth, [0, n], role).validate().tree(0)
    if not np.array_equal(compile_tree(tree), code.astype(np.uint32).view(np.int32)):
        raise InternalError("a program whose links, ordinals or chains are not the compiler's")
    return tree


def disassemble(code):
    """A readable listing of one program, one node a line (for debugging)."""
    code = np.asarray(code)
    kind, inv, beh, obj, ordl = bc.unpack_node(code[0::2])
    chain = bc.unpack_chain(code[0::2])
    a, b = bc.unpack_links(code[1::2])
    role = bc.unpack_role(code[1::2])

    def target(t):
        return {bc.TARGET_SUCCESS: "SUCCESS", bc.TARGET_FAILURE: "FAILURE"}.get(int(t), str(int(t)))

    lines = []
    for i in range(len(kind)):
        if kind[i] == bc.KIND_PARALLEL:
            lines.append(f"{i:4d}  {'parallel':<9} end={int(a[i])} children={int(ordl[i])}")
        elif kind[i] < bc.KIND_CONDITION:
            lines.append(f"{i:4d}  {bc.KIND_NAMES[kind[i]]:<9} end={int(a[i])} first_leaf={int(b[i])}")
        else:
            o = "" if obj[i] == bc.OBJ_NONE else " " + bc.OBJECTS[obj[i]]
            lines.append(
                f"{i:4d}  {bc.KIND_NAMES[kind[i]]:<9} #{int(ordl[i])} {'NOT ' if inv[i] else ''}"
                f"{bc.BEHAVIOURS[beh[i]]}{o}  S->{target(a[i])} F->{target(b[i])} chain={int(chain[i])}"
                + (f" {bc.ROLES[role[i]]}" if role[i] else "")
            )
    return "\n".join(lines) + "\n"
