"""One GEESE genetic step for many agents at once (docs/MODEL.md §5), as a pure function.

Each agent's candidates are its repository (genomes received, with their senders' fitness)
plus its own current genome. Per agent: keep the best ``parent_fraction`` as parents
(truncation), breed ``children`` by variable one-point crossover and integer-flip mutation,
add the best parent (the elite), and pick the one genome with the highest *selection score*
(diversity fitness by default; ties by a seeded draw). Children that are invalid or break the
length or depth limit can never be picked, so an agent never adopts an invalid genome.
"""

import dataclasses

import numpy as np

from gebt.ge import loops
from gebt.ge import operators as ops
from gebt.ge.mapper import BatchResult, popcount
from gebt.kernels.bytecode import BEHAVIOUR_ID

SELECTIONS = ("diversity", "random", "simplified")
# The simplified genome-selection fitness of the paper's Figure 1 counts these three.
_SIMPLIFIED_BITS = [BEHAVIOUR_ID[n] for n in ("Explore", "CompositeSingleCarry", "CompositeDrop")]


@dataclasses.dataclass(frozen=True)
class BreedParams:
    """The genetic step's parameters; no defaults of their own: :meth:`from_config` builds
    them from the config's ``ge`` section, the one place that knows the defaults."""

    children: int
    crossover_p: float
    mutation_p: float
    codon_max: int
    max_length: int
    max_depth: int
    parent_fraction: float
    elite_size: int
    selection: str
    mutation_within_used: bool
    crossover_within_used: bool

    @classmethod
    def from_config(cls, cfg, **changes):
        """The parameters of ``cfg.ge`` (a :class:`gebt.config.Config`), with ``changes``."""
        ge = cfg.ge
        params = cls(children=ge.children, crossover_p=ge.crossover_p, mutation_p=ge.mutation_p,
                     codon_max=ge.codon_max, max_length=ge.max_genome_length, max_depth=ge.max_depth,
                     parent_fraction=ge.parent_fraction, elite_size=ge.elite_size, selection=ge.genome_selection,
                     mutation_within_used=ge.mutation_within_used, crossover_within_used=ge.crossover_within_used)
        return dataclasses.replace(params, **changes)


@dataclasses.dataclass
class BreedResult:
    """Per agent: ``from_child`` tells whether the adopted genome is a new child (its codons,
    length, used codons and behaviour mask are in the ``child_*`` rows, and ``mapped`` holds
    its mapping with its derivation, row for row; rows of other agents there are empty) or an
    existing candidate (its column in ``candidate``; -1 where a child is adopted)."""

    from_child: np.ndarray
    candidate: np.ndarray
    child_codons: np.ndarray
    child_lengths: np.ndarray
    child_used: np.ndarray
    child_mask: np.ndarray
    mapped: BatchResult
    score: np.ndarray
    # Every candidate of the choice, per agent: the children ([k, children, width] codons and
    # their lengths), then the elite; ``scores`` holds their selection scores (-inf: not
    # eligible), so ``score`` is the row maximum.
    children: np.ndarray | None = None
    children_lengths: np.ndarray | None = None
    scores: np.ndarray | None = None


def selection_score(rng, mask, n_behaviours, selection):
    """Genome-selection fitness of genomes with the given behaviour masks (any shape)."""
    mask = np.asarray(mask, np.int64)
    if selection == "diversity":
        return popcount(mask) / n_behaviours
    if selection == "random":
        return rng.random(mask.shape)
    if selection == "simplified":
        have = sum(((mask >> b) & 1) for b in _SIMPLIFIED_BITS)
        return np.round(have / 3.0, 2)  # 100 %, 66 %, 33 %, 0 %
    raise ValueError(f"unknown genome selection {selection!r}; expected one of {SELECTIONS}")


def breed(rng, codons, lengths, used, fitness, valid, mask, mapper, params):
    """The genetic step of k agents; candidates are [k, M] (codons [k, M, L]).

    ``valid[i, j]`` marks filled candidate slots (all stored genomes are valid ones).
    """
    k, m, width = codons.shape
    rows = np.arange(k)
    if not mapper.grammar.behaviours:
        raise ValueError(f"grammar {mapper.grammar.name} derives no behaviours: nothing to breed")
    order, n_par = ops.truncation(rng, fitness, valid, params.parent_fraction)
    if np.any(n_par == 0):
        raise ValueError("an agent breeding with no valid candidate (its own genome is always one)")
    pairs = -(-params.children // 2)
    ia = (rng.random((k, pairs)) * n_par[:, None]).astype(np.int64)
    # The second parent differs from the first whenever there are two parents to choose from
    # (a shift of 1..n-1; with one parent the shift is 1 and the modulus gives it back).
    shift = 1 + (rng.random((k, pairs)) * (n_par - 1)[:, None]).astype(np.int64)
    ib = (ia + shift) % n_par[:, None]
    pa = order[rows[:, None], ia].ravel()
    pb = order[rows[:, None], ib].ravel()
    prow = np.repeat(rows, pairs)
    la, lb = lengths[prow, pa], lengths[prow, pb]
    cut_a, cut_b = ops.crossover_points(rng, la, used[prow, pa], lb, used[prow, pb], params.crossover_p,
                                        within_used=params.crossover_within_used)
    n0, n1 = cut_a + (lb - cut_b), cut_b + (la - cut_a)
    # Children pair by pair (a[:pa] + b[pb:], then b[:pb] + a[pa:]), the last of an odd
    # count dropped; codons beyond max_length are cut, their lengths stay true.
    w = max(1, int(max(n0.max(), n1.max())) if n0.size else 1)
    w = min(w, params.max_length) if params.max_length else w
    # int32 children halve the memory a step writes (codons never exceed codon_max).
    flat = np.zeros((k * params.children, w), np.int32 if params.codon_max < 2**31 else np.int64)
    loops.run("splice_pairs", flat.size // 8, np.ascontiguousarray(codons, np.int64),
              np.ascontiguousarray(lengths, np.int64), prow, pa, pb, cut_a, cut_b, pairs, params.children, flat)
    kid_len = np.stack([n0.reshape(k, pairs), n1.reshape(k, pairs)], axis=2).reshape(k, 2 * pairs)
    flat_len = kid_len[:, : params.children].ravel()
    # Children over the length limit are rejected before any mapping (their tails were cut).
    fits = flat_len <= params.max_length
    # Mutation within the used codons reads them: map the children before it, and after it
    # only those it flipped a codon of (the others are the same genomes).
    before = map_some(mapper, flat, flat_len, fits, derivations=False) if params.mutation_within_used else None
    row, col, value = ops.mutation_flips(rng, np.minimum(flat_len, w), params.mutation_p, params.codon_max,
                                         used=None if before is None else before.used_codons)
    flat[row, col] = value
    if before is None:
        mapped = map_some(mapper, flat, flat_len, fits, derivations=False)
    else:
        mapped = before
        again = np.zeros(len(flat), bool)
        again[row] = True
        again &= fits
        mapped.put(np.flatnonzero(again), mapper.map_batch(flat[again], flat_len[again], derivations=False))
    ok = fits & ops.within_limits(mapped.invalid, flat_len, mapped.depth, params.max_length, params.max_depth)
    n_b = len(mapper.grammar.behaviours)
    kid_score = np.where(ok, selection_score(rng, mapped.behaviour_mask, n_b, params.selection), -np.inf)
    kid_score = kid_score.reshape(k, params.children)
    elite = order[:, : params.elite_size]
    elite_ok = np.arange(params.elite_size)[None, :] < n_par[:, None]
    elite_score = np.where(elite_ok, selection_score(rng, mask[rows[:, None], elite], n_b, params.selection), -np.inf)
    scores = np.concatenate([kid_score, elite_score], axis=1)
    best = ops.rank(rng, scores)[:, 0]
    from_child = best < params.children
    # The child rows of an elite winner are not read: any child will do there.
    chosen = rows * params.children + np.minimum(best, params.children - 1)
    candidate = np.full(k, -1, np.int64)
    won = np.flatnonzero(~from_child)
    candidate[won] = elite[won, best[won] - params.children]
    # Derivations (the trees to compile) only of the children adopted.
    adopted = map_some(mapper, flat[chosen], flat_len[chosen], from_child)
    return BreedResult(
        from_child=from_child,
        candidate=candidate,
        child_codons=flat[chosen],
        child_lengths=flat_len[chosen],
        child_used=mapped.used_codons[chosen],
        child_mask=mapped.behaviour_mask[chosen],
        mapped=adopted,
        score=scores[rows, best],
        children=flat.reshape(k, params.children, w),
        children_lengths=flat_len.reshape(k, params.children),
        scores=scores,
    )


def adopt_fittest(rng, codons, lengths, used, fitness, valid, mapper, params):
    """Social learning instead of breeding (``ge.adoption: fittest``), as embodied evolution
    does it (mEDEA, odNEAT; Bredeche, Haasdijk and Prieto 2018): each agent takes the
    candidate of highest fitness (its own genome is one; ties by a seeded draw), mutated by
    integer flips (``mutation_p``, within its used codons when ``mutation_within_used``). A
    mutant that is invalid or breaks a limit is dropped and the candidate itself adopted.

    Same shapes as :func:`breed` ([k, M] candidates), same result type: the mutant is the
    one "child" of each agent.
    """
    k = codons.shape[0]
    rows = np.arange(k)
    best = ops.rank(rng, fitness, valid)[:, 0]
    if not np.asarray(valid, bool)[rows, best].all():
        raise ValueError("an agent adopting with no valid candidate (its own genome is always one)")
    n = lengths[rows, best]
    mutant = ops.mutate(rng, codons[rows, best], n, params.mutation_p, params.codon_max,
                        used=used[rows, best] if params.mutation_within_used else None)
    mapped = mapper.map_batch(mutant, n)
    ok = ops.within_limits(mapped.invalid, n, mapped.depth, params.max_length, params.max_depth)
    return BreedResult(
        from_child=ok,
        candidate=np.where(ok, -1, best).astype(np.int64),
        child_codons=mutant,
        child_lengths=n,
        child_used=mapped.used_codons,
        child_mask=mapped.behaviour_mask,
        mapped=mapped,
        score=np.asarray(fitness, np.float64)[rows, best],
    )


def map_some(mapper, codons, lengths, which, derivations=True):
    """Map the rows in ``which``; the others come back invalid."""
    if np.all(which):
        return mapper.map_batch(codons, lengths, derivations=derivations)
    idx = np.flatnonzero(which)
    part = mapper.map_batch(codons[idx], lengths[idx], derivations=derivations)
    out = BatchResult.empty(part.grammar, len(lengths), part.derivations.shape[1])
    out.put(idx, part)
    return out
