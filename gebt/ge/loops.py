"""The host's per-genome loops: the batched mapper, the derivation walk that emits a tree's
tokens, and the crossover splice. Each is a plain loop over genomes with a small scratch
stack, written like the pure-Python reference it reproduces
(:func:`gebt.ge.mapper.map_genome`).

They run compiled with numba once a process has given them enough work: numba's start (its
import and the first call, about 1 s, the machine code cached on disk by ``cache=True``)
pays only past some 100,000 codons, while a short run (a test, a small swarm) is done in
plain Python sooner. The numpy lockstep versions these replace spent most of a genetic step
in per-call overhead on small batches; compiled, a genome costs well under a microsecond.
Both ways give the same arrays (tests/test_loops.py). ``GEBT_JIT=always`` compiles at the
first call, ``GEBT_JIT=never`` never does (slow; for debugging); the default is ``auto``.
"""

import os

import numpy as np

JIT_AFTER = 100_000  # codons handled in plain Python before numba is started
_MODES = ("auto", "always", "never")
_work = 0
_compiled: dict = {}


def run(name, work, *args):
    """Call loop ``name`` of this module on ``args``; ``work`` (about the codons it touches)
    counts towards starting numba in ``auto`` mode."""
    if compiled(work):
        return _jit(name)(*args)
    return globals()[name](*args)


def compiled(work):
    """Whether a loop runs compiled now, given ``work`` more (the codons it touches, counted
    towards starting numba): :func:`run` asks it, and so do callers whose uncompiled path is
    numpy, not the plain loop."""
    global _work
    mode = os.environ.get("GEBT_JIT", "auto")
    if mode not in _MODES:
        raise ValueError(f"GEBT_JIT={mode!r}: expected one of {', '.join(_MODES)}")
    _work += int(work)
    return mode == "always" or (mode == "auto" and bool(_compiled or _work > JIT_AFTER))


def _jit(name):
    fn = _compiled.get(name)
    if fn is None:
        import numba  # about half a second: only once the work calls for it

        fn = _compiled[name] = numba.njit(cache=True, nogil=True)(globals()[name])
    return fn


def map_rows(codons, lens, rule_offset, n_choices, push, push_len, behaviours, limit, max_wraps, store,
             derivations, invalid, used_out, depth_out, nodes_out, mask_out):
    """Map each row of ``codons`` (its first ``lens[i]`` codons) with PonyGE2's linear mapper.

    ``push[p, :push_len[p]]`` are production p's symbols in reverse order (rule ids >= 0,
    terminals < 0). Writes row i's results into the ``*_out`` arrays and, with ``store``, its
    production ids into ``derivations[i]`` (which then has room for ``codons.shape[1] *
    (max_wraps + 1) + 1`` of them); ``limit`` is the depth limit (a huge value for none). The
    loop is :func:`gebt.ge.mapper.map_genome`'s, step for step.
    """
    b = codons.shape[0]
    cap = 2 + (codons.shape[1] * (max_wraps + 1) + 1) * max(1, push.shape[1])
    stack_sym = np.empty(cap, np.int64)
    stack_depth = np.empty(cap, np.int64)
    for i in range(b):
        n = lens[i]
        if n <= 0:
            invalid[i] = True
            used_out[i] = 0
            depth_out[i] = 1
            nodes_out[i] = 1
            mask_out[i] = 0
            continue
        used = 0
        pos = 0  # used % n, kept incrementally
        deepest = 1
        nodes = 1
        wraps = -1
        open_nts = 1
        mask = 0
        stack_sym[0] = 0  # the start rule, at depth 1
        stack_depth[0] = 1
        sp = 1
        while wraps < max_wraps and sp > 0:
            if deepest > limit:
                break
            if pos == 0 and used > 0 and open_nts > 0:
                wraps += 1
            sp -= 1
            sym = stack_sym[sp]
            depth = stack_depth[sp]
            if depth > deepest:
                deepest = depth
            if sym < 0:
                continue
            open_nts -= 1
            codon = np.int64(codons[i, pos])
            p = rule_offset[sym] + codon % n_choices[sym]
            if store:
                derivations[i, used] = p
            used += 1
            pos += 1
            if pos == n:
                pos = 0
            mask |= behaviours[p]
            kids = 0
            for j in range(push_len[p]):
                s = push[p, j]
                stack_sym[sp] = s
                stack_depth[sp] = depth + 1
                sp += 1
                if s >= 0:
                    kids += 1
            open_nts += kids
            nodes += kids if kids > 0 else 1
        invalid[i] = sp > 0
        used_out[i] = used
        depth_out[i] = deepest
        nodes_out[i] = nodes
        mask_out[i] = mask


def derivation_tokens(derivations, used, push, push_len, term_tokens, term_count, out, n_out):
    """Walk each complete derivation (``used[i]`` production ids of row i) in PonyGE2's item
    order and write the tokens of its terminals into ``out[i]`` (``n_out[i]`` of them, -1 when
    the derivation ends before its last non-terminal is expanded).

    Terminal t (pushed as ``-(t + 1)``) emits ``term_tokens[t, :term_count[t]]``.
    """
    k = derivations.shape[0]
    cap = 2 + derivations.shape[1] * max(1, push.shape[1])
    stack = np.empty(cap, np.int64)
    for i in range(k):
        stack[0] = 0
        sp = 1
        nexp = 0
        npos = 0
        while sp > 0:
            sp -= 1
            sym = stack[sp]
            if sym >= 0:
                if nexp >= used[i]:
                    npos = -1
                    break
                p = derivations[i, nexp]
                nexp += 1
                for j in range(push_len[p]):
                    stack[sp] = push[p, j]
                    sp += 1
            else:
                t = -sym - 1
                for j in range(term_count[t]):
                    out[i, npos] = term_tokens[t, j]
                    npos += 1
        n_out[i] = npos


def splice_pairs(codons, lengths, prow, pa, pb, cut_a, cut_b, pairs, children, out):
    """Variable one-point crossover children straight from the candidates' codons [k, M, L].

    Pair r (``pairs`` per agent, agent ``prow[r]``) crosses candidates ``pa[r]`` and ``pb[r]``
    at ``cut_a[r]`` and ``cut_b[r]``: child 2j is a[:cut_a] + b[cut_b:len b] and child 2j + 1
    is b[:cut_b] + a[cut_a:len a], for the pair's index j within its agent. They go to rows
    ``agent * children + 2j (+ 1)`` of ``out`` (zeroed beforehand) when that is below
    ``children``; codons beyond ``out``'s width are cut.
    """
    width = out.shape[1]
    for r in range(prow.shape[0]):
        i = prow[r]
        j = r % pairs
        a = pa[r]
        b = pb[r]
        ca = cut_a[r]
        cb = cut_b[r]
        for half in range(2):
            c = 2 * j + half
            if c >= children:
                break
            row = i * children + c
            x, cx, y, cy, ly = (a, ca, b, cb, lengths[i, b]) if half == 0 else (b, cb, a, ca, lengths[i, a])
            head = min(cx, width)
            out[row, :head] = codons[i, x, :head]
            tail = min(ly - cy, width - head)
            if tail > 0:
                out[row, head : head + tail] = codons[i, y, cy : cy + tail]


def gather_rows(flat, start, lengths, ids, out):
    """Row r of ``out`` (width L) is genome ``ids[r]``: its first ``min(lengths[g], L)``
    codons from ``flat[start[g]:]``, then zeros."""
    width = out.shape[1]
    for r in range(ids.shape[0]):
        g = ids[r]
        s = start[g]
        n = min(lengths[g], width)
        for j in range(n):
            out[r, j] = flat[s + j]
        for j in range(n, width):
            out[r, j] = 0
