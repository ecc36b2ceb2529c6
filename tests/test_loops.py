"""The host's loops (gebt/ge/loops.py) give the same arrays compiled (numba) and in plain Python.

A short process runs them in Python, a long one compiled, so both must agree exactly: here on
random genomes of every shipped grammar, with wraps and depth limits, and on whole genetic
steps with the same draws.
"""

import numpy as np
import pytest

from gebt.config import default_config
from gebt.evolution.breed import BreedParams, breed
from gebt.ge import loops
from gebt.ge import operators as ops
from gebt.ge.derivation import forest_from_batch
from gebt.ge.mapper import BatchResult, map_batch

GRAMMARS = ["bt", "sf", "ct", "nm", "ppa_foraging", "ppa_nest", "ppa_transport"]


def _both(monkeypatch, fn):
    out = []
    for mode in ("never", "always"):
        monkeypatch.setenv("GEBT_JIT", mode)
        out.append(fn())
    return out


@pytest.mark.parametrize("grammar", GRAMMARS)
def test_the_mapper_and_the_derivation_walk_agree_compiled_and_in_python(monkeypatch, grammar):
    rng = np.random.default_rng(23)
    codons = rng.integers(-5, 3000, size=(400, 60))
    lengths = rng.integers(0, 61, size=400)
    tree_codons, tree_lengths, _ = ops.uniform_tree(rng, grammar, 200)
    for max_depth, max_wraps in ((10, 0), (0, 2), (4, 1)):
        py, jit = _both(monkeypatch, lambda d=max_depth, w=max_wraps: map_batch(grammar, codons, lengths, d, w))
        for name in BatchResult.FIELDS + ("derivations",):
            assert np.array_equal(getattr(py, name), getattr(jit, name)), (name, max_depth, max_wraps)
    py, jit = _both(monkeypatch, lambda: forest_from_batch(map_batch(grammar, tree_codons, tree_lengths)))
    assert py[1].all() and jit[1].all()
    for name in py[0].__slots__:
        assert np.array_equal(getattr(py[0], name), getattr(jit[0], name)), name


@pytest.mark.parametrize("within_used", [False, True])
def test_a_genetic_step_is_the_same_compiled_and_in_python(monkeypatch, within_used):
    k, m = 60, 7
    rng = np.random.default_rng(5)
    c, lengths, used = ops.uniform_tree(rng, "bt", k * m, max_length=50)
    codons = np.zeros((k * m, 50), np.int64)
    codons[:, : c.shape[1]] = c
    mask = map_batch("bt", codons, lengths).behaviour_mask
    fitness = rng.random((k, m))
    valid = rng.random((k, m)) < 0.7
    valid[:, -1] = True
    # 5 children: the last pair's second child is dropped.
    params = BreedParams.from_config(default_config("foraging"), children=5, mutation_p=0.1,
                                     mutation_within_used=within_used)

    def step():
        from gebt.ge.mapper import Mapper

        return breed(np.random.default_rng(9), codons.reshape(k, m, 50), lengths.reshape(k, m),
                     used.reshape(k, m), fitness, valid, mask.reshape(k, m), Mapper("bt", cache_size=0), params)

    py, jit = _both(monkeypatch, step)
    for name in ("from_child", "candidate", "child_codons", "child_lengths", "child_used", "child_mask", "score",
                 "children", "children_lengths", "scores"):
        assert np.array_equal(getattr(py, name), getattr(jit, name)), name
    assert np.array_equal(py.mapped.derivations, jit.mapped.derivations)
    assert py.from_child.any()


def test_the_splice_matches_the_numpy_crossover(monkeypatch):
    # splice_pairs lays children out pair by pair straight from the candidates; ops.crossover
    # is the reference (the same cut points give the same children).
    rng = np.random.default_rng(4)
    k, m, width = 30, 6, 40
    cand = rng.integers(0, 1000, size=(k, m, width))
    lengths = rng.integers(1, width + 1, size=(k, m))
    pairs, children = 3, 5
    prow = np.repeat(np.arange(k), pairs)
    pa, pb = rng.integers(0, m, size=k * pairs), rng.integers(0, m, size=k * pairs)
    la, lb = lengths[prow, pa], lengths[prow, pb]
    cut_a, cut_b = 1 + (rng.random(k * pairs) * la).astype(np.int64), 1 + (rng.random(k * pairs) * lb).astype(np.int64)
    ref0, _ = ops._splice(cand[prow, pa], la, cut_a, cand[prow, pb], lb, cut_b, max_width=30)
    ref1, _ = ops._splice(cand[prow, pb], lb, cut_b, cand[prow, pa], la, cut_a, max_width=30)
    for mode in ("never", "always"):
        monkeypatch.setenv("GEBT_JIT", mode)
        out = np.zeros((k * children, 30), np.int32)
        loops.run("splice_pairs", 0, cand, lengths, prow, pa, pb, cut_a, cut_b, pairs, children, out)
        got = out.reshape(k, children, 30)
        r0, r1 = ref0.reshape(k, pairs, -1), ref1.reshape(k, pairs, -1)
        for j in range(pairs):
            assert np.array_equal(got[:, 2 * j, : r0.shape[2]], r0[:, j]), (mode, j)
            if 2 * j + 1 < children:
                assert np.array_equal(got[:, 2 * j + 1, : r1.shape[2]], r1[:, j]), (mode, j)
        assert not got[:, :, max(r0.shape[2], r1.shape[2]):].any()


def test_auto_mode_starts_numba_only_past_its_threshold(monkeypatch):
    monkeypatch.setenv("GEBT_JIT", "auto")
    monkeypatch.setattr(loops, "_work", 0)
    monkeypatch.setattr(loops, "_compiled", {})
    map_batch("bt", np.ones((10, 20), np.int64))
    assert loops._compiled == {}  # 200 codons: plain Python
    big = np.random.default_rng(1).integers(0, 1000, size=(loops.JIT_AFTER // 40 + 1, 40))
    map_batch("bt", big)
    assert set(loops._compiled) == {"map_rows"}
    monkeypatch.setenv("GEBT_JIT", "sometimes")
    with pytest.raises(ValueError, match="GEBT_JIT='sometimes'"):
        map_batch("bt", np.ones((1, 5), np.int64))


def test_the_pool_gathers_the_same_rows_compiled_and_with_numpy(monkeypatch):
    from gebt.evolution.pool import GenomePool

    rng = np.random.default_rng(5)
    pool = GenomePool(64, max_length=12, codon_dtype=np.int16, words=256)
    lengths = rng.integers(1, 13, size=40)
    codons = np.where(np.arange(12) < lengths[:, None], rng.integers(0, 2000, size=(40, 12)), 0)
    ids = pool.add(codons, lengths, np.minimum(lengths, 5), rng.integers(0, 8, size=40))
    pick = rng.choice(ids, size=(7, 9))
    py, jit = _both(monkeypatch, lambda: pool.get(pick))
    for a, b in zip(py, jit):
        assert a.dtype == b.dtype == np.int64 and np.array_equal(a, b)
    assert py[0].shape == (7, 9, 12)
    order = {int(g): k for k, g in enumerate(ids)}
    for idx in np.ndindex(7, 9):
        k = order[int(pick[idx])]
        assert py[0][idx].tolist() == codons[k].tolist()  # the genome's codons, zeros past its length
