"""Reading BehaviorTree.CPP v4 XML back into a :class:`~gebt.bt.tree.Tree`: what
:meth:`Tree.to_btcpp_xml` writes, and what Groot2 saves after editing it.

The GEESE node set maps onto BT.CPP's as the export writes it: a ``Sequence`` (with memory,
BT.CPP v4's ``Sequence``), a ``ReactiveFallback`` (a selector without memory), an
``Inverter`` around a condition, and leaves ``<Condition ID="IsCarrying" object="Food"/>`` /
``<Action ID="Explore" object="None"/>``, and at the root a ``Parallel`` with BT.CPP's default
``success_count="-1" failure_count="1"`` (read as this project's Parallel; see
:meth:`Tree.to_btcpp_xml` for where the two differ). Groot2 may also save a leaf in the compact form
``<IsCarrying object="Food"/>``, drop or keep the ``<TreeNodesModel>``, and add ``name``
attributes and ``_``-prefixed editor attributes; all of these are read. Anything else (a
plain ``Fallback``, which keeps memory of a RUNNING child; ``ReactiveSequence``; decorators
other than an ``Inverter`` on a condition; ``SubTree``; a port other than ``object``) is a node
this grammar cannot express and is refused with a one-line error naming it.
"""

import xml.etree.ElementTree as ET

from gebt.bt.tree import Action, Condition, Parallel, Selector, Sequence, Tree
from gebt.errors import GebtError
from gebt.kernels import bytecode as bc

CONTROL = {"Sequence": Sequence, "ReactiveFallback": Selector, "Parallel": Parallel}
PARALLEL_PORTS = {"success_count": "-1", "failure_count": "1"}  # BT.CPP's defaults: all succeed, one fails
LEAF_TAGS = ("Condition", "Action")


def _where(el, path):
    ident = el.get("ID")
    return f"{path}/{el.tag}" + (f"[ID={ident}]" if ident else "")


def _leaf(el, ident, path):
    where = _where(el, path)
    if ident in bc.CONDITIONS:
        kind = Condition
    elif ident in bc.ACTIONS:
        kind = Action
    else:
        raise GebtError(f"{where}: unknown leaf ID {ident!r} (not a behaviour of this grammar)")
    if el.tag in LEAF_TAGS and (el.tag == "Condition") != (kind is Condition):
        raise GebtError(f"{where}: {ident} is {'a condition' if kind is Condition else 'an action'}, not <{el.tag}>")
    extra = sorted(k for k in el.attrib if k not in ("ID", "name", "object") and not k.startswith("_"))
    if extra:
        raise GebtError(f"{where}: port {extra[0]!r} is not a port of {ident} (only 'object')")
    if len(el):
        raise GebtError(f"{where}: a leaf has no children")
    obj = el.get("object", bc.OBJECTS[bc.OBJ_NONE])
    if obj not in bc.OBJECTS:
        raise GebtError(f"{where}: unknown object {obj!r} (one of {', '.join(bc.OBJECTS)})")
    role = el.get("_role")  # the export's editor attribute for a PPA leaf's role
    if role is not None and role not in bc.ROLES[1:]:
        raise GebtError(f"{where}: unknown _role {role!r} (one of {', '.join(bc.ROLES[1:])})")
    return kind(ident, None if obj == bc.OBJECTS[bc.OBJ_NONE] else obj, role=role)


def _node(el, path):
    where = _where(el, path)
    if el.tag in CONTROL:
        if not len(el):
            raise GebtError(f"{where}: a {el.tag} needs at least one child")
        if el.tag == "Parallel":
            for port, value in PARALLEL_PORTS.items():
                if el.get(port, value).strip() != value:
                    raise GebtError(f"{where}: a Parallel with {port}={el.get(port)!r} is not this project's "
                                    f"Parallel ({port}={value!r}: all children succeed, one fails)")
        try:
            return CONTROL[el.tag](*(_node(c, where) for c in el))
        except GebtError as exc:
            if "parallel can only be the root" in str(exc):
                raise GebtError(f"{where}: a Parallel can only be the root of a tree") from None
            raise
    if el.tag == "Inverter":
        if len(el) != 1:
            raise GebtError(f"{where}: an Inverter has exactly one child")
        inner = _node(el[0], where)
        if not isinstance(inner, Condition) or inner.invert:
            raise GebtError(f"{where}: this grammar inverts only conditions (an Inverter around one condition)")
        return Condition(inner.behaviour, inner.object, invert=True, role=inner.role)
    if el.tag in LEAF_TAGS:
        if not el.get("ID"):
            raise GebtError(f"{where}: a <{el.tag}> needs an ID")
        return _leaf(el, el.get("ID"), path)
    if el.tag in bc.CONDITIONS or el.tag in bc.ACTIONS:
        return _leaf(el, el.tag, path)
    raise GebtError(f"{where}: {el.tag} is a node this grammar cannot express "
                    "(control nodes: Sequence, ReactiveFallback, Inverter around a condition)")


def from_btcpp_xml(text):
    """The :class:`Tree` of a BehaviorTree.CPP v4 XML document (the main tree:
    ``main_tree_to_execute``, else the only ``<BehaviorTree>``)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise GebtError(f"not valid XML ({exc})") from None
    if root.tag != "root":
        raise GebtError(f"not BehaviorTree.CPP XML: the document element is <{root.tag}>, not <root>")
    fmt = root.get("BTCPP_format")
    if fmt is not None and fmt != "4":
        raise GebtError(f"BTCPP_format {fmt!r}: only BehaviorTree.CPP v4 XML is read")
    trees = root.findall("BehaviorTree")
    if not trees:
        raise GebtError("no <BehaviorTree> in the document")
    main = root.get("main_tree_to_execute")
    if main is not None:
        chosen = [t for t in trees if t.get("ID") == main]
        if not chosen:
            raise GebtError(f"main_tree_to_execute {main!r} names no <BehaviorTree>")
        tree = chosen[0]
    elif len(trees) == 1:
        tree = trees[0]
    else:
        raise GebtError("several <BehaviorTree>s and no main_tree_to_execute")
    if len(tree) != 1:
        raise GebtError(f"<BehaviorTree ID={tree.get('ID')!r}> must hold exactly one root node, not {len(tree)}")
    return Tree(_node(tree[0], f"BehaviorTree[ID={tree.get('ID')}]"))
