"""Derivations to behaviour trees for many genomes at once (numpy, no loop over genomes).

The batched mapper returns each genome's derivation: its production ids in expansion order.
Here a compiled walk (:func:`gebt.ge.loops.derivation_tokens`) replays each derivation in
PonyGE2's item order, emitting the BT tokens of each terminal, and the token rows become a
:class:`gebt.bt.tree.Forest` (flat preorder node arrays with depths) that
:func:`gebt.bt.compiler.compile_forest` compiles in one go. Rows whose tokens do not form one
behaviour tree (possible only with user grammars) are reported, not guessed.
"""

import re

import numpy as np

from gebt.bt.tree import Forest
from gebt.ge import loops
from gebt.kernels import bytecode as bc

# Token codes.
T_NONE, T_OPEN_SEQ, T_OPEN_SEL, T_CLOSE, T_INVERT = 0, 1, 2, 3, 4
T_ROLE = 5  # + ROLE_POSTCONDITION or ROLE_CONSTRAINT (a leaf's last modifier)
T_BEHAVIOUR = 16  # + behaviour id
T_OBJECT = 48  # + object id
T_BAD = 99  # a word that is not part of the BT language
_MAX_TOKENS = 4

_WORDS = re.compile(r"Sequence\(|Selector\(|\)|[A-Za-z_][A-Za-z_0-9]*|\S")


def _tokens_of(text):
    out = []
    for w in _WORDS.findall(text):
        if w == "Sequence(":
            out.append(T_OPEN_SEQ)
        elif w == "Selector(":
            out.append(T_OPEN_SEL)
        elif w == ")":
            out.append(T_CLOSE)
        elif w == "invert":
            out.append(T_INVERT)
        elif w in bc.ROLES[1:]:
            out.append(T_ROLE + bc.ROLES.index(w))
        elif w in bc.BEHAVIOUR_ID:
            out.append(T_BEHAVIOUR + bc.BEHAVIOUR_ID[w])
        elif w in bc.OBJECT_ID and w != "None":
            out.append(T_OBJECT + bc.OBJECT_ID[w])
        else:
            out.append(T_BAD)
    return out


def _term_tokens(g):
    """Per grammar (cached on it): the token rows of its terminals, [terminals, width] and counts."""
    t = getattr(g, "_term_tokens", None)
    if t is None:
        toks = [_tokens_of(text) for text in g.terminals]
        rows = np.zeros((max(1, len(toks)), max([1] + [len(x) for x in toks])), np.int64)
        for i, x in enumerate(toks):
            rows[i, : len(x)] = x
        t = g._term_tokens = (rows, np.array([len(x) for x in toks] or [0], np.int64))
    return t


def tokens(grammar, derivations, used):
    """Token rows [k, T] (T_NONE padded) of complete derivations [k, L] (production ids)."""
    term_tokens, term_count = _term_tokens(grammar)
    used = np.asarray(used, np.int64)
    deriv = np.ascontiguousarray(derivations)
    k = len(used)
    if k == 0:
        return np.zeros((0, 1), np.int64)
    # Every expansion pushes at most `width` symbols; terminals emit at most _MAX_TOKENS each.
    width = grammar.prod_push.shape[1]
    out = np.zeros((k, 1 + int(used.max()) * width * term_tokens.shape[1]), np.int64)
    npos = np.zeros(k, np.int64)
    loops.run("derivation_tokens", used.sum(), deriv, used, grammar.prod_push, grammar.prod_push_len, term_tokens,
              term_count, out, npos)
    if (npos < 0).any():
        raise ValueError(f"derivation row {int(np.flatnonzero(npos < 0)[0])} is not complete")
    return out[:, : max(1, int(npos.max()))]


def forest_from_tokens(tok):
    """(forest, ok): ``ok[i]`` is False where token row i is not one BT; the forest holds
    the trees of the other rows, in row order."""
    tok = np.asarray(tok, np.int64)
    k, width = tok.shape
    is_open = (tok == T_OPEN_SEQ) | (tok == T_OPEN_SEL)
    is_close = tok == T_CLOSE
    is_beh = (tok >= T_BEHAVIOUR) & (tok < T_OBJECT)
    is_obj = (tok >= T_OBJECT) & (tok < T_BAD)
    is_inv = tok == T_INVERT
    is_role = (tok > T_ROLE) & (tok <= T_ROLE + bc.ROLE_CONSTRAINT)
    level = np.cumsum(is_open.astype(np.int64) - is_close, axis=1)
    depth = level - is_open  # an opening token's node sits at the level before it
    starts_node = is_open | is_beh
    prev = np.concatenate([np.zeros((k, 1), np.int64), tok[:, :-1]], axis=1)
    prev2 = np.concatenate([np.zeros((k, 2), np.int64), tok[:, :-2]], axis=1)
    prev_beh = (prev >= T_BEHAVIOUR) & (prev < T_OBJECT)
    prev_obj = (prev >= T_OBJECT) & (prev < T_BAD)
    prev2_beh = (prev2 >= T_BEHAVIOUR) & (prev2 < T_OBJECT)
    cond_prev = prev_beh & (prev < T_BEHAVIOUR + len(bc.CONDITIONS))
    cond_prev2 = prev2_beh & (prev2 < T_BEHAVIOUR + len(bc.CONDITIONS))
    obj_ok = is_obj & prev_beh
    inv_ok = is_inv & (cond_prev | (prev_obj & cond_prev2))
    # A role comes last: right after the behaviour, its object or its invert (those are
    # checked on their own).
    role_ok = is_role & (prev_beh | prev_obj | (prev == T_INVERT))
    bad = (tok == T_BAD) | (is_obj & ~obj_ok) | (is_inv & ~inv_ok) | (is_role & ~role_ok) | (level < 0)
    n_nodes = starts_node.sum(axis=1)
    roots = (starts_node & (depth == 0)).sum(axis=1)
    ok = ~bad.any(axis=1) & (level[:, -1] == 0) & (roots == 1) & (n_nodes > 0)
    # Tokens are contiguous from position 0, so the root must be the very first token.
    ok &= starts_node[:, 0]
    # Modifiers of each leaf: the object right after it, invert after that (or right after).
    nxt = np.concatenate([tok[:, 1:], np.zeros((k, 1), np.int64)], axis=1)
    nxt2 = np.concatenate([tok[:, 2:], np.zeros((k, 2), np.int64)], axis=1)
    nxt_obj = (nxt >= T_OBJECT) & (nxt < T_BAD)
    obj = np.where(is_beh & nxt_obj, nxt - T_OBJECT, bc.OBJ_NONE)
    inv = is_beh & ((nxt == T_INVERT) | (nxt_obj & (nxt2 == T_INVERT)))
    beh = np.where(is_beh, tok - T_BEHAVIOUR, 0)
    # The role of each leaf: the role token's value, moved to the leaf it follows (the last
    # behaviour token before it, in its row).
    role = np.zeros_like(tok)
    rr, rc = np.nonzero(is_role)
    if rr.size:
        last_beh = np.maximum.accumulate(np.where(is_beh, np.arange(width)[None, :], -1), axis=1)
        at = last_beh[rr, rc]
        keep = at >= 0
        role[rr[keep], at[keep]] = tok[rr[keep], rc[keep]] - T_ROLE
    kind = np.where(tok == T_OPEN_SEQ, bc.KIND_SEQUENCE,
                    np.where(tok == T_OPEN_SEL, bc.KIND_SELECTOR,
                             np.where(beh < len(bc.CONDITIONS), bc.KIND_CONDITION, bc.KIND_ACTION)))
    take = starts_node & ok[:, None]
    counts = take.sum(axis=1)[ok]
    starts = np.concatenate([[0], np.cumsum(counts)])
    forest = Forest(kind[take], inv[take], beh[take], obj[take], depth[take], starts, role[take])
    return forest, ok


def forest_from_batch(batch, rows=None):
    """(forest, ok) of the valid genomes ``rows`` of a mapper BatchResult (all when None)."""
    rows = np.arange(len(batch)) if rows is None else np.asarray(rows, np.int64)
    tok = tokens(batch.grammar, batch.derivations[rows], batch.used_codons[rows])
    return forest_from_tokens(tok)
