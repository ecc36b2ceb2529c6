"""The 2019 code's genetic step ("2019 adoption", COMPAT2019.md items 3, 4 and 8), for k agents
at once, as pure functions over arrays.

What it reproduces, from the authors' code (``swarm-v0.0.2``, paths relative to it, ``sf/`` is
``examples/single_foraging_evolution/``) and the PonyGE2 fork it imports (``ponyge/``):

- ``sf/agent.py`` ``exchange_chromosome`` (~189-201): selection, crossover, mutation, fitness,
  replacement on the agent's genome storage, then ``individuals.sort(reverse=True)`` and the
  first one is adopted. The storage is a multiset (``store_genome`` ~177-180 appends every
  cellmate's individual, the agent's own included, every step); here it comes compressed as
  unique entries with multiplicities.
- ``ponyge/fitness/swarm/bt_diversity.py``: the children's fitness, "diversity x 25"
  (:func:`diversity25`). Stored genomes keep their sender's live agent fitness, so the final sort
  mixes the two scales (COMPAT2019.md item 3).
- Parameters: ``parameters/swarm_sf.txt`` and ``ponyge/algorithm/parameters.py``
  (SELECTION_PROPORTION 0.5, ELITE_SIZE max(1, 1 %) = 1, GENERATION_SIZE = POPULATION_SIZE -
  ELITE_SIZE = 24 with the agent's POPULATION_SIZE 25, MAX_GENOME_LENGTH 50, MAX_TREE_DEPTH 10,
  WITHIN_USED); they arrive as a :class:`gebt.evolution.breed.BreedParams`.

Every draw comes from the numpy Generator passed in, so a seed repeats a step exactly; the draws
are not the 2019 code's (Python's ``random``), only their distributions are.
"""

import numpy as np

from gebt.evolution.breed import BreedResult, map_some
from gebt.ge import operators as ops
from gebt.ge.grammar import load_grammar
from gebt.kernels.bytecode import BEHAVIOUR_ID, BEHAVIOURS

# bt_diversity.py ~22-40: ``execution_behaviors``, sorted (``.sort()``, ~40). sf and nm use the
# default list (MULTICARRY and COMMUNICATION are false in swarm_sf.txt / swarm_nm.txt); ct reads
# parameters/swarm_mcarry.txt, where MULTICARRY is true.
_DEFAULT_2019 = ("MoveTowards", "Explore", "CompositeSingleCarry", "CompositeDrop", "MoveAway", "NeighbourObjects",
                 "IsDropable", "IsCarrying", "IsVisitedBefore")
_MULTICARRY_2019 = ("MoveTowards", "Explore", "CompositeDropPartial", "CompositeMultipleCarry", "IsVisitedBefore",
                    "MoveAway", "IsInPartialAttached", "NeighbourObjects")
NAMES_2019 = {"sf": sorted(_DEFAULT_2019), "nm": sorted(_DEFAULT_2019), "ct": sorted(_MULTICARRY_2019)}

# Bounds on the re-draw rounds. A crossover round draws several times the pairs needed, so a
# few rounds suffice unless the parents cannot make acceptable children at all. A mutation round
# re-mutates only the failing children; with ``reject_invalid`` a child that uses all its codons
# can need hundreds of attempts to map again, so that bound is larger.
_CROSSOVER_ROUNDS = 64  # pragma: no mutate
_MUTATION_ROUNDS = 2000  # pragma: no mutate


def names_2019(grammar_name, grammar=None):
    """The 2019 ``execution_behaviors`` list for a grammar, sorted as 2019 sorts it (Python's
    string order). Grammars the 2019 code did not have fall back to their own behaviour names."""
    if grammar_name in NAMES_2019:
        return list(NAMES_2019[grammar_name])
    return sorted(load_grammar(grammar if grammar is not None else grammar_name).behaviours)


def behaviour_counts(mapped):
    """Leaves of each behaviour name in every genome's tree: int [n, len(BEHAVIOURS)], zero rows
    for invalid genomes.

    bt_diversity.py ``evaluate`` (~84-107) counts every XML node that is not a Sequence or
    Selector (one per condition or action leaf) by its text before the first ``_``, i.e. its
    behaviour name. A leaf is one production naming a behaviour, so the counts are a histogram
    of each genome's production ids times the production -> behaviour table.
    """
    g = mapped.grammar
    n = len(mapped.derivations)
    n_prod = len(g.prod_behaviours)
    table = (g.prod_behaviours[:, None] >> np.arange(len(BEHAVIOURS))[None, :]) & 1  # [productions, behaviours]
    d = mapped.derivations.astype(np.int64)
    keep = (d >= 0) & ~np.asarray(mapped.invalid, bool)[:, None]
    rows = np.broadcast_to(np.arange(n)[:, None], d.shape)
    hist = np.bincount((rows * n_prod + d)[keep], minlength=n * n_prod).reshape(n, n_prod)
    return hist @ table


def diversity25(counts, names):
    """bt_diversity.py ``calcualte_diversity`` (~42-71), vectorised over the rows of ``counts``
    ([n, len(BEHAVIOURS)], from :func:`behaviour_counts`); ``names`` is its
    ``execution_behaviors`` (:func:`names_2019`). NaN where a row has no leaf (2019 would divide
    by zero; invalid genomes get PonyGE2's default fitness, NaN, there).

    With S leaves in all, B names and ``v`` the counts of the names (sorted ascending):
    1. every name present and no other, S % B == 0 and v[0] == int(S / B): 1;
    2. every name present and no other, v[0] <= int(S / B) (the rest of that case):
       1 - c * v[-2] / 100, c the names whose count exceeds v[0] (``other_match_value`` after
       subtracting v[0] and dropping zeros); v[-2] is the second largest count;
    3. otherwise: c / (ceil(S / B) * B), c the names present.
    The result is ``round(x * 25, 4)``.
    """
    counts = np.asarray(counts, np.int64)
    b = len(names)
    cols = np.array([BEHAVIOUR_ID.get(nm, -1) for nm in names], np.int64)
    padded = np.concatenate([counts, np.zeros((len(counts), 1), np.int64)], axis=1)  # names the kernel lacks: 0
    v = padded[:, cols]  # [n, B], the names' counts
    total = counts.sum(axis=1)
    # ``sorted_keys == execution_behaviors``: every name counted, and no leaf outside the list.
    exact = (v > 0).all(axis=1) & (v.sum(axis=1) == total)
    low = v.min(axis=1)
    mean_floor = total // b  # int(S / B) for S >= 0
    first = exact & (total % b == 0) & (low == mean_floor)
    second = exact & ~first & (low <= mean_floor)
    if b >= 2:
        second_largest = np.sort(v, axis=1)[:, -2]
    else:
        second_largest = np.zeros(len(v), np.int64)  # B = 1 always takes branch 1
    above = (v > low[:, None]).sum(axis=1)
    present = (v > 0).sum(axis=1)
    divisor = -(-total // b) * b  # math.ceil(S / B) * B
    with np.errstate(divide="ignore", invalid="ignore"):
        third = present / divisor  # true division: the float64 of 2019's (c * 1.0) / divisor
    # The same float operations as 2019, in the same order: (c * v[-2]) / 100.0, then 1.0 - that.
    raw = np.where(first, 1.0, np.where(second, 1.0 - (above * second_largest) / 100.0, third))
    raw = np.where(total > 0, raw * 25, np.nan)
    # Python's round() rounds the exact binary value to 4 decimals (numpy's np.round scales by
    # 1e4 first and can differ in the last place): apply it to the few distinct values.
    uniq, inv = np.unique(raw, return_inverse=True)
    return np.array([round(x, 4) for x in uniq.tolist()], np.float64)[inv.ravel()]


def _expanded_entry(cum, agent, pos):
    """Entry index (in storage-sorted order) at position ``pos`` of agent ``agent``'s expanded
    multiset, whose running counts are ``cum`` [k, M]: one searchsorted over all rows at once,
    each row offset past the previous one's total."""
    k, m = cum.shape
    step = int(cum[:, -1].max()) + 1
    flat = (cum + (np.arange(k, dtype=np.int64) * step)[:, None]).ravel()
    return np.searchsorted(flat, pos + agent * step, side="right") - agent * m


def _passes(mapped, lengths, params, reject_invalid):
    """PonyGE2's ``check_ind`` (``utilities/representation/check_methods.py``, called by
    ``operators/crossover.py`` ~68 and ``operators/mutation.py`` ~35): a child fails when its
    genome is longer than MAX_GENOME_LENGTH or its depth exceeds MAX_TREE_DEPTH. The fork's
    defaults (NO_CROSSOVER_INVALIDS / NO_MUTATION_INVALIDS false) let invalid children through,
    and an invalid individual's depth is NaN (``algorithm/mapper.py`` ~62-64), which never
    exceeds the limit: so invalid children are kept unless ``reject_invalid``."""
    ok = np.ones(len(lengths), bool)
    if params.max_length:
        ok &= np.asarray(lengths) <= params.max_length
    invalid = np.asarray(mapped.invalid, bool)
    if params.max_depth:
        ok &= invalid | (np.asarray(mapped.depth) <= params.max_depth)
    if reject_invalid:
        ok &= ~invalid
    return ok


def breed_2019(rng, codons, lengths, used, fitness, count, valid, mapper, params, names, reject_invalid=False):
    """The 2019 genetic step of k agents; storage entries are [k, M] (codons [k, M, L]).

    ``count[i, j]``: copies of entry j in agent i's storage (its own genome is one of the
    entries); ``fitness[i, j]``: the entry's fitness as 2019 sorts it; ``valid[i, j]``: filled
    slots. ``names``: :func:`names_2019` of the grammar. ``reject_invalid`` also rejects
    invalid children in crossover and mutation (2019 keeps them, see :func:`_passes`).
    Returns a :class:`gebt.evolution.breed.BreedResult`: ``candidate`` is the entry adopted when it is not
    a child; ``scores`` holds the children's diversity x 25 (-inf: invalid) then the elite's
    fitness.
    """
    k = len(codons)
    rows = np.arange(k)
    count = np.where(valid, np.asarray(count, np.int64), 0)
    fitness = np.asarray(fitness, np.float64)
    if np.isnan(fitness[count > 0]).any():
        raise ValueError("a stored genome without a fitness (NaN)")
    # selection.py truncation ~58-65: ``population.sort(reverse=True)`` is stable, so entries
    # of equal fitness keep their storage order, and an entry's copies stay together.
    order = np.argsort(np.where(count > 0, -fitness, np.inf), axis=1, kind="stable")
    cum = np.cumsum(np.take_along_axis(count, order, axis=1), axis=1)
    total = cum[:, -1]
    # ~62: cutoff = int(len(population) * SELECTION_PROPORTION), copies counted.
    # Where that leaves fewer than two parents (a storage of 2 or 3), 2019's sample(parents, 2)
    # raises and the simulation dies; here the best two are the parents instead.
    n_par = np.maximum((total * params.parent_fraction).astype(np.int64), 2)
    if np.any(total < 2):
        raise ValueError("an agent breeding with fewer than two stored genomes")
    if np.any(total < params.elite_size):
        raise ValueError("an agent's storage is smaller than the elite")

    def entry_at(agent, pos):
        return order[agent, _expanded_entry(cum, agent, pos)]

    kids, kid_len, kid_invalid, kid_used = _crossover_rounds(rng, codons, lengths, used, n_par, entry_at, mapper,
                                                             params, reject_invalid)
    n_kids = kids.shape[1]
    flat, flat_len = kids.reshape(k * n_kids, -1), kid_len.ravel()
    flat, mapped = _mutation_rounds(rng, flat, flat_len, kid_invalid.ravel(), kid_used.ravel(), mapper,
                                    params, reject_invalid)

    # evaluation.py ~38-41: invalid individuals get NaN, which sorts below every number; -inf
    # here gives the same order without NaN's unordered comparisons.
    kid_score = np.where(mapped.invalid, -np.inf, diversity25(behaviour_counts(mapped), names)).reshape(k, n_kids)
    n_elite = params.elite_size
    elite = entry_at(np.repeat(rows, n_elite), np.tile(np.arange(n_elite), k)).reshape(k, n_elite)
    elite_fit = fitness[rows[:, None], elite]
    # replacement.py generational ~36-47: children sorted descending (stable); each of the best
    # ELITE_SIZE stored genomes inserted at the front in turn (so in reverse); the first
    # POPULATION_SIZE = GENERATION_SIZE + ELITE_SIZE kept. agent.py ~197-199 then sorts again
    # (stable) and takes the first: the first maximum of that list.
    kid_order = np.argsort(-kid_score, axis=1, kind="stable")
    pool = np.concatenate([elite_fit[:, ::-1], np.take_along_axis(kid_score, kid_order, axis=1)], axis=1)
    pool = pool[:, : params.children + n_elite]
    best = np.argmax(pool, axis=1)
    from_child = best >= n_elite
    kid = kid_order[rows, np.maximum(best - n_elite, 0)]  # an elite winner's child row is not read
    chosen = rows * n_kids + kid
    return BreedResult(
        from_child=from_child,
        candidate=np.where(from_child, -1, elite[rows, np.clip(n_elite - 1 - best, 0, n_elite - 1)]),
        child_codons=flat[chosen],
        child_lengths=flat_len[chosen],
        child_used=mapped.used_codons[chosen],
        child_mask=mapped.behaviour_mask[chosen],
        mapped=mapped.take(chosen),
        score=pool[rows, best],
        children=flat.reshape(k, n_kids, -1),
        children_lengths=flat_len.reshape(k, n_kids),
        scores=np.concatenate([kid_score, elite_fit], axis=1),
    )


def _crossover_rounds(rng, codons, lengths, used, n_par, entry_at, mapper, params, reject_invalid,
                      rounds=_CROSSOVER_ROUNDS):
    """crossover.py ``crossover`` (~24-40): until GENERATION_SIZE children exist, draw two
    parents with ``sample(parents, 2)`` (two distinct *positions* of the parent list, so two
    copies of one genome can pair), make two children by ``variable_onepoint`` (~78-112) and
    keep both unless either fails ``check_ind`` (~67-76). Pairs are added whole, so the count is
    GENERATION_SIZE rounded up to even.

    Per round, every agent still short of pairs draws a batch several times its need; all are
    mapped in one call and each agent keeps its accepted pairs in draw order (draws are
    independent, so this is the 2019 loop's distribution). Returns the children [k, C, W],
    their lengths, and their mapping's ``invalid`` and ``used_codons`` (for the mutation).
    """
    k = len(n_par)
    n_pairs = -(-params.children // 2)
    width = params.max_length or 2 * codons.shape[2]  # accepted children fit; longer ones are rejected
    kids = np.zeros((k, 2 * n_pairs, width), np.int64)
    kid_len = np.zeros((k, 2 * n_pairs), np.int64)
    kid_invalid = np.zeros((k, 2 * n_pairs), bool)
    kid_used = np.zeros((k, 2 * n_pairs), np.int64)
    have = np.zeros(k, np.int64)
    for _ in range(rounds):
        act = np.flatnonzero(have < n_pairs)
        if not act.size:
            return kids, kid_len, kid_invalid, kid_used
        draws = 4 * int((n_pairs - have[act]).max())  # several times the largest need
        agent = np.repeat(act, draws)
        npar = n_par[agent]
        x = (rng.random(agent.size) * npar).astype(np.int64)
        y = (rng.random(agent.size) * (npar - 1)).astype(np.int64)
        y += y >= x  # uniform over the positions other than x
        ea, eb = entry_at(agent, x), entry_at(agent, y)
        # Cut points in [1, used] (WITHIN_USED, crossover.py get_max_genome_index ~400-433)
        # or [1, len]; with probability CROSSOVER_PROBABILITY, else copies.
        c0, n0, c1, n1 = ops.crossover(rng, codons[agent, ea], lengths[agent, ea], used[agent, ea],
                                       codons[agent, eb], lengths[agent, eb], used[agent, eb], params.crossover_p,
                                       within_used=params.crossover_within_used, max_width=width)
        cand = np.zeros((2 * agent.size, width), np.int64)
        cand[0::2, : c0.shape[1]], cand[1::2, : c1.shape[1]] = c0, c1
        cand_len = np.stack([n0, n1], axis=1).ravel()
        fits = cand_len <= params.max_length if params.max_length else np.ones(cand_len.size, bool)
        mapped = map_some(mapper, cand, cand_len, fits)  # too long: rejected unmapped
        ok = _passes(mapped, cand_len, params, reject_invalid)
        pair_ok = (ok[0::2] & ok[1::2]).reshape(act.size, draws)
        slot = have[act, None] + np.cumsum(pair_ok, axis=1) - 1
        take = pair_ok & (slot < n_pairs)
        a_i, d_i = np.nonzero(take)
        dest, s = act[a_i], slot[a_i, d_i]
        src = (a_i * draws + d_i) * 2
        for j in (0, 1):  # the pair's first and second child
            kids[dest, 2 * s + j] = cand[src + j]
            kid_len[dest, 2 * s + j] = cand_len[src + j]
            kid_invalid[dest, 2 * s + j] = mapped.invalid[src + j]
            kid_used[dest, 2 * s + j] = mapped.used_codons[src + j]
        have[act] += take.sum(axis=1)
    raise RuntimeError(f"2019 crossover: some agents found too few acceptable pairs in {rounds} rounds "
                       f"(parents too long or too deep for max_length={params.max_length}, "
                       f"max_depth={params.max_depth}?)")


def _mutation_rounds(rng, flat, lengths, invalid, used, mapper, params, reject_invalid, rounds=_MUTATION_ROUNDS):
    """mutation.py ``mutation`` (~9-52) with ``int_flip_per_codon`` (~55-95): each codon of the
    effective length (~190-213: the used codons with WITHIN_USED, the whole genome for an
    invalid child) becomes ``randint(0, CODON_SIZE)`` with probability MUTATION_PROBABILITY;
    a child failing ``check_ind`` is mutated again. The operator writes into the child's genome
    list in place, so each retry mutates the previous attempt further (over the same span, which
    comes from the crossover child). Returns the mutated children and their mapping."""
    if params.mutation_within_used:
        span = np.where(invalid, lengths, np.minimum(used, lengths))
    else:
        span = lengths
    out = ops.mutate(rng, flat, lengths, params.mutation_p, params.codon_max, used=span)
    mapped = mapper.map_batch(out, lengths)
    bad = ~_passes(mapped, lengths, params, reject_invalid)
    for _ in range(rounds):
        if not bad.any():
            return out, mapped
        idx = np.flatnonzero(bad)
        out[idx] = ops.mutate(rng, out[idx], lengths[idx], params.mutation_p, params.codon_max, used=span[idx])
        part = mapper.map_batch(out[idx], lengths[idx])
        mapped.put(idx, part)
        bad[idx] = ~_passes(part, lengths[idx], params, reject_invalid)
    if bad.any():
        raise RuntimeError(f"2019 mutation: {int(bad.sum())} children still fail the checks after {rounds} rounds")
    return out, mapped
