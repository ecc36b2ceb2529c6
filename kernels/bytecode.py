"""The behaviour-tree bytecode format: the one owner of opcodes, ids and operand layout.

The compiler (``gebt.bt.compiler``) writes programs in this format and the interpreter
(``gebt.kernels.interpreter``) reads them; neither defines any of these numbers itself.

A program is the preorder list of a tree's nodes, two ``int32`` words per node:

``word0`` (the node)::

    bits  0-1   kind          KIND_SEQUENCE | KIND_SELECTOR | KIND_CONDITION | KIND_ACTION
    bit   2     invert        condition leaves: an Inverter decorator; on a control node of
                              kind bits KIND_SEQUENCE it marks a Parallel (KIND_PARALLEL)
    bits  3-7   behaviour     BEHAVIOURS index (leaves), 0 for control nodes
    bits  8-10  object        OBJECTS index (leaves), OBJ_NONE when absent
    bits 11-22  leaf ordinal  0, 1, 2 ... in preorder (leaves, at most 4096 a program);
                              used by scripted leaves and Explore's draws; a Parallel's
                              number of children
    bits 23-26  selectors     leaves: how many Selectors return SUCCESS when this leaf's
                              (inverted) status is SUCCESS: the ancestors its success
                              completes, up to the first Sequence it does not finish (BT
                              feedback, BeTr-GEESE); 0 for control nodes
    bits 27-31  chain         leaves: the control nodes just before this leaf in preorder
                              (the ancestors it is the first leaf of), 0 for control nodes

``word1`` (the links), program-relative node indices::

    control: bits 0-14 = end         one past the last node of this node's subtree
             bits 16-30 = first leaf the first leaf of this node's subtree
    leaf:    bits 0-14 = on_success, bits 16-30 = on_failure
             where execution goes next, as the *first leaf* of the node it goes to;
             TARGET_SUCCESS / TARGET_FAILURE end the tick
             bit 15 = POSTCONDITION_FLAG, bit 31 = CONSTRAINT_FLAG: the leaf's role in a
             PPA tree (BeTr-GEESE's [PostCnd] / [Cnstr] tags), read only by the intended BT
             feedback: +1 when a postcondition's own status is SUCCESS, -2 when a
             constraint's is FAILURE; 0 on control nodes

Because a tick is a short-circuit walk, each leaf carries its successor for each status
(already swapped when inverted), so the interpreter is a flat loop: no stack, no recursion.
A control node only has to be *entered*: a Selector goes to its first child; a Sequence goes
to its first child, or, when the agent's previous tick ended RUNNING at a leaf inside this
Sequence's subtree (memory), to the child that holds that leaf. RUNNING ends the tick at
once, because every ancestor of a RUNNING child returns RUNNING.

Entering a control node without memory just goes down to its first leaf, through the
control nodes in between, which in preorder are consecutive and come right before that leaf:
so links name the leaf itself, and the leaf's ``chain`` says how many control nodes were
entered on the way (a link's real target node is ``leaf - chain``, the root is node 0). A tick
with no RUNNING behind it therefore visits leaves only, with no branch on the node kind;
a tick that follows a RUNNING one walks the control nodes from ``leaf - chain`` to honour
Sequence memory.

A Parallel (py_trees' ``Parallel`` with the ``SuccessOnAll`` policy, synchronised) may only
be a program's root, node 0: its children are sub-roots, compiled as if each were a tree of
its own (their links end the child's tick with TARGET_SUCCESS / TARGET_FAILURE, their
leaves' chains count from the child's first node). A tick of it ticks every child in order
(a child that succeeded while the Parallel kept RUNNING is not ticked again), then returns
FAILURE if any child failed, SUCCESS if all succeeded, RUNNING otherwise. Each child keeps
its own running leaf and last status (``ProgramBuffer``'s ``child_leaf`` / ``child_status``,
``parallel_slots`` children per agent). Nothing the grammar derives holds one: it is how a
static test gives an agent several sampled trees at once (BeTr-GEESE).

Per agent the interpreter keeps one running-leaf index (NO_LEAF when the previous tick did
not end RUNNING) and the last root status (INVALID until the first tick after a program is
loaded). Selectors restarting and Sequences resuming through that one index reproduce
py_trees 2.x exactly (checked by tests/test_differential.py).
"""

import numpy as np

# Node kinds.
KIND_SEQUENCE = 0
KIND_SELECTOR = 1
KIND_CONDITION = 2
KIND_ACTION = 3
# A Parallel: only at a program's root, stored as a KIND_SEQUENCE node with PARALLEL_FLAG set.
KIND_PARALLEL = 4
KIND_NAMES = ("sequence", "selector", "condition", "action", "parallel")

# Tick statuses (what leaves return and what a tick ends with).
SUCCESS = 0
FAILURE = 1
RUNNING = 2
# Never returned by a leaf: the root status of an agent that has not been ticked since its
# program was (re)loaded (py_trees' INVALID).
INVALID = 3
STATUS_NAMES = ("SUCCESS", "FAILURE", "RUNNING", "INVALID")

# Conditions first, then actions: the ids are stable, append only.
CONDITIONS = (
    "NeighbourObjects",
    "IsDropable",
    "IsVisitedBefore",
    "IsCarrying",
    "IsInPartialAttached",
    # BeTr-GEESE's (../shared/BETR.md): PPA constraints and the always-true postcondition.
    "CanMove",
    "IsCarryable",
    "DummyNode",
)
ACTIONS = (
    "MoveTowards",
    "Explore",
    "CompositeSingleCarry",
    "CompositeDrop",
    "MoveAway",
    "CompositeMultipleCarry",
    "CompositeDropPartial",
    "CompositeDropCue",
    "CompositePickCue",
    "CompositeSendSignal",
    "CompositeReceiveSignal",
)
BEHAVIOURS = CONDITIONS + ACTIONS
BEHAVIOUR_ID = {name: i for i, name in enumerate(BEHAVIOURS)}

# Object types a leaf can name; OBJ_NONE is "no argument".
OBJECTS = ("None", "Hub", "Sites", "Obstacles", "Food", "Debris", "Signal", "Cue")
OBJECT_ID = {name: i for i, name in enumerate(OBJECTS)}
OBJ_NONE = 0
OBJ_HUB = 1
OBJ_SITES = 2
OBJ_OBSTACLES = 3
OBJ_FOOD = 4
OBJ_DEBRIS = 5
OBJ_SIGNAL = 6
OBJ_CUE = 7

# Behaviour ids, for the device's dispatch.
B_NEIGHBOUR_OBJECTS = BEHAVIOUR_ID["NeighbourObjects"]
B_IS_DROPABLE = BEHAVIOUR_ID["IsDropable"]
B_IS_VISITED_BEFORE = BEHAVIOUR_ID["IsVisitedBefore"]
B_IS_CARRYING = BEHAVIOUR_ID["IsCarrying"]
B_IS_IN_PARTIAL_ATTACHED = BEHAVIOUR_ID["IsInPartialAttached"]
B_CAN_MOVE = BEHAVIOUR_ID["CanMove"]
B_IS_CARRYABLE = BEHAVIOUR_ID["IsCarryable"]
B_DUMMY_NODE = BEHAVIOUR_ID["DummyNode"]
B_MOVE_TOWARDS = BEHAVIOUR_ID["MoveTowards"]
B_EXPLORE = BEHAVIOUR_ID["Explore"]
B_COMPOSITE_SINGLE_CARRY = BEHAVIOUR_ID["CompositeSingleCarry"]
B_COMPOSITE_DROP = BEHAVIOUR_ID["CompositeDrop"]
B_MOVE_AWAY = BEHAVIOUR_ID["MoveAway"]
B_COMPOSITE_MULTIPLE_CARRY = BEHAVIOUR_ID["CompositeMultipleCarry"]
B_COMPOSITE_DROP_PARTIAL = BEHAVIOUR_ID["CompositeDropPartial"]
B_COMPOSITE_DROP_CUE = BEHAVIOUR_ID["CompositeDropCue"]
B_COMPOSITE_PICK_CUE = BEHAVIOUR_ID["CompositePickCue"]
B_COMPOSITE_SEND_SIGNAL = BEHAVIOUR_ID["CompositeSendSignal"]
B_COMPOSITE_RECEIVE_SIGNAL = BEHAVIOUR_ID["CompositeReceiveSignal"]

WORDS_PER_NODE = 2
WORD_DTYPE = np.int32

# Link targets that end the tick with the root's status.
TARGET_SUCCESS = 0x7FFF
TARGET_FAILURE = 0x7FFE
MAX_NODES = 0x7FFD  # program-relative indices must stay below the two end targets
# The per-agent running-leaf slot when the previous tick did not end RUNNING.
NO_LEAF = -1

KIND_MASK = 0x3
INVERT_SHIFT = 2
BEHAVIOUR_SHIFT = 3
BEHAVIOUR_MASK = 0x1F
OBJECT_SHIFT = 8
OBJECT_MASK = 0x7
ORDINAL_SHIFT = 11
ORDINAL_MASK = 0xFFF
MAX_LEAVES = ORDINAL_MASK + 1
SELECTORS_SHIFT = 23
SELECTORS_MASK = 0xF
MAX_SELECTORS = SELECTORS_MASK
CHAIN_SHIFT = 27
CHAIN_MASK = 0x1F
MAX_CHAIN = CHAIN_MASK  # at most this many control nodes in a row without a leaf
LINK_MASK = 0x7FFF
FAILURE_SHIFT = 16
# Leaf roles (word1's two top bits of each half), as the tree model names them.
ROLES = (None, "postcondition", "constraint")
ROLE_NONE, ROLE_POSTCONDITION, ROLE_CONSTRAINT = 0, 1, 2
POSTCONDITION_FLAG = 1 << 15
CONSTRAINT_FLAG = 1 << 31
FIRST_LEAF_SHIFT = 16  # control nodes' word1
PARALLEL_FLAG = 1 << INVERT_SHIFT  # on a control node: a Parallel
MAX_PARALLEL_CHILDREN = ORDINAL_MASK


def _as_word(value):
    # Reinterpret the unsigned 32-bit pattern as int32 (bit 31 may be set).
    return value.astype(np.uint32).view(np.int32) if value.ndim else np.int32(np.uint32(value).view(np.int32))


def pack_node(kind, invert=0, behaviour=0, obj=OBJ_NONE, ordinal=0, chain=0, selectors=0):
    """word0 of a node (works elementwise on numpy arrays). A KIND_PARALLEL node is written as
    KIND_SEQUENCE with PARALLEL_FLAG; its ``ordinal`` is its number of children."""
    kind = np.asarray(kind, np.int64)
    par = kind == KIND_PARALLEL
    return _as_word(
        (np.where(par, KIND_SEQUENCE, kind) & KIND_MASK)
        | ((np.where(par, 1, np.asarray(invert, np.int64)) & 1) << INVERT_SHIFT)
        | ((np.asarray(behaviour, np.int64) & BEHAVIOUR_MASK) << BEHAVIOUR_SHIFT)
        | ((np.asarray(obj, np.int64) & OBJECT_MASK) << OBJECT_SHIFT)
        | ((np.asarray(ordinal, np.int64) & ORDINAL_MASK) << ORDINAL_SHIFT)
        | ((np.asarray(selectors, np.int64) & SELECTORS_MASK) << SELECTORS_SHIFT)
        | ((np.asarray(chain, np.int64) & CHAIN_MASK) << CHAIN_SHIFT)
    )


def pack_links(on_success, on_failure=0, role=ROLE_NONE):
    """word1 of a node: a leaf's two successors and its role (ROLE_*), or a control node's
    (end, first leaf)."""
    role = np.asarray(role, np.int64)
    value = (
        (np.asarray(on_success, np.int64) & LINK_MASK)
        | ((np.asarray(on_failure, np.int64) & LINK_MASK) << FAILURE_SHIFT)
        | np.where(role == ROLE_POSTCONDITION, POSTCONDITION_FLAG, 0)
        | np.where(role == ROLE_CONSTRAINT, CONSTRAINT_FLAG, 0)
    )
    return _as_word(value)


def unpack_node(word0):
    """(kind, invert, behaviour, object, ordinal) of a word0 value or array (a Parallel: kind
    KIND_PARALLEL, invert 0, ordinal its number of children)."""
    w = np.asarray(word0, np.int64) & 0xFFFFFFFF
    kind = w & KIND_MASK
    flag = (w >> INVERT_SHIFT) & 1
    par = (kind == KIND_SEQUENCE) & (flag == 1)
    return (
        np.where(par, KIND_PARALLEL, kind),
        np.where(par, 0, flag),
        (w >> BEHAVIOUR_SHIFT) & BEHAVIOUR_MASK,
        (w >> OBJECT_SHIFT) & OBJECT_MASK,
        (w >> ORDINAL_SHIFT) & ORDINAL_MASK,
    )


def unpack_selectors(word0):
    """The selectors field of a word0 value or array (see the module docstring)."""
    return ((np.asarray(word0, np.int64) & 0xFFFFFFFF) >> SELECTORS_SHIFT) & SELECTORS_MASK


def unpack_chain(word0):
    """The chain field of a word0 value or array (see the module docstring)."""
    return ((np.asarray(word0, np.int64) & 0xFFFFFFFF) >> CHAIN_SHIFT) & CHAIN_MASK


def unpack_links(word1):
    """(on_success or end, on_failure or first leaf) of a word1 value or array."""
    w = np.asarray(word1, np.int64) & 0xFFFFFFFF
    return w & LINK_MASK, (w >> FAILURE_SHIFT) & LINK_MASK


def unpack_role(word1):
    """A leaf's role (ROLE_*) from its word1 value or array."""
    w = np.asarray(word1, np.int64) & 0xFFFFFFFF
    return np.where(w & CONSTRAINT_FLAG, ROLE_CONSTRAINT, np.where(w & POSTCONDITION_FLAG, ROLE_POSTCONDITION, ROLE_NONE))


def parallel_children(code, offsets):
    """Per program (first words ``offsets`` in ``code``): its root Parallel's number of
    children, 0 when the root is not a Parallel."""
    roots = np.asarray(code, np.int64)[np.asarray(offsets, np.int64)] & 0xFFFFFFFF
    par = (roots & (KIND_MASK | PARALLEL_FLAG)) == (KIND_SEQUENCE | PARALLEL_FLAG)
    return np.where(par, (roots >> ORDINAL_SHIFT) & ORDINAL_MASK, 0)
