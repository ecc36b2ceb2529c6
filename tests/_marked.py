"""Marked genomes for exact tests of the genetic step.

Every choice count of the ``bt`` grammar divides ``STEP`` (330), so adding ``STEP * (j + 1)``
to every codon of a genome leaves its mapping unchanged while each codon now says which
candidate ``j`` it came from (``codon // STEP - 1``).
"""

import math

import numpy as np

from gebt.ge import operators as ops
from gebt.ge.grammar import load_grammar
from gebt.ge.mapper import map_batch, map_genome

G = load_grammar("bt")
STEP = int(np.lcm.reduce(G.n_choices.astype(np.int64)))
M = 7  # candidates per agent: six received genomes and the agent's own (the last column)
K = 160  # agents breeding at once
WIDTH = 50


def leaf_names(tree):
    if tree["type"] in ("sequence", "selector"):
        return set().union(*(leaf_names(c) for c in tree["children"]))
    return {tree["behavior"]}


def diversity(codons, length, max_length=WIDTH, max_depth=10):
    """Selection score of one genome from the rules: distinct behaviour names among its leaves
    over the names the grammar can produce; -inf when it may not be picked."""
    r = map_genome(G, [int(c) for c in codons[:length]], max_depth=max_depth)
    if r.invalid or length > max_length or r.depth > max_depth:
        return -math.inf
    return len(leaf_names(r.tree)) / len(G.behaviours)


def marks(row, length):
    return np.asarray(row)[:length] // STEP - 1


def marked_population(seed=3, n_valid=None, k=K, m=M, n_low=3):
    """k agents x m candidates, fitness falling with the column: the first ``n_low`` columns
    hold the *least* diverse genomes, the others (the own genome, last, included) the most
    diverse, so breeding from anything but the best candidates shows in the choice.

    ``n_valid`` (a sequence, cycled over the agents): how many candidates each agent has;
    the empty slots are the repository's last ones (the own genome is always there).
    Returns codons [k, m, WIDTH], lengths, used, fitness, valid, mask and the parents (bool
    [k, m]: the best int(n_valid / 2) valid candidates, the truncation rule of docs/MODEL.md §5).
    """
    rng = np.random.default_rng(seed)
    c, blen, _ = ops.uniform_tree(rng, G, 4 * k * m, codon_max=STEP - 1, max_length=30)
    div = map_batch(G, c, blen).diversity()
    order = np.argsort(div, kind="stable")
    n_high = m - n_low
    low, high = order[: k * n_low], order[-k * n_high:]
    assert div[low].max() < div[high].min()
    codons = np.zeros((k, m, WIDTH), np.int64)
    lengths = np.zeros((k, m), np.int64)
    for a in range(k):
        picks = list(low[n_low * a:n_low * (a + 1)]) + list(high[n_high * a:n_high * (a + 1)])
        for j, g in enumerate(picks):
            codons[a, j, : blen[g]] = c[g, : blen[g]] + STEP * (j + 1)
            lengths[a, j] = blen[g]
    fitness = np.tile(10.0 * np.arange(m, 0, -1), (k, 1))
    fitness[:, -1] = 1.0
    mapped = map_batch(G, codons.reshape(k * m, WIDTH), lengths.reshape(-1))
    assert not mapped.invalid.any()
    used = mapped.used_codons.reshape(k, m)
    mask = mapped.behaviour_mask.reshape(k, m)
    valid = np.ones((k, m), bool)
    if n_valid is not None:
        for a in range(k):
            valid[a, n_valid[a % len(n_valid)] - 1:m - 1] = False
    parents = np.zeros((k, m), bool)
    for a in range(k):
        cols = np.flatnonzero(valid[a])
        best = cols[np.argsort(-fitness[a, cols], kind="stable")]
        parents[a, best[: len(cols) // 2]] = True
    return codons, lengths, used, fitness, valid, mask, parents
