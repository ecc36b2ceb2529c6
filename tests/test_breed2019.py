"""The 2019 genetic step (gebt/evolution/breed2019.py) with exact expectations computed here from the
2019 rules (COMPAT2019.md items 3 and 4), not from the code under test.

Marked genomes (the technique of tests/_marked.py, here for the ``sf`` grammar): every choice
count of ``sf`` divides ``STEP``, so adding ``STEP * (j + 1)`` to every codon of entry j leaves
its mapping unchanged while each codon says which entry it came from.
"""

import collections
import math

import numpy as np
import pytest

from gebt.config import default_config
from gebt.evolution.breed import BreedParams
from gebt.evolution.breed2019 import behaviour_counts, breed_2019, diversity25, names_2019
from gebt.ge import operators as ops
from gebt.ge.grammar import load_grammar
from gebt.ge.mapper import Mapper, map_batch, map_genome
from gebt.kernels.bytecode import BEHAVIOUR_ID, BEHAVIOURS

G = load_grammar("sf")
STEP = int(np.lcm.reduce(G.n_choices.astype(np.int64)))
NAMES = names_2019("sf")
WIDTH = 50


def _params(**kw):
    # parameters/swarm_sf.txt and PonyGE2's defaults with the agent's POPULATION_SIZE 25.
    base = {"children": 24, "crossover_p": 0.9, "mutation_p": 0.1, "codon_max": 2000, "max_length": WIDTH,
            "max_depth": 10, "parent_fraction": 0.5, "elite_size": 1, "mutation_within_used": True,
            "crossover_within_used": True}
    return BreedParams.from_config(default_config("foraging"), **{**base, **kw})


def _population(k, m, seed=3, marked=True):
    """k agents x m entries of valid sf genomes with tails (used < length), marked by entry."""
    rng = np.random.default_rng(seed)
    c, n, u = ops.uniform_tree(rng, G, k * m, codon_max=STEP - 1, max_length=30)
    assert (u < n).all()
    codons = np.zeros((k * m, WIDTH), np.int64)
    codons[:, : c.shape[1]] = c
    codons = codons.reshape(k, m, WIDTH)
    lengths, used = n.reshape(k, m), u.reshape(k, m)
    if marked:
        cols = np.arange(WIDTH)[None, None, :]
        codons = np.where(cols < lengths[..., None], codons + STEP * (np.arange(m) + 1)[None, :, None], 0)
    return codons, lengths, used


def _marks(row, n):
    return set((np.asarray(row)[:n] // STEP - 1).tolist())


def _expanded(fitness, count):
    """The 2019 storage as a list of entry indices, sorted by fitness, descending, stably."""
    lst = [j for j in range(len(count)) for _ in range(int(count[j]))]
    return sorted(lst, key=lambda j: -fitness[j])


def _leaves(tree):
    if tree["type"] in ("sequence", "selector"):
        return [x for c in tree["children"] for x in _leaves(c)]
    return [tree["behavior"]]


def _div25(execution, names):
    """bt_diversity.calcualte_diversity, written out for one dict of leaf counts."""
    keys, values = sorted(execution), sorted(execution.values())
    s, b = sum(values), len(names)
    divisor = math.ceil(s / b) * b
    if keys == names and s % b == 0 and values[0] == int(s / b):
        d = 1
    elif keys == names and values[0] <= int(s / b):
        rest = [nm for nm, c in execution.items() if c - values[0] > 0]
        d = 1.0 - (len(set(rest) & set(names)) * values[-2] / 100.0)
    else:
        d = len(set(execution) & set(names)) * 1.0 / divisor
    return round(d * 25, 4)


def _score(codons, n, params):
    """A child's 2019 fitness: diversity x 25 of its tree; -inf when invalid (NaN in 2019)."""
    r = map_genome(G, [int(c) for c in codons[:n]], max_depth=params.max_depth)
    if r.invalid:
        return -math.inf
    return _div25(collections.Counter(_leaves(r.tree)), NAMES)


def _run(params, codons, lengths, used, fitness, count, valid=None, seed=7):
    valid = np.ones(count.shape, bool) if valid is None else valid
    return breed_2019(np.random.default_rng(seed), codons, lengths, used, fitness, count, valid,
                      Mapper(G, max_depth=params.max_depth, cache_size=0), params, NAMES)


# -- the fitness ---------------------------------------------------------------------------------


def test_names_2019_are_the_lists_of_bt_diversity_sorted():
    default = ["CompositeDrop", "CompositeSingleCarry", "Explore", "IsCarrying", "IsDropable", "IsVisitedBefore",
               "MoveAway", "MoveTowards", "NeighbourObjects"]
    assert names_2019("sf") == default and names_2019("nm") == default
    assert names_2019("ct") == ["CompositeDropPartial", "CompositeMultipleCarry", "Explore", "IsInPartialAttached",
                                "IsVisitedBefore", "MoveAway", "MoveTowards", "NeighbourObjects"]
    assert names_2019("bt") == sorted(load_grammar("bt").behaviours)


def _row(**named):
    row = np.zeros(len(BEHAVIOURS), np.int64)
    for name, c in named.items():
        row[BEHAVIOUR_ID[name]] = c
    return row


def _all(values):
    return _row(**dict(zip(NAMES, values)))


@pytest.mark.parametrize("row, want", [
    # Branch 1: all 9 names, S = 18 divisible by 9, the smallest count is 18 / 9 = 2.
    (_all([2] * 9), 25.0),
    (_all([1] * 9), 25.0),
    # Branch 2: all names, not all equal. S = 11, min 1 <= int(11/9) = 1; one count above the
    # min; second largest 1: 1 - 1 * 1 / 100 = 0.99 -> 24.75.
    (_all([1] * 8 + [3]), 24.75),
    # S = 18 divisible by 9 but min 1 != 2: branch 2; one above min, v[-2] = 1 -> 24.75.
    (_all([1] * 8 + [10]), 24.75),
    # [1, 2 x 7, 3]: S = 18, min 1; 8 above min; v[-2] = 2: 1 - 16 / 100 = 0.84 -> 21.0.
    (_all([1] + [2] * 7 + [3]), 21.0),
    # [1, 20 x 8]: 8 above min, v[-2] = 20: 1 - 160 / 100 = -0.6 -> -15.0.
    (_all([1] + [20] * 8), -15.0),
    # [2, 3, 5, 4, 2, 2, 2, 2, 2]: S = 24, min 2 <= 2; 3 above min; v[-2] = 4: 1 - 12 / 100 -> 22.0.
    (_all([2, 3, 5, 4, 2, 2, 2, 2, 2]), 22.0),
    # Branch 3: 3 names, S = 4; divisor ceil(4 / 9) * 9 = 9: 3 / 9 * 25 = 8.3333...
    (_row(Explore=2, IsCarrying=1, MoveAway=1), 8.3333),
    # 5 names x 2: S = 10, divisor ceil(10 / 9) * 9 = 18: 5 / 18 * 25 = 6.9444...
    (_row(Explore=2, IsCarrying=2, MoveAway=2, IsDropable=2, CompositeDrop=2), 6.9444),
    # 1 name, 30 leaves: divisor ceil(30 / 9) * 9 = 36: 25 / 36 = 0.69444...
    (_row(Explore=30), 0.6944),
    # All 9 names once plus a name outside the list: keys differ, branch 3: 9 / 18 * 25 = 12.5.
    (_row(CompositeMultipleCarry=1, **dict(zip(NAMES, [1] * 9))), 12.5),
    # 2 names of the list, 1 outside: S = 3, divisor 9: 2 / 9 * 25 = 5.5555... -> 5.5556.
    (_row(Explore=1, MoveAway=1, CompositeMultipleCarry=1), 5.5556),
])
def test_diversity25_by_hand(row, want):
    assert diversity25(row[None, :], NAMES)[0] == want


def test_diversity25_uses_the_names_it_is_given():
    ct = names_2019("ct")
    row = _row(**dict(zip(ct, [1] * 8)))
    assert diversity25(row[None, :], ct)[0] == 25.0  # branch 1 for ct's 8 names
    # For sf's 9 names: 5 of them present (Explore, IsVisitedBefore, MoveAway, MoveTowards,
    # NeighbourObjects), S = 8, divisor 9: 5 / 9 * 25 = 13.8888... -> 13.8889.
    assert diversity25(row[None, :], NAMES)[0] == 13.8889
    assert np.isnan(diversity25(np.zeros((1, len(BEHAVIOURS)), np.int64), NAMES)[0])  # no leaf
    # One leaf is a tree too: S = 1, divisor 9: 1 / 9 * 25 = 2.7778.
    assert diversity25(_row(Explore=1)[None, :], NAMES)[0] == 2.7778 == _div25({"Explore": 1}, NAMES)


def test_two_names_use_the_second_largest_count():
    # B = 2 (branch 2): A = 1, B = 3: S = 4, min 1 != 2; one above min, v[-2] = 1: 0.99 x 25.
    names = sorted(["Explore", "MoveAway"])
    execution = {"Explore": 1, "MoveAway": 3}
    assert diversity25(_row(**execution)[None, :], names)[0] == _div25(execution, names) == 24.75
    # S = 3, odd: not branch 1 though the smallest count is int(S / B) = 1; branch 2 again.
    execution = {"Explore": 1, "MoveAway": 2}
    assert diversity25(_row(**execution)[None, :], names)[0] == _div25(execution, names) == 24.75


def test_one_name_takes_branch_1_or_the_share_of_names_present():
    # B = 1: the names' counts alone are always "exact and even" (branch 1, 25); a leaf
    # outside the list sends the tree to branch 3: 1 present / (ceil(3 / 1) * 1) x 25.
    for execution, want in (({"Explore": 3}, 25.0), ({"Explore": 2, "MoveAway": 1}, 8.3333)):
        assert diversity25(_row(**execution)[None, :], ["Explore"])[0] == _div25(execution, ["Explore"]) == want


def test_check_ind_keeps_a_child_of_exactly_the_length_limit():
    import types

    from gebt.evolution.breed2019 import _passes

    params = _params(max_length=10, max_depth=5)
    mapped = types.SimpleNamespace(invalid=np.array([False, False, False, True]), depth=np.array([5, 5, 6, 99]))
    assert _passes(mapped, np.array([10, 11, 9, 10]), params, False).tolist() == [True, False, False, True]
    assert _passes(mapped, np.array([10, 11, 9, 10]), params, True).tolist() == [True, False, False, False]


def test_a_name_the_kernel_lacks_counts_zero():
    # A name of the list that is no behaviour here is never present: with the last behaviour
    # (outside sf's list) counted too, the keys are not the names (branch 3).
    last = BEHAVIOURS[-1]
    assert last not in NAMES
    names = sorted(NAMES + ["NotABehaviour"])
    execution = {**dict.fromkeys(NAMES, 1), last: 1}
    row = _row(**execution)
    assert diversity25(row[None, :], names)[0] == _div25(execution, names) == 22.5  # 9 / 10 * 25


@pytest.mark.parametrize("grammar", ["sf", "ct", "bt"])
def test_behaviour_counts_are_the_leaves_of_the_trees(grammar):
    rng = np.random.default_rng(5)
    n = 600
    codons = rng.integers(0, 2001, size=(n, WIDTH))
    lengths = rng.integers(3, WIDTH + 1, size=n)
    mapped = map_batch(grammar, codons, lengths)
    counts = behaviour_counts(mapped)
    assert counts.shape == (n, len(BEHAVIOURS))
    assert mapped.invalid.any() and (~mapped.invalid).any()
    for i in range(n):
        r = map_genome(grammar, codons[i, : lengths[i]])
        want = np.zeros(len(BEHAVIOURS), np.int64)
        if not r.invalid:
            for name, c in collections.Counter(_leaves(r.tree)).items():
                want[BEHAVIOUR_ID[name]] = c
        assert np.array_equal(counts[i], want), (i, r.tree)


def test_diversity25_of_real_trees_matches_the_rule():
    rng = np.random.default_rng(9)
    codons = rng.integers(0, 2001, size=(400, WIDTH))
    lengths = rng.integers(5, WIDTH + 1, size=400)
    mapped = map_batch(G, codons, lengths)
    got = diversity25(behaviour_counts(mapped), NAMES)
    for i in np.flatnonzero(~mapped.invalid):
        assert got[i] == _score(codons[i], lengths[i], _params())


# -- parents, multiplicities, pairing -----------------------------------------------------------


def test_copies_only_come_from_the_top_half_of_the_expanded_storage():
    k, m = 150, 6
    codons, lengths, used = _population(k, m)
    rng = np.random.default_rng(1)
    count = rng.integers(1, 4, size=(k, m))
    fitness = rng.integers(0, 4, size=(k, m)).astype(float)  # many ties: cuts fall inside them
    res = _run(_params(crossover_p=0.0, mutation_p=0.0, codon_max=STEP * (m + 1) - 1), codons, lengths, used,
               fitness, count)
    assert res.children.shape[:2] == (k, 24)
    for a in range(k):
        lst = _expanded(fitness[a], count[a])
        parents = set(lst[: len(lst) // 2])
        for c in range(24):
            n = res.children_lengths[a, c]
            (src,) = _marks(res.children[a, c], n)
            assert src in parents, (a, c, src, lst)
            assert n == lengths[a, src] and np.array_equal(res.children[a, c, :n], codons[a, src, :n])
        if not res.from_child[a]:
            assert res.candidate[a] == lst[0]


def _fixed_storage(k):
    # Entries 1 and 3 tie at 9, 0 and 2 at 5. Expanded and sorted: 1, 3, 3, 0, 0, 2, 2, 2, 4 x 4;
    # the parents are its first int(12 / 2) = 6: entry 1 once, 3 twice, 0 twice, 2 once.
    fitness = np.tile([5.0, 9.0, 5.0, 9.0, 1.0], (k, 1))
    count = np.tile([2, 1, 3, 2, 4], (k, 1))
    return fitness, count


def test_a_multiplicity_makes_a_genome_proportionally_more_frequent_as_a_parent():
    k, m = 400, 5
    codons, lengths, used = _population(k, m, seed=4)
    fitness, count = _fixed_storage(k)
    res = _run(_params(crossover_p=0.0, mutation_p=0.0, codon_max=STEP * (m + 1) - 1), codons, lengths, used,
               fitness, count)
    lst = _expanded(fitness[0], count[0])
    share = collections.Counter(lst[: len(lst) // 2])
    n_par = sum(share.values())
    got = collections.Counter()
    for a in range(k):
        for c in range(res.children.shape[1]):
            (src,) = _marks(res.children[a, c], res.children_lengths[a, c])
            got[src] += 1
    total = sum(got.values())
    assert set(got) <= set(share)
    for j, mult in share.items():
        p = mult / n_par
        sigma = math.sqrt(total * p * (1 - p))
        assert abs(got[j] - total * p) < 6 * sigma, (j, got, share)


def test_two_copies_of_one_genome_can_be_paired():
    # sample(parents, 2) draws two distinct positions: entries 3 and 0 fill two parent
    # positions each and can be crossed with themselves; 1 and 2 fill one and never are.
    k, m = 300, 5
    codons, lengths, used = _population(k, m, seed=6)
    fitness, count = _fixed_storage(k)
    res = _run(_params(crossover_p=1.0, mutation_p=0.0, codon_max=STEP * (m + 1) - 1), codons, lengths, used,
               fitness, count)
    selfed = collections.Counter()
    for a in range(k):
        for c in range(res.children.shape[1]):
            n = res.children_lengths[a, c]
            marks = _marks(res.children[a, c], n)
            assert marks <= {0, 1, 2, 3}
            if len(marks) == 1:  # both parts from one entry (its tail makes any other pair show)
                (src,) = marks
                if n != lengths[a, src] or not np.array_equal(res.children[a, c, :n], codons[a, src, :n]):
                    selfed[src] += 1
    assert selfed[0] > 0 and selfed[3] > 0
    assert selfed[1] == 0 and selfed[2] == 0


# -- the adoption ---------------------------------------------------------------------------------


@pytest.mark.parametrize("crossover_p, mutation_p, children", [(0.0, 0.0, 24), (0.9, 0.1, 24), (0.9, 0.1, 25)])
def test_the_elite_wins_ties_and_otherwise_the_first_best_child(crossover_p, mutation_p, children):
    # An odd GENERATION_SIZE makes one pair more than it keeps: the worst child is the one
    # left out (children sorted best first, then cut to GENERATION_SIZE + ELITE_SIZE).
    k, m = 240, 6
    params = _params(crossover_p=crossover_p, mutation_p=mutation_p, codon_max=STEP * (m + 1) - 1,
                     children=children)
    codons, lengths, used = _population(k, m, seed=8)
    rng = np.random.default_rng(2)
    count = rng.integers(1, 3, size=(k, m))
    # The top entry (the elite) is at a random column; its fitness ties the best parent's
    # diversity x 25, lies just below it, or far below every child.
    top = rng.integers(0, m, size=k)
    fitness = np.zeros((k, m))
    for a in range(k):
        div = [_score(codons[a, j], lengths[a, j], params) for j in range(m)]
        others = [j for j in range(m) if j != top[a]]
        fitness[a, others] = -30.0 - rng.permutation(m - 1)
        fitness[a, top[a]] = (max(div), max(div) - 0.5, -20.0)[a % 3]
    res = _run(params, codons, lengths, used, fitness, count)
    ties = 0
    for a in range(k):
        n_kids = res.children.shape[1]
        score = [_score(res.children[a, c], res.children_lengths[a, c], params) for c in range(n_kids)]
        assert np.array_equal(res.scores[a, :n_kids], score)
        best = max(score)
        elite_fit = fitness[a, top[a]]
        ties += elite_fit == best
        if elite_fit >= best:
            assert not res.from_child[a] and res.candidate[a] == top[a], (a, elite_fit, best)
            assert res.score[a] == elite_fit
        else:
            first = score.index(best)
            assert res.from_child[a] and res.score[a] == best, (a, elite_fit, best)
            assert res.candidate[a] == -1  # no candidate column: the child is adopted
            n = res.children_lengths[a, first]
            assert res.child_lengths[a] == n and np.array_equal(res.child_codons[a, :n], res.children[a, first, :n])
    assert ties > 10
    assert res.from_child.sum() > 10


@pytest.mark.parametrize("limit", ["wide", "the longest parent"])
def test_the_crossover_round_keeps_the_accepted_pairs_in_draw_order(limit):
    # sample(parents, 2) per pair: two distinct positions x, y of the parent list, drawn as
    # x = floor(u * n), y = floor(u' * (n - 1)) shifted past x. Crossover off, every pair
    # accepted (copies of valid genomes within the limits, the longest exactly at the length
    # limit in the second case): agent a's pair s is the copies of its s-th draw, child 2s of
    # position x and child 2s + 1 of position y.
    from gebt.evolution.breed2019 import _crossover_rounds

    k, m = 8, 6
    codons, lengths, used = _population(k, m, seed=12)
    params = _params(crossover_p=0.0, mutation_p=0.0, codon_max=STEP * (m + 1) - 1,
                     max_length=WIDTH if limit == "wide" else int(lengths.max()))
    mapper = Mapper(G, max_depth=params.max_depth, cache_size=0)
    kids, kid_len, kid_invalid, kid_used = _crossover_rounds(np.random.default_rng(5), codons, lengths, used,
                                                             np.full(k, m), lambda agent, pos: pos, mapper, params,
                                                             reject_invalid=False)
    assert not kid_invalid.any()  # copies of valid genomes map as they did
    n_pairs = params.children // 2
    rng = np.random.default_rng(5)
    draws = 4 * n_pairs  # the first round's batch per agent
    x = (rng.random(k * draws) * m).astype(np.int64)
    y = (rng.random(k * draws) * (m - 1)).astype(np.int64)
    y += y >= x
    x, y = x.reshape(k, draws), y.reshape(k, draws)
    for a in range(k):
        for s in range(n_pairs):
            for j, src in ((0, x[a, s]), (1, y[a, s])):
                n = kid_len[a, 2 * s + j]
                assert _marks(kids[a, 2 * s + j], n) == {src} and n == lengths[a, src]
                assert kid_used[a, 2 * s + j] == used[a, src]
                assert np.array_equal(kids[a, 2 * s + j, :n], codons[a, src, :n])


def test_a_child_that_never_passes_the_checks_is_an_error():
    # reject_invalid and no mutation: an invalid child stays invalid through every round, and
    # the step says so instead of keeping it.
    from gebt.evolution.breed2019 import _mutation_rounds

    params = _params(mutation_p=0.0)
    flat, lengths = np.zeros((3, WIDTH), np.int64), np.full(3, 1)
    mapper = Mapper(G, max_depth=params.max_depth, cache_size=0)
    assert mapper.map_batch(flat, lengths).invalid.all()
    with pytest.raises(RuntimeError, match="children still fail the checks after 3 rounds"):
        _mutation_rounds(np.random.default_rng(1), flat, lengths, np.ones(3, bool), np.ones(3, np.int64), mapper,
                         params, reject_invalid=True, rounds=3)


def test_a_stored_genome_of_fitness_40_is_always_adopted():
    k, m = 200, 6
    codons, lengths, used = _population(k, m, seed=10, marked=False)
    rng = np.random.default_rng(3)
    count = rng.integers(1, 4, size=(k, m))
    fitness = rng.integers(0, 11, size=(k, m)).astype(float)
    star = rng.integers(0, m, size=k)
    fitness[np.arange(k), star] = 40.0
    res = _run(_params(codon_max=2000), codons, lengths, used, fitness, count)
    assert not res.from_child.any()
    assert np.array_equal(res.candidate, star) and (res.score == 40.0).all()
    assert np.nanmax(res.scores[:, :-1]) <= 25.0


def test_mutation_within_used_keeps_each_child_s_own_tail():
    # Crossover off: each pair's children are copies of its two parents, marked by entry in
    # every codon. Mutation p = 1 within the used codons redraws each child's used codons and
    # keeps its tail: the tail names the parent, and where it starts is that parent's used.
    k, m = 40, 6
    params = _params(crossover_p=0.0, mutation_p=1.0, mutation_within_used=True, codon_max=STEP * (m + 1) - 1)
    codons, lengths, used = _population(k, m, seed=14)
    count = np.ones((k, m), np.int64)
    fitness = np.arange(k * m, dtype=float).reshape(k, m) % 7
    res = _run(params, codons, lengths, used, fitness, count)
    changed = drawn = 0
    for a in range(k):
        for c in range(res.children.shape[1]):
            n = int(res.children_lengths[a, c])
            child = res.children[a, c, :n]
            j = int(child[n - 1] // STEP - 1)  # the last codon is a tail codon: unmutated
            u = int(used[a, j])
            assert n == lengths[a, j]
            assert np.array_equal(child[u:], codons[a, j, u:n]), (a, c)
            # Redrawn (a draw equals the old value once in codon_max + 1).
            assert (child[:u] != codons[a, j, :u]).mean() >= 0.5, (a, c)
            changed += int((child[:u] != codons[a, j, :u]).sum())
            drawn += u
    assert drawn > 1000 and changed / drawn > 0.98



def test_mutation_spans_the_whole_genome_of_an_invalid_child_only():
    # Each agent stores one valid genome A and one genome B that is invalid at the depth limit
    # (its mapping stops early, so used < length for both). Crossover off: every pair is (A, B)
    # or (B, A), so each pair has one child of each kind, told apart by length. Mutation p = 1
    # within the used codons redraws A's used codons and keeps A's tail, but redraws all of B
    # (2019: an invalid child's effective length is its whole genome): its tail changes too.
    depth = 8
    rng = np.random.default_rng(21)
    shallow = ops.uniform_tree(rng, G, 60, max_depth=depth, codon_max=STEP - 1, max_length=WIDTH)
    deep = ops.uniform_tree(rng, G, 60, max_depth=10, codon_max=STEP - 1, max_length=WIDTH)
    c = np.zeros((120, WIDTH), np.int64)
    c[:60, : shallow[0].shape[1]], c[60:, : deep[0].shape[1]] = shallow[0], deep[0]
    n = np.concatenate([shallow[1], deep[1]])
    maps = [map_genome(G, [int(x) for x in c[i, : n[i]]], max_depth=depth) for i in range(len(n))]
    good = [i for i, r in enumerate(maps) if not r.invalid and r.used_codons < n[i]]
    bad = [i for i, r in enumerate(maps) if r.invalid and 0 < r.used_codons < n[i] - 4]
    pairs = [(a, b) for a, b in zip(good, bad) if n[a] != n[b]]
    k = len(pairs)
    assert k >= 20
    codons = np.zeros((k, 2, WIDTH), np.int64)
    lengths, used = np.zeros((k, 2), np.int64), np.zeros((k, 2), np.int64)
    for a, (i, j) in enumerate(pairs):
        for e, g in enumerate((i, j)):
            codons[a, e, : n[g]] = c[g, : n[g]]
            lengths[a, e], used[a, e] = n[g], maps[g].used_codons
    params = _params(crossover_p=0.0, mutation_p=1.0, max_depth=depth, parent_fraction=1.0, codon_max=10**6)
    count, fitness = np.ones((k, 2), np.int64), np.zeros((k, 2))
    res = _run(params, codons, lengths, used, fitness, count)
    seen = [0, 0]
    for a in range(k):
        for ch in range(res.children.shape[1]):
            m = int(res.children_lengths[a, ch])
            e = int(np.flatnonzero(lengths[a] == m)[0])
            child, parent, u = res.children[a, ch, :m], codons[a, e, :m], int(used[a, e])
            if e == 0:  # valid A: the tail is A's own
                assert np.array_equal(child[u:], parent[u:]), (a, ch)
            else:  # invalid B: the tail is redrawn as well (a draw repeats once in 10**6)
                assert (child[u:] != parent[u:]).all(), (a, ch)
            seen[e] += 1
    assert min(seen) >= 10 * k



def test_a_top_fraction_of_one_genome_still_pairs_two_parents_in_either_order():
    # Two stored genomes, parent fraction 0.5: the top half is one genome, but 2019's
    # sample(parents, 2) needs two, so both are parents (at least 2), drawn in either order.
    # Crossover and mutation off: every pair is one copy of each, and the fitter one comes
    # first in about half of the pairs, not in all of them.
    k, m = 60, 2
    params = _params(crossover_p=0.0, mutation_p=0.0)
    codons, lengths, used = _population(k, m, seed=23)
    count, fitness = np.ones((k, m), np.int64), np.tile([2.0, 1.0], (k, 1))
    res = _run(params, codons, lengths, used, fitness, count)
    first_is_fitter = []
    for a in range(k):
        for c in range(0, res.children.shape[1], 2):
            pair = [_marks(res.children[a, c + j], int(res.children_lengths[a, c + j])) for j in (0, 1)]
            assert pair in ([{0}, {1}], [{1}, {0}]), (a, c)
            first_is_fitter.append(pair[0] == {0})
    assert 0.35 < np.mean(first_is_fitter) < 0.65



def test_an_empty_or_invalid_slot_may_hold_a_nan_fitness_but_a_stored_genome_may_not():
    k, m = 4, 3
    params = _params(crossover_p=0.0, mutation_p=0.0)
    codons, lengths, used = _population(k, m, seed=29)
    fitness = np.array([[3.0, 2.0, np.nan]] * k)
    for count, valid in ((np.array([[1, 1, 0]] * k), None),  # an empty slot
                         (np.ones((k, m), np.int64), np.array([[True, True, False]] * k))):  # an invalid one
        res = _run(params, codons, lengths, used, fitness, count, valid=valid)
        assert res.children.shape[0] == k
    with pytest.raises(ValueError, match="without a fitness"):
        _run(params, codons, lengths, used, fitness, np.ones((k, m), np.int64))



def test_without_a_length_limit_children_may_be_as_long_as_two_parents():
    # max_length 0: no limit (2019's MAX_GENOME_LENGTH None); a child of a crossover is at most
    # both parents together, so the children's rows are twice the stored width.
    k, m = 20, 4
    params = _params(max_length=0, crossover_p=1.0, mutation_p=0.0, crossover_within_used=False)
    codons, lengths, used = _population(k, m, seed=31)
    res = _run(params, codons, lengths, used, np.ones((k, m)), np.ones((k, m), np.int64))
    assert res.children.shape == (k, 24, 2 * WIDTH)
    n = res.children_lengths
    assert (n >= 1).all() and (n < lengths.max() * 2).all()
    for a in range(k):  # each child's codons past its length are padding
        assert not res.children[a][np.arange(2 * WIDTH)[None, :] >= n[a][:, None]].any()


def test_of_two_tied_elites_the_later_stored_one_is_adopted():
    # replacement.py inserts each of the ELITE_SIZE best at the front in turn, so they end up
    # reversed; the stable sort that follows keeps tied ones so, and agent.py takes the first.
    # Two entries of fitness 40 (above any child's 25): the later one in storage order wins.
    # The elite counts copies: where the first has two, both elites are copies of it.
    k, m = 60, 5
    codons, lengths, used = _population(k, m, seed=12, marked=False)
    rng = np.random.default_rng(5)
    fitness = rng.integers(0, 11, size=(k, m)).astype(float)
    first = rng.integers(0, m - 1, size=k)
    second = first + 1 + (rng.random(k) * (m - 1 - first)).astype(int)
    rows = np.arange(k)
    fitness[rows, first] = fitness[rows, second] = 40.0
    count = np.ones((k, m), np.int64)
    res = _run(_params(codon_max=2000, elite_size=2), codons, lengths, used, fitness, count)
    assert not res.from_child.any() and np.array_equal(res.candidate, second)
    count[rows, first] = 2
    res = _run(_params(codon_max=2000, elite_size=2), codons, lengths, used, fitness, count)
    assert not res.from_child.any() and np.array_equal(res.candidate, first)
    # Untied, the fitter elite wins wherever it is stored.
    count[:] = 1
    fitness[rows, first] = 39.0
    res = _run(_params(codon_max=2000, elite_size=2), codons, lengths, used, fitness, count)
    assert np.array_equal(res.candidate, second) and (res.score == 40.0).all()
    fitness[rows, first], fitness[rows, second] = 40.0, 39.0
    res = _run(_params(codon_max=2000, elite_size=2), codons, lengths, used, fitness, count)
    assert np.array_equal(res.candidate, first) and (res.score == 40.0).all()


def test_a_storage_as_large_as_the_elite_breeds():
    # Two stored copies and an elite of two: allowed (fewer would be an error).
    codons, lengths, used = _population(3, 2, seed=13, marked=False)
    count = np.ones((3, 2), np.int64)
    fitness = np.array([[1.0, 2.0], [3.0, 1.0], [0.0, 0.0]])
    res = _run(_params(codon_max=2000, elite_size=2), codons, lengths, used, fitness, count)
    assert res.candidate.shape == (3,)
    with pytest.raises(ValueError, match="smaller than the elite"):
        _run(_params(codon_max=2000, elite_size=3), codons, lengths, used, fitness, count)


@pytest.mark.parametrize("reject_invalid", [False, True])
def test_adopted_children_are_valid_and_within_the_limits(reject_invalid):
    k, m = 200, 6
    codons, lengths, used = _population(k, m, seed=12, marked=False)
    rng = np.random.default_rng(4)
    count = rng.integers(1, 4, size=(k, m))
    fitness = -100.0 - rng.random((k, m))  # below every child: a valid child is always adopted
    params = _params(codon_max=2000)
    res = breed_2019(np.random.default_rng(7), codons, lengths, used, fitness, count, np.ones((k, m), bool),
                     Mapper(G, cache_size=0), params, NAMES, reject_invalid=reject_invalid)
    assert res.from_child.all()
    again = map_batch(G, res.child_codons, res.child_lengths, max_depth=0)
    assert not again.invalid.any()
    assert again.depth.max() <= params.max_depth and res.child_lengths.max() <= params.max_length
    assert np.array_equal(again.used_codons, res.child_used)
    assert np.array_equal(again.behaviour_mask, res.child_mask)
    assert np.array_equal(res.mapped.used_codons, res.child_used) and not res.mapped.invalid.any()
    # Invalid children are kept (2019's check_ind lets them through) but never adopted;
    # reject_invalid breeds valid children only.
    assert np.isneginf(res.scores).any() != reject_invalid
    again = map_batch(G, res.children.reshape(k * 24, -1), res.children_lengths.reshape(-1))
    assert np.array_equal(again.invalid, np.isneginf(res.scores[:, :24]).reshape(-1))


def test_the_same_seed_repeats_the_step():
    k, m = 60, 6
    codons, lengths, used = _population(k, m, seed=13, marked=False)
    rng = np.random.default_rng(5)
    count, fitness = rng.integers(1, 4, size=(k, m)), rng.random((k, m)) * 20
    params = _params(codon_max=2000)
    a, b, c = (_run(params, codons, lengths, used, fitness, count, seed=s) for s in (21, 21, 22))
    for field in ("from_child", "candidate", "child_codons", "child_lengths", "child_used", "child_mask", "score",
                  "children", "children_lengths", "scores"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert np.array_equal(a.mapped.derivations, b.mapped.derivations)
    assert not np.array_equal(a.children, c.children)


def test_too_few_parents_or_no_acceptable_pair_is_an_error():
    k, m = 4, 3
    codons, lengths, used = _population(k, m, seed=14, marked=False)
    fitness = np.ones((k, m))
    with pytest.raises(ValueError, match="fewer than two stored genomes"):
        _run(_params(), codons, lengths, used, fitness, np.array([[1, 0, 0]] * k))
    # int(3 / 2) = 1 parent, where 2019's sample(parents, 2) raises: the best two breed instead.
    marked = _population(k, m, seed=14, marked=True)
    res = _run(_params(crossover_p=0.0, mutation_p=0.0), *marked, np.array([[3.0, 2.0, 1.0]] * k),
               np.array([[1, 1, 1]] * k))
    for a in range(k):
        for c in range(res.children.shape[1]):
            assert _marks(res.children[a, c], res.children_lengths[a, c]) in ({0}, {1})
    # Copies of parents longer than max_length are all rejected: the rounds run out.
    short = _params(crossover_p=0.0, max_length=int(lengths.min()) - 1)
    with pytest.raises(RuntimeError, match="rounds"):
        _run(short, codons, lengths, used, fitness, np.full((k, m), 2))


def test_behaviour_counts_count_a_behaviour_named_by_production_zero():
    """A grammar whose very first production is a leaf (production id 0): its leaves count too."""
    from gebt.ge.grammar import parse_grammar

    g = parse_grammar("<s> ::= Explore | Sequence(<s> <s>) | Selector(<s> <s>)\n")
    codons = np.array([[0, 0, 0, 0, 0], [1, 0, 0, 0, 0], [2, 0, 1, 0, 0]])
    mapped = map_batch(g, codons, np.array([1, 3, 5]))
    assert not mapped.invalid.any() and mapped.derivations[0, 0] == 0
    counts = behaviour_counts(mapped)
    want = np.zeros((3, len(BEHAVIOURS)), np.int64)
    want[:, BEHAVIOUR_ID["Explore"]] = [1, 2, 3]  # Explore; Sequence(Explore Explore); Selector(Explore Sequence(..))
    assert np.array_equal(counts, want)
