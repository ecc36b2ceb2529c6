"""The genetic step with exact expectations, from *marked* genomes.

Marked genomes (tests/_marked.py): every choice count of the ``bt`` grammar divides ``STEP``, so adding ``STEP * j`` to
every codon of a genome leaves its mapping unchanged while each codon now says which candidate
it came from (``codon // STEP``). With that, a child's codons show its parents and cut points,
and the tests check truncation, crossover, mutation and the final choice against a computation
made here from the rules (docs/MODEL.md §5), not from the code under test.
"""

import numpy as np
import pytest
from _marked import STEP, WIDTH, G, K, M, marked_population
from _marked import diversity as _diversity
from _marked import marks as _marks

from gebt.config import default_config
from gebt.evolution.breed import BreedParams, breed
from gebt.ge.mapper import Mapper


def _params(**kw):
    # The paper preset's genetic step (24 children, best half, elite 1, diversity) without
    # mutation, codons up to the marks' range.
    base = dict(mutation_p=0.0, codon_max=STEP * (M + 1) - 1, max_length=WIDTH)
    return BreedParams.from_config(default_config("foraging"), **{**base, **kw})


def _breed(params, seed=7, **pop):
    codons, lengths, used, fitness, valid, mask, parents = marked_population(**pop)
    res = breed(np.random.default_rng(seed), codons, lengths, used, fitness, valid, mask, Mapper(G, cache_size=0),
                params)
    return res, (codons, lengths, used, fitness, valid, mask, parents)


def test_without_crossover_and_mutation_children_are_exact_copies_of_the_top_half():
    res, (codons, lengths, _, _, _, _, parents) = _breed(_params(crossover_p=0.0))
    for a in range(K):
        for c in range(res.children.shape[1]):
            n = res.children_lengths[a, c]
            child = res.children[a, c]
            (src,) = set(_marks(child, n).tolist())  # one candidate's codons only
            assert parents[a, src], (a, c, src)
            assert n == lengths[a, src] and np.array_equal(child[:n], codons[a, src, :n])
            assert not child[n:].any()


@pytest.mark.parametrize("n_valid", [None, (2, 3, 5, 7)])
def test_the_adopted_genome_is_the_most_diverse_of_the_top_half(n_valid):
    # Copies only: the adopted genome must be a top-half candidate with the highest diversity
    # among the top half. The own genome is the most diverse of all but the least fit, and the
    # bottom half is more diverse than the top: breeding from it, or from the own genome
    # alone, picks something else.
    res, (codons, lengths, _, _, valid, mask, parents) = _breed(_params(crossover_p=0.0), n_valid=n_valid)
    for a in range(K):
        top = np.flatnonzero(parents[a])
        div = {j: _diversity(codons[a, j], lengths[a, j]) for j in top}
        best = max(div.values())
        if res.from_child[a]:
            got = res.child_codons[a, : res.child_lengths[a]]
        else:
            got = codons[a, res.candidate[a], : lengths[a, res.candidate[a]]]
        (src,) = set(_marks(np.asarray(got), len(got)).tolist())
        assert src in top and div[src] == best, (a, src, div)
        assert res.score[a] == pytest.approx(best)
    assert res.from_child.any()


def test_with_crossover_every_child_splices_two_distinct_top_half_parents():
    res, (codons, lengths, used, _, _, _, parents) = _breed(_params(crossover_p=1.0))
    spliced = 0
    for a in range(K):
        for c in range(res.children.shape[1]):
            n = int(res.children_lengths[a, c])
            if n > WIDTH:
                continue  # cut at the width and rejected unmapped
            child = res.children[a, c]
            marks = _marks(child, n)
            first = int(marks[0])
            pa = int(np.argmax(marks != first)) if (marks != first).any() else n
            assert parents[a, first]
            assert 1 <= pa <= used[a, first] and np.array_equal(child[:pa], codons[a, first, :pa])
            rest = marks[pa:]
            if rest.size:
                (second,) = set(rest.tolist())
                assert parents[a, second] and second != first
                pb = int(lengths[a, second]) - rest.size
                assert 1 <= pb <= used[a, second]
                assert np.array_equal(child[pa:n], codons[a, second, pb:lengths[a, second]])
                spliced += 1
            else:
                # b[pb:] was empty: the cut of the second parent was at its very end.
                assert pa <= lengths[a, first]
    assert spliced > 0.8 * K * res.children.shape[1]


def test_mutation_flips_codons_at_its_rate_and_zero_flips_none():
    p = 0.3
    res, (codons, lengths, _, _, _, _, _) = _breed(_params(crossover_p=0.0, mutation_p=p))
    changed = total = 0
    for a in range(K):
        for c in range(res.children.shape[1]):
            n = int(res.children_lengths[a, c])
            child = res.children[a, c, :n]
            # The parent: the candidate of that length that most codons still equal.
            same = [(lengths[a, j] == n) * (child == codons[a, j, :n]).sum() for j in range(M)]
            src = int(np.argmax(same))
            assert n == lengths[a, src]
            diff = child != codons[a, src, :n]
            changed += int(diff.sum())
            total += n
            assert child.min() >= 0 and child.max() <= STEP * (M + 1) - 1
    rate = changed / total
    # Binomial over ~60,000 codons: 5 sigma is under 0.01 (a flip to the same value: 1 in 2640).
    assert abs(rate - p) < 0.01, rate


@pytest.mark.parametrize("max_length", [WIDTH, 26])
def test_the_choice_is_the_maximum_selection_score_over_children_and_elite(max_length):
    # With a limit of 26 codons some children sit at it or just above (parents have up to 30):
    # exactly at the limit is allowed.
    res, (codons, lengths, _, fitness, valid, _, _) = _breed(_params(crossover_p=0.9, mutation_p=0.05,
                                                                     max_length=max_length))
    C = res.children.shape[1]
    at_limit = 0
    for a in range(K):
        kid = [_diversity(res.children[a, c], int(res.children_lengths[a, c]), max_length) for c in range(C)]
        at_limit += sum(int(res.children_lengths[a, c]) == max_length and kid[c] > -np.inf for c in range(C))
        assert res.scores[a, :C] == pytest.approx(kid)
        elite = int(np.argmax(np.where(valid[a], fitness[a], -np.inf)))
        assert res.scores[a, C] == pytest.approx(_diversity(codons[a, elite], lengths[a, elite]))
        best = max(kid + [res.scores[a, C]])
        assert res.score[a] == pytest.approx(best)
        if res.from_child[a]:
            got = _diversity(res.child_codons[a], int(res.child_lengths[a]), max_length)
        else:
            assert res.candidate[a] == elite
            got = res.scores[a, C]
        assert got == pytest.approx(best)
    assert max_length == WIDTH or at_limit >= 5


def test_the_second_parent_is_any_other_parent_with_equal_chance():
    # Three parents (ranks 0, 1, 2 = columns 0, 1, 2): the second parent of a pair is the
    # first shifted by 1 or 2 ranks, each about half the time.
    res, (_, _, _, _, _, _, parents) = _breed(_params(crossover_p=1.0))
    offsets = []
    for a in range(K):
        for c in range(0, res.children.shape[1], 2):  # c0 of each pair: a[:pa] + b[pb:]
            n = int(res.children_lengths[a, c])
            m = _marks(res.children[a, c], min(n, WIDTH))
            if (m != m[0]).any():
                offsets.append(int(m[m != m[0]][0] - m[0]) % 3)
    share = np.bincount(offsets, minlength=3) / len(offsets)
    firsts = [int(_marks(res.children[a, c], 1)[0]) for a in range(K) for c in range(0, res.children.shape[1], 2)]
    first_share = np.bincount(firsts, minlength=M) / len(firsts)
    assert np.abs(first_share[:3] - 1 / 3).max() < 0.07 and first_share[3:].sum() == 0, first_share
    assert share[0] == 0 and abs(share[1] - 0.5) < 0.07 and abs(share[2] - 0.5) < 0.07, share  # 6 sigma


@pytest.mark.parametrize("n_valid", [None, (2, 3)])
def test_an_elite_of_two_is_the_two_best_parents_and_the_choice_names_its_column(n_valid):
    # Random selection scores: every candidate can win. The winner is the row's maximum; an
    # elite winner is named by its column (the best parent, or the second best), a child by -1.
    # With 2 or 3 candidates there is one parent only, and the second elite slot is empty.
    res, (_, _, _, fitness, valid, _, parents) = _breed(_params(crossover_p=0.5, selection="random", elite_size=2),
                                                        n_valid=n_valid)
    C = res.children.shape[1]
    won_elite = set()
    for a in range(K):
        best = int(np.argmax(res.scores[a]))
        assert res.score[a] == res.scores[a, best]
        ranked = [j for j in np.argsort(-np.where(valid[a], fitness[a], -np.inf), kind="stable") if parents[a, j]]
        if best < C:
            assert res.from_child[a] and res.candidate[a] == -1
            assert np.array_equal(res.child_codons[a], res.children[a, best])
        else:
            assert not res.from_child[a] and res.candidate[a] == ranked[best - C]
            won_elite.add(best - C)
        if len(ranked) < 2:
            assert res.scores[a, C + 1] == -np.inf  # no second parent: nothing to keep
    assert won_elite == ({0} if n_valid else {0, 1})


def test_an_agent_with_no_valid_candidate_is_an_error():
    codons, lengths, used, fitness, valid, mask, _ = marked_population()
    valid[5] = False
    with pytest.raises(ValueError, match="no valid candidate"):
        breed(np.random.default_rng(0), codons, lengths, used, fitness, valid, mask, Mapper(G), _params())


def test_params_come_from_the_config_and_are_frozen():
    import dataclasses

    from gebt.config import config_from_dict

    cfg = config_from_dict({"task": "foraging"}, [
        "ge.children=7", "ge.crossover_p=0.3", "ge.mutation_p=0.2", "ge.codon_max=77", "ge.max_genome_length=33",
        "ge.max_depth=8", "ge.parent_fraction=0.25", "ge.elite_size=3", "ge.genome_selection=simplified",
        "ge.mutation_within_used=true", "ge.crossover_within_used=false"])
    p = BreedParams.from_config(cfg)
    assert dataclasses.astuple(p) == (7, 0.3, 0.2, 77, 33, 8, 0.25, 3, "simplified", True, False)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.children = 1


def test_with_two_parents_every_pair_is_both_of_them():
    # Four candidates: int(4 / 2) = 2 parents; each crossover pair takes both (docs/MODEL.md §5:
    # variable one-point crossover of two parents), never one twice.
    res, (_, _, _, _, valid, _, parents) = _breed(_params(crossover_p=1.0), n_valid=(4,))
    assert (parents.sum(axis=1) == 2).all()
    for a in range(K):
        for c in range(0, res.children.shape[1], 2):
            n = int(res.children_lengths[a, c])
            m = _marks(res.children[a, c], min(n, WIDTH))
            c1 = res.children[a, c + 1]
            m1 = _marks(c1, min(int(res.children_lengths[a, c + 1]), WIDTH))
            # a[:pa] + b[pb:] and b[:pb] + a[pa:]: the two children start with different parents
            assert m[0] != m1[0], (a, c)
