import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gebt.errors import GebtError
from gebt.ge import operators as ops
from gebt.ge.mapper import map_batch


def _rng(seed=0):
    return np.random.default_rng(seed)


def test_uniform_tree_genomes_are_valid_derivations_with_a_tail():
    codons, lengths, used = ops.uniform_tree(_rng(1), "bt", 2000, max_depth=10, codon_max=1000)
    mapped = map_batch("bt", codons, lengths, max_depth=10)
    assert not mapped.invalid.any()
    assert np.array_equal(mapped.used_codons, used)
    assert mapped.depth.max() <= 10
    assert np.array_equal(lengths, used + used // 2)
    cols = np.arange(codons.shape[1])[None, :]
    assert codons.min() >= 0 and codons.max() <= 1000
    assert np.all(codons[cols >= lengths[:, None]] == 0)
    # Not a degenerate population: many distinct trees.
    assert len({mapped.derivation(i) for i in range(2000)}) > 1000


def test_uniform_tree_respects_a_length_limit_and_other_grammars():
    for name in ("sf", "ct", "nm"):
        codons, lengths, used = ops.uniform_tree(_rng(2), name, 500, max_length=50)
        assert lengths.max() <= 50
        assert not map_batch(name, codons, lengths).invalid.any()


def test_uniform_tree_keeps_drawing_until_every_genome_fits():
    # At depth 14 under bt 59 % of derivations exceed 50 codons (tail included); with this
    # seed 20 rounds of redraws (the old limit) still left one, which the pool then refused.
    c, lengths, used = ops.uniform_tree(np.random.default_rng(2), "bt", 6400, max_depth=14, max_length=50)
    assert lengths.max() <= 50 and c.shape[1] <= 50
    assert not map_batch("bt", c, lengths, max_depth=14).invalid.any()


def test_uniform_tree_refuses_limits_that_cannot_fit():
    # The shortest bt derivation reads 7 codons, 10 with its tail: none fits in 9.
    with pytest.raises(GebtError, match="raise ge.max_genome_length or lower ge.max_depth"):
        ops.uniform_tree(np.random.default_rng(0), "bt", 5, max_length=9)


def test_same_seed_same_result():
    a = ops.uniform_tree(_rng(5), "bt", 300)
    b = ops.uniform_tree(_rng(5), "bt", 300)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    c = ops.uniform_tree(_rng(6), "bt", 300)
    assert not np.array_equal(a[0], c[0])


def test_random_genomes():
    codons, lengths = ops.random_genomes(_rng(), 100, 20, codon_max=7)
    assert codons.shape == (100, 20) and np.all(lengths == 20)
    assert codons.min() >= 0 and codons.max() <= 7


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(0, 25), wx=st.integers(1, 30), wy=st.integers(1, 30),
       max_width=st.one_of(st.none(), st.integers(1, 70)))
def test_splice_matches_row_by_row_slicing(seed, n, wx, wy, max_width):
    rng = _rng(seed)
    x, y = rng.integers(1, 1000, (n, wx)), rng.integers(1, 1000, (n, wy))
    lx, ly = rng.integers(1, wx + 1, n), rng.integers(1, wy + 1, n)
    px, py = (rng.random(n) * (lx + 1)).astype(np.int64), (rng.random(n) * (ly + 1)).astype(np.int64)
    out, length = ops._splice(x, lx, px, y, ly, py, max_width)
    rows = [np.concatenate([x[i, : px[i]], y[i, py[i]: ly[i]]]) for i in range(n)]
    width = min(max([len(r) for r in rows] + [1]), max_width or 10**9)
    assert out.shape == (n, width) and length.tolist() == [len(r) for r in rows]
    for i, r in enumerate(rows):
        assert np.array_equal(out[i], np.pad(r[:width], (0, width - len(r[:width]))))


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 30), p=st.sampled_from([0.0, 0.5, 0.9, 1.0]),
       within=st.booleans(), max_width=st.one_of(st.none(), st.integers(1, 90)))
def test_crossover_keeps_lengths_and_codons_in_range(seed, n, p, within, max_width):
    rng = _rng(seed)
    la = rng.integers(1, 40, size=n)
    lb = rng.integers(1, 40, size=n)
    cols = np.arange(40)[None, :]
    # Parent a's codons are in [0, 500], b's in [501, 1000], so a child shows where it was cut.
    a = np.where(cols < la[:, None], rng.integers(0, 501, (n, 40)), 0)
    b = np.where(cols < lb[:, None], rng.integers(501, 1001, (n, 40)), 0)
    ua = np.minimum(la, rng.integers(1, 40, size=n))
    ub = np.minimum(lb, rng.integers(1, 40, size=n))
    c0, n0, c1, n1 = ops.crossover(rng, a, la, ua, b, lb, ub, probability=p, within_used=within,
                                   max_width=max_width)
    if max_width:
        assert c0.shape[1] <= max_width and c1.shape[1] <= max_width
    assert np.all(n0 >= 1) and np.all(n1 >= 1)
    assert np.all(n0 + n1 == la + lb)  # one-point: the codons are redistributed, none lost
    assert c0.min() >= 0 and c0.max() <= 1000 and c1.min() >= 0 and c1.max() <= 1000
    for i in range(n):
        child0, child1 = c0[i, : n0[i]], c1[i, : n1[i]]  # cut at max_width when there is one
        pa = int(np.sum(child0 <= 500))  # a's prefix, then b's suffix
        pb = int(np.sum(child1 > 500))
        if n0[i] > c0.shape[1] or n1[i] > c1.shape[1]:
            continue  # a cut child need not show both parents; its shape is checked above
        assert np.array_equal(child0, np.concatenate([a[i, :pa], b[i, pb: lb[i]]]))
        assert np.array_equal(child1, np.concatenate([b[i, :pb], a[i, pa: la[i]]]))
        crossed = (pa, pb) != (la[i], lb[i])
        if crossed:
            assert 1 <= pa <= (ua[i] if within else la[i]) and 1 <= pb <= (ub[i] if within else lb[i])
        assert np.all(c0[i, n0[i]:] == 0) and np.all(c1[i, n1[i]:] == 0)
    if p == 0.0:
        assert np.array_equal(n0, la) and np.array_equal(n1, lb)


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), p=st.floats(0, 1), codon_max=st.integers(1, 5000))
def test_mutation_keeps_length_and_range(seed, p, codon_max):
    rng = _rng(seed)
    lengths = rng.integers(1, 30, size=20)
    codons = np.where(np.arange(30)[None, :] < lengths[:, None], rng.integers(0, codon_max + 1, (20, 30)), 0)
    used = rng.integers(1, 30, size=20)
    out = ops.mutate(rng, codons, lengths, p, codon_max, used=used)
    assert out.shape == codons.shape
    assert out.min() >= 0 and out.max() <= codon_max
    changed = out != codons
    cols = np.arange(30)[None, :]
    assert not changed[cols >= np.minimum(used, lengths)[:, None]].any()


def test_mutation_rate_is_per_codon():
    rng = _rng(9)
    codons = np.zeros((400, 50), np.int64)
    out = ops.mutate(rng, codons, np.full(400, 50), 0.1, codon_max=10**9)
    assert abs((out != 0).mean() - 0.1) < 0.01
    assert np.array_equal(ops.mutate(rng, codons, np.full(400, 50), 0.0), codons)


def test_truncation_and_elite():
    rng = _rng(4)
    fitness = np.array([[1.0, 5.0, 3.0, 4.0, 2.0, 0.0], [9, 9, 1, 1, 1, 1]], float)
    valid = np.array([[True, False, True, True, True, True], [True] * 6])
    order, k = ops.truncation(rng, fitness, valid, fraction=0.5)
    assert list(k) == [2, 3]
    assert list(order[0, :2]) == [3, 2]  # 5.0 is invalid
    assert set(order[1, :2]) == {0, 1}
    assert ops.elite(rng, fitness, valid)[0, 0] == 3
    assert ops.truncation(rng, fitness, np.zeros_like(valid))[1].tolist() == [0, 0]


def test_ties_are_broken_by_the_seeded_draw():
    fitness = np.zeros((1, 8))
    firsts = {int(ops.elite(_rng(s), fitness)[0, 0]) for s in range(40)}
    assert len(firsts) > 4
    assert ops.elite(_rng(1), fitness)[0, 0] == ops.elite(_rng(1), fitness)[0, 0]


def test_within_limits():
    ok = ops.within_limits([False, False, True, False], [10, 60, 5, 20], [5, 5, 5, 11], max_length=50, max_depth=10)
    assert ok.tolist() == [True, False, False, False]
