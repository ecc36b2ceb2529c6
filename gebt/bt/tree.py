"""The canonical behaviour-tree model: JSON in and out, validation, and the exports.

A tree is made of two kinds of control node, :class:`Sequence` and :class:`Selector`, and two
kinds of leaf (execution node), :class:`Condition` and :class:`Action`; a condition may carry
an ``invert`` flag (an Inverter decorator around it). A :class:`Parallel` may be the root (and
only the root): it ticks several trees side by side, as a static test gives an agent all its
sampled trees (BeTr-GEESE); the grammar never derives one. Its canonical JSON form
(docs/MODEL.md §1) is the exchange format of the whole project::

    {"type": "sequence" | "selector" | "parallel", "children": [...]}
    {"type": "condition" | "action", "behavior": "IsCarrying", "object": "Food" | null,
     "invert": false, "role": "postcondition" | "constraint"}   (role: optional)

Behaviour and object names, and their numeric ids, come from :mod:`gebt.kernels.bytecode`, the one
owner of the bytecode format. Besides single :class:`Tree` objects this module has a
:class:`Forest`: many trees as flat preorder numpy arrays, the form the compiler works on in
bulk and the form :func:`random_forest` generates directly (a million random trees in
seconds, without a Python object per node).

Exports: :meth:`Tree.to_json`, :meth:`Tree.to_dot` (the paper's Figure 5 style),
:meth:`Tree.to_svg` / :meth:`Tree.to_png` (through Graphviz ``dot``),
:meth:`Tree.to_btcpp_xml` (BehaviorTree.CPP v4 / Groot2) and :meth:`Tree.to_ascii`.
"""

import json
import shutil
import subprocess
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from gebt.errors import GebtError, InternalError
from gebt.kernels import bytecode as bc

CONTROL_TYPES = ("sequence", "selector", "parallel")
LEAF_TYPES = ("condition", "action")
OBJECT_NAMES = bc.OBJECTS[1:]  # "None" (index 0) is spelled null in JSON
# Deeper JSON nesting is refused rather than risking Python's recursion limit; evolved trees
# are a few levels deep (the mapper's max_depth is 10 derivation levels).
MAX_NESTING = 200


class Node:
    """Base of the four node classes. Nodes are immutable and compare by value."""

    __slots__ = ()
    kind = None

    @property
    def is_leaf(self):
        """True for conditions and actions, False for control nodes."""
        return self.kind in LEAF_TYPES


class Composite(Node):
    """A control node: an ordered, non-empty tuple of children."""

    __slots__ = ("children",)

    def __init__(self, *children):
        if len(children) == 1 and isinstance(children[0], (list, tuple)):
            children = tuple(children[0])
        if not children:
            raise GebtError(f"a {self.kind} needs at least one child")
        for c in children:
            if not isinstance(c, Node):
                raise GebtError(f"a {self.kind}'s children must be tree nodes, not {type(c).__name__}")
            if isinstance(c, Parallel):
                raise GebtError("a parallel can only be the root of a tree, not a child")
        _set(self, "children", tuple(children))

    def __setattr__(self, name, value):
        raise AttributeError("tree nodes are immutable")

    def __eq__(self, other):
        return type(self) is type(other) and self.children == other.children

    def __hash__(self):
        return hash((self.kind, self.children))

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(map(repr, self.children))})"


class Sequence(Composite):
    """Ticks its children in order until one does not succeed (memory: resumes a RUNNING child)."""

    __slots__ = ()
    kind = "sequence"


class Selector(Composite):
    """Ticks its children in order until one does not fail (no memory: restarts every tick)."""

    __slots__ = ()
    kind = "selector"


class Parallel(Composite):
    """Ticks all its children every tick (py_trees' ``Parallel``, policy ``SuccessOnAll`` with
    ``synchronise``: a child that succeeded is not ticked again while the Parallel is RUNNING):
    FAILURE if any child failed, SUCCESS once all have succeeded, RUNNING otherwise. Only a
    tree's root may be a Parallel."""

    __slots__ = ()
    kind = "parallel"


class Leaf(Node):
    """An execution node: a behaviour name and an optional object type.

    ``role`` is its part in a PPA tree (BeTr-GEESE's grammar tags): ``"postcondition"``,
    ``"constraint"`` or None. Only the intended BT feedback (``fitness.feedback: intended``)
    reads it; ticks, exports and equality of behaviour are otherwise the same.
    """

    __slots__ = ("behaviour", "object", "invert", "role")
    names = ()

    def __init__(self, behaviour, object=None, invert=False, role=None):
        if behaviour not in self.names:
            raise GebtError(
                f"unknown {self.kind} {behaviour!r} (known: {', '.join(self.names)})"
            )
        if object is not None and object not in OBJECT_NAMES:
            raise GebtError(
                f"unknown object {object!r} for {behaviour} (known: {', '.join(OBJECT_NAMES)}, or null)"
            )
        if not isinstance(invert, (bool, np.bool_)):
            raise GebtError(f"invert of {behaviour} must be true or false, not {invert!r}")
        if invert and self.kind != "condition":
            raise GebtError(f"only conditions can be inverted, not the action {behaviour}")
        if role not in bc.ROLES:
            raise GebtError(f"role of {behaviour} must be one of {', '.join(map(str, bc.ROLES[1:]))} or null, not {role!r}")
        _set(self, "behaviour", behaviour)
        _set(self, "object", object)
        _set(self, "invert", bool(invert))
        _set(self, "role", role)

    def __setattr__(self, name, value):
        raise AttributeError("tree nodes are immutable")

    @property
    def behaviour_id(self):
        """The behaviour's index in the bytecode's behaviour table."""
        return bc.BEHAVIOUR_ID[self.behaviour]

    @property
    def object_id(self):
        """The object's index in the bytecode's object table (``None`` has its own)."""
        return bc.OBJ_NONE if self.object is None else bc.OBJECT_ID[self.object]

    @property
    def label(self):
        """``"IsCarrying Food"``, with ``"NOT "`` in front when inverted and the role, if any,
        after it (``"CanMove [constraint]"``)."""
        text = self.behaviour if self.object is None else f"{self.behaviour} {self.object}"
        text = f"NOT {text}" if self.invert else text
        return f"{text} [{self.role}]" if self.role else text

    def __eq__(self, other):
        return (
            type(self) is type(other)
            and self.behaviour == other.behaviour
            and self.object == other.object
            and self.invert == other.invert
            and self.role == other.role
        )

    def __hash__(self):
        return hash((self.kind, self.behaviour, self.object, self.invert, self.role))

    def __repr__(self):
        extra = f", {self.object!r}" if self.object is not None else ""
        extra += ", invert=True" if self.invert else ""
        extra += f", role={self.role!r}" if self.role else ""
        return f"{type(self).__name__}({self.behaviour!r}{extra})"


def _set(obj, name, value):
    object.__setattr__(obj, name, value)


class Condition(Leaf):
    """A condition leaf (behaviour ids below ``len(CONDITIONS)``)."""

    __slots__ = ()
    kind = "condition"
    names = bc.CONDITIONS


class Action(Leaf):
    """An action leaf."""

    __slots__ = ()
    kind = "action"
    names = bc.ACTIONS


_LEAF_CLASS = {"condition": Condition, "action": Action}
_CONTROL_CLASS = {"sequence": Sequence, "selector": Selector, "parallel": Parallel}
_KIND_ID = {"sequence": bc.KIND_SEQUENCE, "selector": bc.KIND_SELECTOR,
            "condition": bc.KIND_CONDITION, "action": bc.KIND_ACTION, "parallel": bc.KIND_PARALLEL}


# --------------------------------------------------------------------------------------------
# JSON
# --------------------------------------------------------------------------------------------


def _node_from_json(d, path, nesting):
    if nesting > MAX_NESTING:
        raise GebtError(f"{path}: tree nested deeper than {MAX_NESTING} levels")
    if not isinstance(d, dict):
        raise GebtError(f"{path}: a tree node must be a JSON object, not {type(d).__name__}")
    kind = d.get("type")
    if kind in CONTROL_TYPES:
        if kind == "parallel" and nesting:
            raise GebtError(f"{path}: a parallel can only be the root of a tree")
        extra = set(d) - {"type", "children"}
        if extra:
            raise GebtError(f"{path}: unexpected key(s) {', '.join(sorted(extra))} in a {kind}")
        children = d.get("children")
        if not isinstance(children, list) or not children:
            raise GebtError(f"{path}: a {kind} needs a non-empty list of children")
        return _CONTROL_CLASS[kind](
            *(_node_from_json(c, f"{path}.children[{i}]", nesting + 1) for i, c in enumerate(children))
        )
    if kind in LEAF_TYPES:
        extra = set(d) - {"type", "behavior", "object", "invert", "role"}
        if extra:
            raise GebtError(f"{path}: unexpected key(s) {', '.join(sorted(extra))} in a {kind}")
        if "behavior" not in d:
            raise GebtError(f"{path}: a {kind} needs a \"behavior\"")
        try:
            return _LEAF_CLASS[kind](d["behavior"], d.get("object"), d.get("invert", False), d.get("role"))
        except GebtError as exc:
            raise GebtError(f"{path}: {exc}") from None
    raise GebtError(
        f"{path}: \"type\" must be one of {', '.join(CONTROL_TYPES + LEAF_TYPES)}, not {kind!r}"
    )


def node_to_json(node):
    """The canonical JSON dict of a node (and its subtree)."""
    if isinstance(node, Composite):
        return {"type": node.kind, "children": [node_to_json(c) for c in node.children]}
    out = {"type": node.kind, "behavior": node.behaviour, "object": node.object, "invert": node.invert}
    if node.role:  # written only when set: trees without roles keep their JSON
        out["role"] = node.role
    return out


def tree_of(data):
    """The canonical tree in a file's JSON ``data``: the data itself, or the ``tree`` of a
    mapper result or of a sampled tree's file (``sampled/*.json`` of a run folder, which adds
    its fitness and genome)."""
    if isinstance(data, dict) and "type" not in data and "tree" in data:
        if data.get("invalid") or data["tree"] is None:
            raise GebtError("the genome is invalid: it has no tree")
        data = data["tree"]
    return data


def read_tree_file(path, other=""):
    """The :class:`Tree` in the file the user named: canonical JSON (a bare tree, a mapper
    result or a run folder's ``sampled/*.json``), BehaviorTree.CPP XML (``.xml``), or ``-``
    for JSON on standard input. Every problem is one GebtError that names the file; ``other``
    adds what else the caller accepts to the text for a missing file (``" or 'handcoded'"``)."""
    from gebt.errors import read_text

    name = "<stdin>" if str(path) == "-" else str(path)
    text = read_text(path, "tree file", missing=f"tree file not found: {path} (give a canonical JSON tree "
                                                f"file or a BehaviorTree.CPP XML file{other})")
    try:
        if name.lower().endswith(".xml"):
            from gebt.bt.btcpp import from_btcpp_xml

            return from_btcpp_xml(text)
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise GebtError(f"not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})") from None
        return from_json(tree_of(data))
    except GebtError as exc:
        raise GebtError(f"{name}: {exc}") from None


def from_json(data):
    """A :class:`Tree` from its canonical JSON: a dict, or a JSON string.

    Raises :class:`~gebt.errors.GebtError` with the path of the offending node
    (``tree.children[2].behavior: ...``) when the input is not a valid tree.
    """
    if isinstance(data, Tree):
        return data
    if isinstance(data, (str, bytes)):
        try:
            data = json.loads(data)
        except json.JSONDecodeError as exc:
            raise GebtError(f"tree: not valid JSON ({exc})") from None
    return Tree(_node_from_json(data, "tree", 0))


def parallel_width(tree):
    """The number of children of a tree's root Parallel (0 when the root is something else):
    the per-agent state a program buffer must keep for it. ``tree``: a Tree, node or
    canonical JSON dict."""
    if isinstance(tree, dict):
        return len(tree.get("children", ())) if tree.get("type") == "parallel" else 0
    root = tree.root if isinstance(tree, Tree) else tree
    return len(root.children) if isinstance(root, Parallel) else 0


def from_phenotype(result):
    """A :class:`Tree` from a mapper result (``.invalid``, ``.tree``) or its canonical tree dict."""
    if isinstance(result, (dict, str, bytes, Tree)):
        return from_json(result)
    if getattr(result, "invalid", False) or getattr(result, "tree", None) is None:
        raise GebtError("the genome is invalid: it has no phenotype (behaviour tree)")
    return from_json(result.tree)


# --------------------------------------------------------------------------------------------
# The tree
# --------------------------------------------------------------------------------------------


class Tree:
    """One behaviour tree: its root node plus views and exports.

    Args:
        root: a :class:`Node` (usually a :class:`Composite`; a lone leaf is a valid tree too)
    """

    __slots__ = ("root",)

    def __init__(self, root):
        if isinstance(root, Tree):
            root = root.root
        if not isinstance(root, Node):
            raise GebtError(f"a tree's root must be a tree node, not {type(root).__name__}")
        self.root = root

    from_json = staticmethod(from_json)
    from_phenotype = staticmethod(from_phenotype)

    def __eq__(self, other):
        return isinstance(other, Tree) and self.root == other.root

    def __hash__(self):
        return hash(self.root)

    def __repr__(self):
        return f"Tree({self.root!r})"

    # -- structure --------------------------------------------------------------------------

    def walk(self):
        """``(node, depth)`` for every node in preorder (the bytecode's node order); root depth 0."""
        stack = [(self.root, 0)]
        while stack:
            node, depth = stack.pop()
            yield node, depth
            if isinstance(node, Composite):
                stack.extend((c, depth + 1) for c in reversed(node.children))

    def nodes(self):
        """All nodes in preorder."""
        return [n for n, _ in self.walk()]

    def leaves(self):
        """The leaves in preorder; a leaf's position here is its bytecode ordinal."""
        return [n for n, _ in self.walk() if isinstance(n, Leaf)]

    @property
    def size(self):
        """Number of nodes (an inverted condition is one node, as in the bytecode)."""
        return sum(1 for _ in self.walk())

    @property
    def depth(self):
        """Number of node levels: 1 for a lone leaf."""
        return 1 + max(d for _, d in self.walk())

    def behaviours(self):
        """The distinct behaviour names among the leaves (for diversity fitness)."""
        return sorted({leaf.behaviour for leaf in self.leaves()}, key=bc.BEHAVIOUR_ID.get)

    # -- JSON -------------------------------------------------------------------------------

    def to_json(self):
        """The canonical JSON dict (docs/MODEL.md §1)."""
        return node_to_json(self.root)

    def to_json_str(self, indent=None):
        """The canonical JSON of the tree as text."""
        return json.dumps(self.to_json(), indent=indent)

    # -- names used by DOT and BT.CPP -------------------------------------------------------

    def _names(self):
        """Paper-style names: ``RootSelector``, then ``Sequence3``, ``Selector7`` (preorder index)."""
        names = []
        for i, (node, _) in enumerate(self.walk()):
            if isinstance(node, Composite):
                names.append(f"Root{node.kind.title()}" if i == 0 else f"{node.kind.title()}{i}")
            else:
                names.append(node.label)
        return names

    def _edges(self):
        """(parent index, child index) pairs in preorder."""
        edges, open_ = [], []  # open_: indices of the ancestors of the current node, by depth
        for i, (_node, depth) in enumerate(self.walk()):
            del open_[depth:]
            if open_:
                edges.append((open_[-1], i))
            open_.append(i)
        return edges

    # -- Graphviz ---------------------------------------------------------------------------

    def to_dot(self, name="BT"):
        """Graphviz DOT in the style of the paper's Figure 5.

        Selectors are blue hexagons, sequences orange rectangles, a parallel a green
        parallelogram, execution nodes (conditions and actions) grey ellipses; children are
        drawn left to right in tick order.
        """
        style = {
            "parallel": 'shape=parallelogram, style=filled, fillcolor="#93c47d", color="#38761d"',
            "selector": 'shape=hexagon, style=filled, fillcolor="#6fa8dc", color="#3d6a99"',
            "sequence": 'shape=box, style=filled, fillcolor="#f6b26b", color="#b45f06"',
            "leaf": 'shape=ellipse, style=filled, fillcolor="#d9d9d9", color="#7f7f7f"',
        }
        lines = [
            f"digraph {_dot_id(name)} {{",
            "    graph [ordering=out, rankdir=TB, nodesep=0.3, ranksep=0.5];",
            '    node [fontname="Helvetica", fontsize=11];',
            "    edge [arrowsize=0.6];",
        ]
        for i, ((node, _), label) in enumerate(zip(self.walk(), self._names())):
            s = style["leaf"] if isinstance(node, Leaf) else style[node.kind]
            lines.append(f"    n{i} [label={_dot_quote(label)}, {s}];")
        for a, b in self._edges():
            lines.append(f"    n{a} -> n{b};")
        lines.append("}")
        return "\n".join(lines) + "\n"

    def to_svg(self):
        """SVG bytes rendered by Graphviz ``dot`` (GebtError when it is not installed)."""
        return render_dot(self.to_dot(), "svg")

    def to_png(self):
        """PNG bytes rendered by Graphviz ``dot`` (GebtError when it is not installed)."""
        return render_dot(self.to_dot(), "png")

    # -- BehaviorTree.CPP -------------------------------------------------------------------

    def to_btcpp_xml(self, tree_id="MainTree"):
        """BehaviorTree.CPP v4 XML (loads in BT.CPP 4.x and Groot2).

        A GEESE Selector has no memory, so it becomes a ``ReactiveFallback``; a Sequence (with
        memory) a ``Sequence``; an inverted condition an ``Inverter`` around it. Leaves are
        written ``<Condition ID="IsCarrying" object="Food"/>`` / ``<Action ID=... />``: an
        application registers one node per behaviour name with an input port ``object``
        (``"None"`` when the leaf has no object); a leaf's role, when it has one, is the editor
        attribute ``_role``, which BT.CPP ignores. The ``<TreeNodesModel>`` declares those
        nodes and ports for Groot2. Ticked in BT.CPP 4 itself (``tests/test_btcpp_real.py``,
        through ``behaviortreepy``), the export gives the same root status and the same leaves
        ticked as this project, also when a ``ReactiveFallback``'s RUNNING child changes
        between ticks (BT.CPP's "only a single child can return RUNNING" exception is off by
        default; an application that turns it on with ``ReactiveFallback::EnableException``
        gets a throw there instead).

        A root Parallel becomes ``<Parallel success_count="-1" failure_count="1">`` (SUCCESS
        when all children succeed, FAILURE at the first failure). BT.CPP's Parallel differs
        from this project's (py_trees' ``SuccessOnAll``) on a tick where a child fails: BT.CPP
        returns FAILURE at once and does not tick the children after it, py_trees ticks every
        child first; it also does not tick again a child that failed or succeeded earlier
        while the Parallel ran (py_trees: only the succeeded ones). Trees without RUNNING
        leaves tick the same leaves in both up to the first failing child.
        """
        names = self._names()
        out = [
            '<?xml version="1.0" encoding="UTF-8"?>',
            f'<root BTCPP_format="4" main_tree_to_execute={quoteattr(tree_id)}>',
            f"  <BehaviorTree ID={quoteattr(tree_id)}>",
        ]
        close = []  # (depth, closing lines) of the open control nodes
        for i, (node, depth) in enumerate(self.walk()):
            while close and close[-1][0] >= depth:
                out.append(close.pop()[1])
            pad = "    " + "  " * depth
            if isinstance(node, Composite):
                tag = {"selector": "ReactiveFallback", "sequence": "Sequence", "parallel": "Parallel"}[node.kind]
                ports = ' success_count="-1" failure_count="1"' if node.kind == "parallel" else ""
                out.append(f"{pad}<{tag} name={quoteattr(names[i])}{ports}>")
                close.append((depth, f"{pad}</{tag}>"))
            else:
                obj = node.object if node.object is not None else bc.OBJECTS[bc.OBJ_NONE]
                tag = "Condition" if node.kind == "condition" else "Action"
                role = f" _role={quoteattr(node.role)}" if node.role else ""  # an editor attribute: BT.CPP ignores it
                leaf = f"<{tag} ID={quoteattr(node.behaviour)} object={quoteattr(obj)}{role}/>"
                if node.invert:
                    out.append(f"{pad}<Inverter>")
                    out.append(f"{pad}  {leaf}")
                    out.append(f"{pad}</Inverter>")
                else:
                    out.append(f"{pad}{leaf}")
        while close:
            out.append(close.pop()[1])
        out.append("  </BehaviorTree>")
        out.append("  <TreeNodesModel>")
        used = sorted({leaf.behaviour_id for leaf in self.leaves()})
        objects = escape(", ".join(bc.OBJECTS))
        for b in used:
            tag = "Condition" if b < len(bc.CONDITIONS) else "Action"
            out.append(f"    <{tag} ID={quoteattr(bc.BEHAVIOURS[b])}>")
            out.append(
                f'      <input_port name="object" type="std::string" default="None">'
                f"object type: {objects}</input_port>"
            )
            out.append(f"    </{tag}>")
        out.append("  </TreeNodesModel>")
        out.append("</root>")
        return "\n".join(out) + "\n"

    # -- py_trees ---------------------------------------------------------------------------

    def to_py_trees(self, make_leaf):
        """The same tree in py_trees 2.x (needs the optional ``py_trees`` package).

        Sequences become ``Sequence(memory=True)``, selectors ``Selector(memory=False)``, a
        parallel ``Parallel(policy=SuccessOnAll(synchronise=True))``, an inverted condition an
        ``Inverter`` around its leaf. ``make_leaf(leaf, ordinal)``
        builds the ``py_trees.behaviour.Behaviour`` of each leaf (``ordinal``: its preorder
        number, as in the bytecode).
        """
        import py_trees

        ordinal = iter(range(1 << 30))
        names = iter(self._names())

        def build(node):
            name = next(names)
            if isinstance(node, Composite):
                children = [build(c) for c in node.children]
                if node.kind == "sequence":
                    return py_trees.composites.Sequence(name=name, memory=True, children=children)
                if node.kind == "parallel":
                    policy = py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=True)
                    return py_trees.composites.Parallel(name=name, policy=policy, children=children)
                return py_trees.composites.Selector(name=name, memory=False, children=children)
            leaf = make_leaf(node, next(ordinal))
            return py_trees.decorators.Inverter(name=name, child=leaf) if node.invert else leaf

        return build(self.root)

    # -- ASCII ------------------------------------------------------------------------------

    def to_ascii(self):
        """A plain-ASCII drawing, one node a line, children indented under their parent::

            [?] selector
             |-- [->] sequence
             |    |-- (C) NOT IsCarrying Food
             |    `-- (A) CompositeSingleCarry Food
             `-- (A) Explore

        ``[?]`` is a selector, ``[->]`` a sequence, ``[=]`` a parallel, ``(C)`` a condition,
        ``(A)`` an action.
        """
        lines = []

        def label(node):
            if isinstance(node, Composite):
                return {"selector": "[?] ", "sequence": "[->] ", "parallel": "[=] "}[node.kind] + node.kind
            return ("(C) " if node.kind == "condition" else "(A) ") + node.label

        # Iterative, with the prefix each line inherits from its ancestors.
        stack = [(self.root, "", None)]
        while stack:
            node, prefix, last = stack.pop()
            if last is None:
                lines.append(label(node))
                child_prefix = " "
            else:
                lines.append(prefix + ("`-- " if last else "|-- ") + label(node))
                child_prefix = prefix + ("     " if last else "|    ")
            if isinstance(node, Composite):
                n = len(node.children)
                for j in range(n - 1, -1, -1):
                    stack.append((node.children[j], child_prefix, j == n - 1))
        return "\n".join(lines) + "\n"


def _dot_id(name):
    return name if name.isidentifier() else _dot_quote(name)


def _dot_quote(text):
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def render_dot(dot_text, fmt):
    """Render DOT text to ``fmt`` (``"svg"``, ``"png"``) bytes with Graphviz's ``dot`` program."""
    exe = shutil.which("dot")
    if exe is None:
        raise GebtError(
            f"--format {fmt} needs the Graphviz program 'dot', which is not installed "
            "(install graphviz, e.g. 'apt-get install graphviz', or use --format dot)"
        )
    proc = subprocess.run([exe, f"-T{fmt}"], input=dot_text.encode(), capture_output=True)
    if proc.returncode != 0:
        raise GebtError(f"dot failed: {proc.stderr.decode(errors='replace').strip()}")
    return proc.stdout


# --------------------------------------------------------------------------------------------
# Forest: many trees as flat preorder arrays
# --------------------------------------------------------------------------------------------


class Forest:
    """Many trees as flat numpy arrays, one entry per node, the trees' nodes in preorder.

    Attributes:
        kind: ``int8[N]`` gebt.kernels.bytecode KIND_* of each node (KIND_PARALLEL at roots only)
        invert: ``int8[N]`` 1 for an inverted condition
        behaviour: ``int8[N]`` BEHAVIOURS index (0 for control nodes)
        obj: ``int8[N]`` OBJECTS index (OBJ_NONE for control nodes and argument-less leaves)
        depth: ``int32[N]`` node depth, 0 for each tree's root
        starts: ``int64[T+1]`` tree ``t`` is nodes ``starts[t]:starts[t+1]``
        role: ``int8[N]`` a leaf's ROLE_* (0: none; all 0 when not given)

    The structure is fully given by ``depth`` (preorder with depths), which is what lets the
    compiler work on all trees at once with a handful of numpy operations per tree level.
    """

    __slots__ = ("kind", "invert", "behaviour", "obj", "depth", "starts", "role")
    NODE_ARRAYS = ("kind", "invert", "behaviour", "obj", "depth", "role")  # one entry per node

    def __init__(self, kind, invert, behaviour, obj, depth, starts, role=None):
        self.kind = np.ascontiguousarray(kind, np.int8)
        self.invert = np.ascontiguousarray(invert, np.int8)
        self.behaviour = np.ascontiguousarray(behaviour, np.int8)
        self.obj = np.ascontiguousarray(obj, np.int8)
        self.depth = np.ascontiguousarray(depth, np.int32)
        self.starts = np.ascontiguousarray(starts, np.int64)
        self.role = np.zeros(len(self.depth), np.int8) if role is None else np.ascontiguousarray(role, np.int8)

    def nodes(self, index, starts):
        """A forest of the nodes ``index`` (an array of node positions) with tree ``starts``."""
        return Forest(*(getattr(self, a)[index] for a in ("kind", "invert", "behaviour", "obj", "depth")), starts,
                      self.role[index])

    @property
    def n_trees(self):
        """How many trees the forest holds."""
        return len(self.starts) - 1

    @property
    def n_nodes(self):
        """How many nodes all its trees hold together."""
        return int(self.starts[-1])

    @property
    def sizes(self):
        """The node count of every tree."""
        return np.diff(self.starts)

    def __len__(self):
        return self.n_trees

    def validate(self):
        """Check that the arrays describe well-formed trees (InternalError otherwise: a
        Forest is built by gebt, from trees or derivations, never read from a user's file)."""
        n = len(self.depth)
        for name in ("kind", "invert", "behaviour", "obj", "role"):
            if len(getattr(self, name)) != n:
                raise InternalError(f"forest: {name} has {len(getattr(self, name))} entries, depth has {n}")
        s = self.starts
        if s[0] != 0 or s[-1] != n or np.any(np.diff(s) <= 0):
            raise InternalError("forest: starts must rise strictly from 0 to the number of nodes")
        is_root = np.zeros(n, bool)
        is_root[s[:-1]] = True
        d = self.depth
        if np.any((d == 0) != is_root):
            raise InternalError("forest: depth 0 exactly at each tree's first node")
        nxt = np.append(d[1:], 0)  # depth of the next node (0: a new tree or the end)
        if np.any(nxt > d + 1):
            raise InternalError("forest: a node's depth can exceed the previous node's by one at most")
        k = self.kind
        leaf = (k == bc.KIND_CONDITION) | (k == bc.KIND_ACTION)
        if np.any((k < 0) | (k > bc.KIND_PARALLEL)):
            raise InternalError("forest: unknown node kind")
        if np.any((k == bc.KIND_PARALLEL) & (d != 0)):
            raise InternalError("forest: a parallel below the root")
        if np.any(~leaf & (nxt != d + 1)):
            raise InternalError("forest: a control node without children")
        if np.any(leaf & (nxt > d)):
            raise InternalError("forest: a leaf with children")
        b = self.behaviour
        cond = k == bc.KIND_CONDITION
        act = k == bc.KIND_ACTION
        if np.any(cond & ((b < 0) | (b >= len(bc.CONDITIONS)))) or np.any(
            act & ((b < len(bc.CONDITIONS)) | (b >= len(bc.BEHAVIOURS)))
        ):
            raise InternalError("forest: a leaf's behaviour id does not match its kind")
        if np.any((self.obj < 0) | (self.obj >= len(bc.OBJECTS))):
            raise InternalError("forest: unknown object id")
        if np.any((self.invert != 0) & ~cond):
            raise InternalError("forest: only conditions can be inverted")
        if np.any((self.role < 0) | (self.role >= len(bc.ROLES)) | ((self.role != 0) & ~leaf)):
            raise InternalError("forest: a role on a control node, or an unknown role")
        return self

    @classmethod
    def from_trees(cls, trees):
        """Flatten trees (:class:`Tree`, nodes or canonical JSON dicts) into one forest."""
        kind, inv, beh, obj, role, depth, starts = [], [], [], [], [], [], [0]
        for t in trees:
            t = t if isinstance(t, Tree) else Tree(t) if isinstance(t, Node) else from_json(t)
            for node, d in t.walk():
                depth.append(d)
                kind.append(_KIND_ID[node.kind])
                if isinstance(node, Leaf):
                    inv.append(node.invert)
                    beh.append(node.behaviour_id)
                    obj.append(node.object_id)
                    role.append(bc.ROLES.index(node.role))
                else:
                    inv.append(0)
                    beh.append(0)
                    obj.append(bc.OBJ_NONE)
                    role.append(bc.ROLE_NONE)
            starts.append(len(depth))
        return cls(kind, inv, beh, obj, depth, starts, role)

    @classmethod
    def concat(cls, forests):
        forests = list(forests)
        offsets = np.cumsum([0] + [f.n_nodes for f in forests[:-1]])
        starts = np.concatenate([[0]] + [f.starts[1:] + o for f, o in zip(forests, offsets)])
        return cls(*(np.concatenate([getattr(f, a) for f in forests]) for a in ("kind", "invert", "behaviour", "obj", "depth")),
                   starts, np.concatenate([f.role for f in forests]))

    def take(self, index):
        """A forest of the trees ``index`` (an array of tree numbers), in that order."""
        index = np.asarray(index, np.int64)
        sizes = self.sizes[index]
        starts = np.concatenate([[0], np.cumsum(sizes)])
        # The node positions of the chosen trees, without a Python loop over trees.
        src = np.repeat(self.starts[index] - starts[:-1], sizes) + np.arange(starts[-1])
        return self.nodes(src, starts)

    def tree(self, t):
        """Tree ``t`` as a :class:`Tree` object."""
        a, b = int(self.starts[t]), int(self.starts[t + 1])
        # Reverse preorder: a node's children are exactly the finished subtrees one level
        # deeper that lie on top of the stack, first child on top.
        stack = []
        for i in range(b - 1, a - 1, -1):
            k, d = int(self.kind[i]), int(self.depth[i])
            if k in (bc.KIND_CONDITION, bc.KIND_ACTION):
                cls = Condition if k == bc.KIND_CONDITION else Action
                o = int(self.obj[i])
                node = cls(bc.BEHAVIOURS[self.behaviour[i]], None if o == bc.OBJ_NONE else bc.OBJECTS[o],
                           bool(self.invert[i]), bc.ROLES[self.role[i]])
            else:
                children = []
                while stack and stack[-1][1] == d + 1:
                    children.append(stack.pop()[0])
                node = {bc.KIND_SEQUENCE: Sequence, bc.KIND_SELECTOR: Selector, bc.KIND_PARALLEL: Parallel}[k](*children)
            stack.append((node, d))
        return Tree(stack[0][0])

    def trees(self):
        """Every tree as a :class:`Tree`."""
        return [self.tree(t) for t in range(self.n_trees)]


def random_forest(rng, n_trees, max_depth=6, children=(1, 4), leaf_prob=(0.0, 0.35, 0.5, 0.65, 0.8),
                  p_condition=0.5, p_invert=0.3, node_range=(1, 40), chunk=200_000):
    """Random trees, generated level by level with numpy (no Python work per node).

    Every root is a control node; a non-root node at depth ``d`` is a leaf with probability
    ``leaf_prob[d]`` (the last value repeats; nodes at depth ``max_depth - 1`` are always
    leaves); a control node has ``children[0]..children[1]`` children; a leaf is a condition
    with probability ``p_condition`` and a condition is inverted with probability
    ``p_invert``. Behaviours and objects are drawn uniformly (object may be absent). Trees whose
    node count falls outside ``node_range`` are redrawn, so every tree has at most
    ``node_range[1]`` nodes and ``max_depth`` levels.

    Args:
        rng: a ``numpy.random.Generator``
    Returns:
        a :class:`Forest` of ``n_trees`` trees
    """
    parts, have, misses = [], 0, 0
    while have < n_trees:
        want = min(chunk, max(64, int(1.3 * (n_trees - have))))
        f = _grow(rng, want, max_depth, children, leaf_prob, p_condition, p_invert)
        ok = np.flatnonzero((f.sizes >= node_range[0]) & (f.sizes <= node_range[1]))[: n_trees - have]
        if len(ok):
            parts.append(f.take(ok))
            have += len(ok)
        else:
            misses += 1
            if misses >= 100:
                raise ValueError(f"random_forest: trees of {node_range[0]}..{node_range[1]} nodes are "
                                 "(almost) never drawn with these parameters")
    return parts[0] if len(parts) == 1 else Forest.concat(parts)


def _grow(rng, n, max_depth, children, leaf_prob, p_condition, p_invert):
    """Breadth-first growth of ``n`` trees, then a scatter into preorder."""
    n_cond, n_act = len(bc.CONDITIONS), len(bc.ACTIONS)
    levels = [dict(parent=np.full(n, -1), kind=rng.integers(0, 2, n).astype(np.int8))]
    for d in range(1, max_depth):
        prev = levels[-1]
        ctrl = np.flatnonzero(prev["kind"] < bc.KIND_CONDITION)
        if not len(ctrl):
            break
        k = rng.integers(children[0], children[1] + 1, len(ctrl))
        parent = np.repeat(ctrl, k)  # sorted: each parent's children are contiguous
        m = len(parent)
        p_leaf = 1.0 if d == max_depth - 1 else leaf_prob[min(d, len(leaf_prob) - 1)]
        leaf = rng.random(m) < p_leaf
        cond = rng.random(m) < p_condition
        kind = np.where(leaf, np.where(cond, bc.KIND_CONDITION, bc.KIND_ACTION), rng.integers(0, 2, m))
        beh = np.where(cond, rng.integers(0, n_cond, m), n_cond + rng.integers(0, n_act, m))
        levels.append(dict(
            parent=parent,
            kind=kind.astype(np.int8),
            behaviour=np.where(leaf, beh, 0).astype(np.int8),
            obj=np.where(leaf, rng.integers(0, len(bc.OBJECTS), m), bc.OBJ_NONE).astype(np.int8),
            invert=(leaf & cond & (rng.random(m) < p_invert)).astype(np.int8),
            first=np.repeat(np.cumsum(k) - k, k),  # index of the first sibling of each node
        ))
    # Subtree sizes, bottom up.
    for lv in levels:
        lv["size"] = np.ones(len(lv["kind"]), np.int64)
    for d in range(len(levels) - 1, 0, -1):
        lv, up = levels[d], levels[d - 1]
        up["size"] += np.bincount(lv["parent"], weights=lv["size"], minlength=len(up["kind"])).astype(np.int64)
    # Preorder positions, top down: parent + 1 + the sizes of the earlier siblings.
    starts = np.concatenate([[0], np.cumsum(levels[0]["size"])])
    levels[0]["pos"] = starts[:-1]
    for d in range(1, len(levels)):
        lv, up = levels[d], levels[d - 1]
        before = np.cumsum(lv["size"]) - lv["size"]
        lv["pos"] = up["pos"][lv["parent"]] + 1 + before - before[lv["first"]]
    total = int(starts[-1])
    out = {a: np.zeros(total, np.int8) for a in ("kind", "invert", "behaviour", "obj")}
    depth = np.zeros(total, np.int32)
    for d, lv in enumerate(levels):
        pos = lv["pos"]
        depth[pos] = d
        out["kind"][pos] = lv["kind"]
        if d:
            for a in ("invert", "behaviour", "obj"):
                out[a][pos] = lv[a]
    return Forest(out["kind"], out["invert"], out["behaviour"], out["obj"], depth, starts)
