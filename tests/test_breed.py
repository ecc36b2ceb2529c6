import numpy as np
import pytest

from gebt.config import default_config
from gebt.evolution.breed import BreedParams, breed, selection_score
from gebt.evolution.pool import GenomePool
from gebt.ge import operators as ops
from gebt.ge.mapper import Mapper, map_batch
from gebt.kernels.bytecode import BEHAVIOUR_ID


def _params(**changes):
    return BreedParams.from_config(default_config("foraging"), **changes)


def _population(rng, k, m, grammar="bt"):
    c, l, u = ops.uniform_tree(rng, grammar, k * m, max_length=50)
    mapped = map_batch(grammar, c, l)
    codons = np.zeros((k, m, 50), np.int64)
    codons[:, :, : c.shape[1]] = c.reshape(k, m, -1)
    return codons, l.reshape(k, m), u.reshape(k, m), mapped.behaviour_mask.reshape(k, m)


@pytest.mark.parametrize("selection", ["diversity", "random", "simplified"])
@pytest.mark.parametrize("within_used", [False, True])
def test_a_genetic_step_yields_valid_genomes_within_the_limits(selection, within_used):
    rng = np.random.default_rng(11)
    k, m = 300, 11
    codons, lengths, used, mask = _population(rng, k, m)
    fitness = rng.random((k, m))
    valid = rng.random((k, m)) < 0.8
    valid[:, -1] = True  # the agent's own genome
    params = _params(children=8, mutation_p=0.2, selection=selection, mutation_within_used=within_used)
    res = breed(rng, codons, lengths, used, fitness, valid, mask, Mapper("bt"), params)
    child = res.from_child
    assert child.any() and (~child).any()
    # Adopted children: valid, and within the length and depth limits, re-checked independently.
    again = map_batch("bt", res.child_codons[child], res.child_lengths[child], max_depth=0)
    assert not again.invalid.any()
    assert again.depth.max() <= 10 and res.child_lengths[child].max() <= 50
    assert np.array_equal(again.used_codons, res.child_used[child])
    # Otherwise the elite, which is always a filled (valid) candidate slot.
    elite = res.candidate[~child]
    assert valid[np.flatnonzero(~child), elite].all()


def test_the_elite_is_the_best_parent_and_diversity_picks_the_most_diverse():
    rng = np.random.default_rng(5)
    codons, lengths, used, mask = _population(rng, 200, 6)
    fitness = rng.random((200, 6))
    valid = np.ones((200, 6), bool)
    res = breed(rng, codons, lengths, used, fitness, valid, mask, Mapper("bt"), _params(children=4))
    best = fitness.argmax(axis=1)
    picked_elite = ~res.from_child
    assert np.array_equal(res.candidate[picked_elite], best[picked_elite])
    n_b = 16
    elite_div = selection_score(rng, mask[np.arange(200), best], n_b, "diversity")
    # Never less diverse than the elite it could have kept.
    assert np.all(res.score >= elite_div - 1e-12)


def test_same_seed_same_step():
    out = []
    for _ in range(2):
        rng = np.random.default_rng(99)
        codons, lengths, used, mask = _population(rng, 50, 11)
        fitness = rng.random((50, 11))
        r = breed(rng, codons, lengths, used, fitness, np.ones((50, 11), bool), mask, Mapper("bt"), _params())
        out.append(r)
    assert np.array_equal(out[0].from_child, out[1].from_child)
    assert np.array_equal(out[0].child_codons, out[1].child_codons)
    assert np.array_equal(out[0].candidate, out[1].candidate)


def test_selection_scores():
    rng = np.random.default_rng(0)
    def bits(*names):
        return sum(1 << BEHAVIOUR_ID[n] for n in names)

    m = np.array([bits("Explore"), bits("Explore", "CompositeDrop", "IsCarrying"), bits("CompositeSingleCarry", "CompositeDrop", "Explore"), 0])
    assert selection_score(rng, m, 16, "simplified").tolist() == [0.33, 0.67, 1.0, 0.0]
    assert selection_score(rng, m, 16, "diversity").tolist() == [1 / 16, 3 / 16, 3 / 16, 0.0]
    r = selection_score(rng, m, 16, "random")
    assert r.shape == (4,) and np.all((r >= 0) & (r < 1))
    with pytest.raises(ValueError):
        selection_score(rng, m, 16, "nope")


def test_pool_shares_and_reclaims():
    pool = GenomePool(capacity=4, max_length=10)
    codons = np.arange(30).reshape(3, 10)
    ids = pool.add(codons, np.array([10, 5, 3]), np.array([4, 2, 1]), np.array([1, 2, 3]))
    assert len(set(ids.tolist())) == 3 and pool.size == 3
    assert pool.genome(ids[1]) == [10, 11, 12, 13, 14]
    # Two more than fit: the sweep frees what is no longer referenced (ids[0] and ids[2]).
    more = pool.add(codons[:3], np.array([2, 2, 2]), np.array([1, 1, 1]), np.array([0, 0, 0]),
                    live_ids=lambda: np.array([ids[1]]))
    assert pool.sweeps == 1 and pool.capacity == 4 and pool.size == 4
    assert pool.genome(ids[1]) == [10, 11, 12, 13, 14]
    assert ids[1] not in more.tolist()
    # Everything referenced: the pool grows instead.
    pool.add(codons[:2], np.array([1, 1]), np.array([1, 1]), np.array([0, 0]),
             live_ids=lambda: np.concatenate([[ids[1]], more]))
    assert pool.capacity > 4 and pool.genome(ids[1]) == [10, 11, 12, 13, 14]
    with pytest.raises(ValueError):
        pool.add(np.zeros((1, 11), int), np.array([11]), np.array([1]), np.array([0]))


def test_pool_packs_its_codons_without_changing_ids_or_genomes():
    # The same requests to a pool whose flat array starts nearly empty (it packs and grows)
    # and to one with room for everything (it never packs): the same ids, the same genomes.
    rng = np.random.default_rng(3)
    tight = GenomePool(capacity=6, max_length=12, words=4)
    roomy = GenomePool(capacity=6, max_length=12, words=10_000)
    held = {}
    for _ in range(40):
        n = int(rng.integers(1, 4))
        lengths = rng.integers(0, 13, n)
        codons = rng.integers(0, 1000, (n, 12))
        live = lambda: np.array(sorted(held), np.int64)  # noqa: E731
        a = tight.add(codons, lengths, lengths // 2, np.arange(n), live_ids=live)
        b = roomy.add(codons, lengths, lengths // 2, np.arange(n), live_ids=live)
        assert a.tolist() == b.tolist()
        for gid, c, ln in zip(a, codons, lengths):
            held[int(gid)] = c[:ln].tolist()
        for gid in rng.choice(sorted(held), size=len(held) // 3, replace=False):
            del held[int(gid)]  # no longer referenced: the next sweep frees it
        for gid, want in held.items():
            assert tight.genome(gid) == want == roomy.genome(gid)
        ids = np.array(sorted(held))
        got, lens, used, _ = tight.get(ids)
        assert got.shape == (len(ids), 12) and (lens == [len(held[i]) for i in ids]).all()
        for row, gid in zip(got, ids):  # the rows padded with zeros past each genome
            assert row.tolist() == held[gid] + [0] * (12 - len(held[gid]))
        assert tight.top <= tight.words and tight.flat[tight.words:].tolist() == [0] * 12  # the padding stays 0
    assert tight.packs >= 3 and roomy.packs == 0 and tight.sweeps == roomy.sweeps >= 3
    assert tight.lengths[tight.alive].sum() <= tight.top  # the genomes it holds lie below the top


def test_pool_keeps_codons_above_the_int16_range():
    # Codon values up to ge.codon_max must come back as stored: int16 would wrap 40000.
    pool = GenomePool(capacity=4, max_length=3, codon_dtype=np.int32)
    (i,) = pool.add(np.array([[40000, 1, 32768]]), np.array([3]), np.array([2]), np.array([0]))
    assert pool.genome(i) == [40000, 1, 32768]
    small = GenomePool(capacity=4, max_length=3)
    with pytest.raises(ValueError, match="does not fit"):
        small.add(np.array([[40000, 1, 2]]), np.array([3]), np.array([2]), np.array([0]))


def test_an_evolution_with_large_codons_stores_them_exactly(ti_cpu):
    from gebt.config import config_from_dict
    from gebt.evolution.geese import Evolution

    e = Evolution(config_from_dict({"task": "foraging"}, ["evolution.agents=8", "ge.codon_max=60000"]))
    codons, lengths, _, _ = e.pool.get(e.genomes())
    assert codons.max() > 32767  # drawn up to 60000 and kept
    again = map_batch(e.grammar, codons, lengths)
    assert not again.invalid.any()


def test_diversity_of_a_one_behaviour_grammar():
    assert selection_score(np.random.default_rng(0), np.array([1, 0]), 1, "diversity").tolist() == [1.0, 0.0]


def test_fittest_adoption_takes_the_fittest_valid_candidate_mutated_or_as_it_is():
    from gebt.evolution.breed import adopt_fittest

    rng = np.random.default_rng(23)
    k, m = 400, 7
    codons, lengths, used, _ = _population(rng, k, m)
    fitness = rng.random((k, m))
    valid = rng.random((k, m)) < 0.7
    valid[:, -1] = True
    fitness[:, 2] = np.where(valid[:, 2], 5.0, fitness[:, 2])  # column 2 wins wherever it is filled
    fitness[~valid] = 10.0  # empty slots' values must not count
    params = _params(mutation_p=0.3, mutation_within_used=True)
    res = adopt_fittest(rng, codons, lengths, used, fitness, valid, Mapper("bt"), params)
    rows = np.arange(k)
    masked = np.where(valid, fitness, -np.inf)
    best = masked.argmax(axis=1)
    assert np.array_equal(best[valid[:, 2]], np.full(valid[:, 2].sum(), 2))
    mutant, kept = res.from_child, ~res.from_child
    assert mutant.any() and kept.any()
    # A kept genome is the fittest candidate itself; a mutant differs from it only inside its
    # used codons, at about mutation_p of them, and maps to a valid tree within the limits.
    assert np.array_equal(res.candidate[kept], best[kept]) and (res.candidate[mutant] == -1).all()
    src = codons[rows, best]
    changed = res.child_codons != src
    inside = np.arange(codons.shape[2])[None, :] < np.minimum(used, lengths)[rows, best][:, None]
    assert not (changed & ~inside).any()
    share = changed[mutant].sum() / inside[mutant].sum()
    assert 0.2 < share < 0.3  # flips draw the same value 1 in 1,000 times
    again = map_batch("bt", res.child_codons[mutant], res.child_lengths[mutant], max_depth=0)
    assert not again.invalid.any() and again.depth.max() <= 10
    assert np.array_equal(res.child_lengths, lengths[rows, best])
    # Mutation off: every agent adopts a mapped copy of its fittest candidate.
    same = adopt_fittest(rng, codons, lengths, used, fitness, valid, Mapper("bt"), _params(mutation_p=0.0))
    assert same.from_child.all() and np.array_equal(same.child_codons, src)
    # Without within_used the flips reach the whole genome, tail included.
    whole = adopt_fittest(rng, codons, lengths, used, fitness, valid, Mapper("bt"), _params(mutation_p=0.3))
    tail = (np.arange(codons.shape[2])[None, :] < lengths[rows, best][:, None]) & ~inside
    assert (whole.child_codons != src)[tail].any()


def test_fittest_adoption_cannot_be_combined_with_the_2019_adoption():
    from gebt.config import config_from_dict
    from gebt.errors import GebtError

    assert config_from_dict({"task": "foraging", "ge": {"adoption": "fittest"}}).ge.adoption == "fittest"
    with pytest.raises(GebtError, match="ge.adoption 'fittest' replaces the genetic step"):
        config_from_dict({"task": "foraging", "ge": {"adoption": "fittest"}, "compat": {"adoption_2019": True}})
