"""GE operators as pure functions of (arrays, numpy Generator), vectorised over many rows.

Genomes travel as a padded 2-D integer array ``codons`` with a ``lengths`` vector (codons at
or beyond a row's length are padding and are zero). Nothing here keeps state: the same
arrays and the same Generator state give the same result.
"""

import numpy as np

from gebt.errors import GebtError
from gebt.ge.grammar import load_grammar


def random_genomes(rng, n, length, codon_max=1000):
    """``n`` genomes of ``length`` uniform codons in [0, codon_max]."""
    codons = rng.integers(0, codon_max + 1, size=(n, length), dtype=np.int64)
    return codons, np.full(n, length, np.int64)


def uniform_tree(rng, grammar, n, max_depth=10, codon_max=1000, tail=True, max_length=None, attempts=200):
    """PonyGE2-style ``uniform_tree`` initialisation, ``n`` genomes at once.

    Each genome is a random derivation of depth <= ``max_depth``: every non-terminal picks,
    uniformly, one of the alternatives that can still finish within the depth limit, and its
    codon is that choice plus a random multiple of the alternative count (so the codon maps
    back to the same choice, within [0, codon_max]). With ``tail``, a random tail of half the
    used length follows, as in PonyGE2. With ``max_length``, genomes longer than that are
    drawn again until none is (a :class:`~gebt.errors.GebtError` after ``attempts`` rounds:
    at a depth whose derivations are mostly longer than ``max_length`` the limits do not fit
    together). Returns (codons, lengths, used_codons).
    """
    g = load_grammar(grammar)
    if g.min_depth[g.start] > max_depth:
        raise ValueError(f"grammar {g.name} needs depth {g.min_depth[g.start]} > max_depth {max_depth}")
    codons, used = _derive(rng, g, n, max_depth, codon_max)
    lengths = used + (used // 2 if tail else 0)
    for _ in range(attempts if max_length else 0):
        bad = np.flatnonzero(lengths > max_length)
        if not bad.size:
            break
        c2, u2 = _derive(rng, g, bad.size, max_depth, codon_max)
        codons, used, lengths = _replace_rows(codons, used, lengths, bad, c2, u2, tail)
    if max_length and (lengths > max_length).any():
        # Before, the last long genomes were kept, and storing them failed later (at depth 14
        # under bt, 59 % of derivations exceed 50 codons: 20 rounds left one in about ten runs).
        raise GebtError(f"grammar {g.name}: {int((lengths > max_length).sum())} of {n} random derivations within "
                        f"max_depth {max_depth} are still longer than {max_length} codons after {attempts} draws: "
                        "raise ge.max_genome_length or lower ge.max_depth")
    width = int(lengths.max()) if n else 0
    out = np.zeros((n, max(width, 1)), np.int64)
    out[:, : codons.shape[1]] = codons[:, : out.shape[1]]
    if tail:
        tails = rng.integers(0, codon_max + 1, size=out.shape, dtype=np.int64)
        cols = np.arange(out.shape[1])[None, :]
        in_tail = (cols >= used[:, None]) & (cols < lengths[:, None])
        out = np.where(in_tail, tails, out)
    out[np.arange(out.shape[1])[None, :] >= lengths[:, None]] = 0
    return out, lengths, used


def _replace_rows(codons, used, lengths, rows, new_codons, new_used, tail):
    width = max(codons.shape[1], new_codons.shape[1])
    if width > codons.shape[1]:
        codons = np.pad(codons, ((0, 0), (0, width - codons.shape[1])))
    codons[rows] = 0
    codons[rows, : new_codons.shape[1]] = new_codons
    used = used.copy()
    used[rows] = new_used
    return codons, used, used + (used // 2 if tail else 0)


def _legal_table(g, max_depth):
    """For each (rule, depth): the alternatives that can finish within max_depth."""
    rules = len(g.rule_names)
    widest = int(g.n_choices.max())
    legal = np.full((rules, max_depth + 2, widest), -1, np.int64)
    count = np.zeros((rules, max_depth + 2), np.int64)
    for r in range(rules):
        ps = g.rule_offset[r] + np.arange(g.n_choices[r])
        for d in range(1, max_depth + 1):
            ok = ps[d - 1 + g.prod_min_depth[ps] <= max_depth]
            legal[r, d, : ok.size] = ok
            count[r, d] = ok.size
    return legal, count


def _derive(rng, g, n, max_depth, codon_max):
    legal, count = _legal_table(g, max_depth)
    cap = 64
    codons = np.zeros((n, cap), np.int64)
    # Non-terminal stack per genome (the terminals do not matter for choosing).
    stack_cap = 4 + max_depth * g.max_nts * 2
    sym = np.zeros((n, stack_cap), np.int64)
    dep = np.zeros((n, stack_cap), np.int64)
    dep[:, 0] = 1
    sp = np.ones(n, np.int64)
    used = np.zeros(n, np.int64)
    act = np.arange(n)
    while act.size:
        top = sp[act] - 1
        s, d = sym[act, top], dep[act, top]
        cnt = count[s, d]
        if np.any(cnt == 0):
            raise AssertionError("no legal alternative: the depth table is inconsistent")
        j = (rng.random(act.size) * cnt).astype(np.int64)
        p = legal[s, d, j]
        choice = p - g.rule_offset[s]
        nc = g.n_choices[s]
        multiples = np.maximum(0, (codon_max - choice) // nc)
        k = (rng.random(act.size) * (multiples + 1)).astype(np.int64)
        u = used[act]
        if u.max() >= codons.shape[1]:
            codons = np.pad(codons, ((0, 0), (0, codons.shape[1])))
        codons[act, u] = choice + k * nc
        used[act] = u + 1
        kids = g.prod_nt_count[p]
        for jj in range(g.max_nts):
            sym[act, top + jj] = g.prod_nts[p, jj]
            dep[act, top + jj] = d + 1
        sp[act] = top + kids
        act = act[sp[act] > 0]
    return codons[:, : max(1, int(used.max()) if n else 1)], used


def crossover(rng, a, a_len, a_used, b, b_len, b_used, probability=0.9, within_used=True, max_width=None):
    """PonyGE2's variable one-point crossover of row pairs (a[i], b[i]).

    Cut points ``pa`` in [1, used_a] and ``pb`` in [1, used_b] (``len`` without
    ``within_used``); with the given probability the children are a[:pa] + b[pb:] and
    b[:pb] + a[pa:], otherwise copies of the parents. Returns (c0, c0_len, c1, c1_len).
    With ``max_width`` the returned arrays hold at most that many codons per row (the lengths
    stay true, so a caller can reject children longer than its limit without their tails).
    """
    la, lb = np.asarray(a_len, np.int64), np.asarray(b_len, np.int64)
    pa, pb = crossover_points(rng, la, a_used, lb, b_used, probability, within_used)
    c0, n0 = _splice(a, la, pa, b, lb, pb, max_width)
    c1, n1 = _splice(b, lb, pb, a, la, pa, max_width)
    return c0, n0, c1, n1


def crossover_points(rng, a_len, a_used, b_len, b_used, probability=0.9, within_used=True):
    """The cut points (pa, pb) of :func:`crossover`, drawn as it draws them: the children are
    a[:pa] + b[pb:] and b[:pb] + a[pa:] (pa = len(a), pb = len(b) where no crossover happens)."""
    la, lb = np.asarray(a_len, np.int64), np.asarray(b_len, np.int64)
    m = len(la)
    ma = np.maximum(1, np.asarray(a_used if within_used else la, np.int64))
    mb = np.maximum(1, np.asarray(b_used if within_used else lb, np.int64))
    pa = 1 + (rng.random(m) * ma).astype(np.int64)
    pb = 1 + (rng.random(m) * mb).astype(np.int64)
    pa, pb = np.minimum(pa, la), np.minimum(pb, lb)
    cross = rng.random(m) < probability
    pa = np.where(cross, pa, la)  # no crossover: a child is its parent
    pb = np.where(cross, pb, lb)
    return pa, pb


def _splice(x, lx, px, y, ly, py, max_width=None):
    """Rows x[:px] + y[py:ly], zero-padded (and cut at ``max_width`` columns)."""
    n = px + (ly - py)
    width = max(1, int(n.max()) if len(n) else 1)
    if max_width:
        width = min(width, max_width)
    # Shift each row of y by its own offset with one gather, then lay x's prefix over it:
    # two passes over [rows, width], no per-element row-offset arithmetic in int64.
    cols = np.arange(width, dtype=np.int32)[None, :]
    if y.shape[1] < width:
        y = np.pad(y, ((0, 0), (0, width - y.shape[1])))
    yi = np.clip(cols + (py - px).astype(np.int32)[:, None], 0, y.shape[1] - 1)
    out = np.take_along_axis(y, yi, axis=1)
    xw = min(width, x.shape[1])
    np.copyto(out[:, :xw], x[:, :xw], where=cols[:, :xw] < px[:, None])
    out[cols >= n[:, None]] = 0
    return out, n


def mutate(rng, codons, lengths, probability=0.01, codon_max=1000, used=None):
    """PonyGE2's per-codon integer-flip mutation: each codon becomes a uniform draw in
    [0, codon_max] with the given probability; within ``used`` codons when given (PonyGE2's
    ``within_used``), else within the whole genome. Returns a new array.

    The flipped positions are drawn as a Bernoulli process by geometric gaps, so the cost
    grows with the number of flips, not with the number of codons.
    """
    out = np.array(codons, np.int64, copy=True)
    row, col, value = mutation_flips(rng, lengths, probability, codon_max, used)
    out[row, col] = value
    return out


def mutation_flips(rng, lengths, probability=0.01, codon_max=1000, used=None):
    """The flips :func:`mutate` draws, as (row, column, new codon) arrays (rows ascending;
    a new codon may equal the old one)."""
    span = np.asarray(lengths if used is None else np.minimum(used, lengths), np.int64)
    total = int(span.sum())
    if probability <= 0 or total == 0:
        none = np.zeros(0, np.int64)
        return none, none, none
    if probability >= 1:
        pos = np.arange(total)
    else:
        expect = total * probability
        draws = []
        reach = 0
        while reach < total:
            gaps = rng.geometric(probability, size=int(expect + 6 * np.sqrt(expect) + 16))
            # Gaps past the end are all alike (and tiny probabilities overflow int64).
            steps = np.cumsum(np.clip(gaps, 1, total + 1)) + reach
            draws.append(steps)
            reach = int(steps[-1])
        pos = np.concatenate(draws) - 1
        pos = pos[pos < total]
    starts = np.cumsum(span) - span
    row = np.searchsorted(starts, pos, side="right") - 1
    col = pos - starts[row]
    return row, col, rng.integers(0, codon_max + 1, size=pos.size, dtype=np.int64)


def rank(rng, fitness, valid=None):
    """Per row, column indices from best to worst fitness; invalid entries last.

    Ties are broken by a random draw, so no position is favoured.
    """
    fit = np.asarray(fitness, np.float64)
    fit = np.where(valid, fit, -np.inf) if valid is not None else fit
    tie = rng.random(fit.shape)
    return np.lexsort((tie, -fit), axis=-1)


def truncation(rng, fitness, valid=None, fraction=0.5):
    """Truncation selection per row: (order, k) where order[:, :k[i]] are row i's parents,
    the best ``fraction`` of its valid entries (at least one when any is valid)."""
    order = rank(rng, fitness, valid)
    n_valid = np.asarray(valid, bool).sum(axis=-1) if valid is not None else np.full(len(order), order.shape[-1])
    k = np.where(n_valid > 0, np.maximum(1, (n_valid * fraction).astype(np.int64)), 0)
    return order, k


def elite(rng, fitness, valid=None, size=1):
    """Per row, the indices of the ``size`` best valid entries (the elite)."""
    return rank(rng, fitness, valid)[..., :size]


def within_limits(invalid, lengths, depth, max_length=None, max_depth=None):
    """Children that are valid and respect the genome length and derivation depth limits."""
    ok = ~np.asarray(invalid, bool)
    if max_length:
        ok &= np.asarray(lengths) <= max_length
    if max_depth:
        ok &= np.asarray(depth) <= max_depth
    return ok
