"""The BT phenotype language and its parse into the canonical tree (docs/MODEL.md §1).

A phenotype is the string a grammar derives, for example::

    Selector(Sequence(NeighbourObjects Hub CompositeDrop Food) IsCarrying Food invert Explore)

Tokens: ``Sequence(`` and ``Selector(`` open a control node, ``)`` closes it; a behaviour name
starts a leaf, optionally followed by an object name, for conditions ``invert``, and then a
role word, ``postcondition`` or ``constraint`` (the PPA grammars' tags; see
:class:`gebt.bt.tree.Leaf`).
An *execution* (conditions followed by an action) forms no node of its own: its leaves are
children of the enclosing control node, as in the paper.
"""

import re

from gebt.errors import GebtError
from gebt.kernels.bytecode import ACTIONS, CONDITIONS, OBJECTS, ROLES

_TOKENS = re.compile(r"Sequence\(|Selector\(|\)|[A-Za-z_][A-Za-z_0-9]*|\S")
_OBJECT_NAMES = frozenset(OBJECTS[1:])
_CONDITION_NAMES = frozenset(CONDITIONS)
_ACTION_NAMES = frozenset(ACTIONS)
_ROLE_NAMES = frozenset(ROLES[1:])


class PhenotypeError(GebtError):
    """A phenotype string that is not a behaviour tree."""


def leaf(kind, behaviour, obj=None, invert=False, role=None):
    """A canonical leaf dict (``role`` only when set)."""
    out = {"type": kind, "behavior": behaviour, "object": obj, "invert": bool(invert)}
    if role:
        out["role"] = role
    return out


def parse_phenotype(text):
    """Parse a phenotype string into the canonical tree (nested dicts)."""
    toks = _TOKENS.findall(text)
    pos = 0

    def parse_children(closing):
        nonlocal pos
        children = []
        while pos < len(toks):
            tok = toks[pos]
            if tok == ")":
                if not closing:
                    raise PhenotypeError(f"unbalanced ')' in phenotype {text!r}")
                pos += 1
                return children
            pos += 1
            if tok in ("Sequence(", "Selector("):
                kind = "sequence" if tok == "Sequence(" else "selector"
                children.append({"type": kind, "children": parse_children(True)})
            elif tok in _CONDITION_NAMES or tok in _ACTION_NAMES:
                kind = "condition" if tok in _CONDITION_NAMES else "action"
                obj = None
                if pos < len(toks) and toks[pos] in _OBJECT_NAMES:
                    obj, pos = toks[pos], pos + 1
                invert = pos < len(toks) and toks[pos] == "invert"
                if invert:
                    if kind == "action":
                        raise PhenotypeError(f"invert on action {tok} in phenotype {text!r}")
                    pos += 1
                role = None
                if pos < len(toks) and toks[pos] in _ROLE_NAMES:
                    role, pos = toks[pos], pos + 1
                children.append(leaf(kind, tok, obj, invert, role))
            else:
                raise PhenotypeError(f"unexpected token {tok!r} in phenotype {text!r}")
        if closing:
            raise PhenotypeError(f"unclosed control node in phenotype {text!r}")
        return children

    nodes = parse_children(False)
    if len(nodes) != 1:
        raise PhenotypeError(f"a phenotype must be exactly one tree, got {len(nodes)} top-level nodes: {text!r}")
    return nodes[0]
