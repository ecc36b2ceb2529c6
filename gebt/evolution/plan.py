"""The host's part of one GEESE genetic step as a pure plan over arrays (no Taichi, no world).

:class:`gebt.evolution.geese.Evolution` runs a genetic step in three parts:

    gather   device -> arrays: the breeding agents' candidates (:class:`Gathered`)
    plan     arrays -> arrays: :func:`plan_genetic_step`, here: a stalled agent's random extra
             candidates (geese2019 trigger), then breeding (:func:`gebt.evolution.breed.breed`
             or :func:`gebt.evolution.breed2019.breed_2019`), then which genome each agent
             adopts (:class:`Plan`)
    commit   arrays -> device: the new genomes into the pool, their programs uploaded, adopted

The plan is a function of numpy arrays, a numpy Generator (the evolution's one Generator,
consumed in this order) and the mappers (plain numpy, cached); it imports nothing of Taichi
or ``gebt.kernels`` beyond the bytecode names.
"""

import dataclasses

import numpy as np

from gebt.evolution.breed import BreedParams, adopt_fittest, breed
from gebt.evolution.breed2019 import behaviour_counts, breed_2019, diversity25
from gebt.ge.mapper import BatchResult
from gebt.ge.operators import uniform_tree

KIND_STALLED = 2  # a listed agent's kind: it stalled (geese2019 trigger) and gets random candidates


@dataclasses.dataclass(frozen=True)
class PlanSettings:
    """What a genetic step's plan depends on besides its arrays and Generator.

    ``mapper``: the cached :class:`gebt.ge.mapper.Mapper` (random genomes), ``child_mapper``:
    the one for children (anything with ``map_batch``); ``params``: :class:`BreedParams`;
    ``max_depth``, ``codon_max``, ``random_max_length``: random genomes' limits;
    ``stall_genomes``: random candidates per stalled agent (where the rule has stalls,
    ``stalls``: geese2019 and betr);
    ``adoption_2019``: the 2019 genetic step, with ``names_2019`` its behaviour names;
    ``fittest``: social learning instead of breeding (:func:`gebt.evolution.breed.adopt_fittest`);
    ``keep_fittest``: an agent whose own genome (the repository's last column) is fitter than
    every other candidate keeps it, whatever the breeding chose."""

    grammar: object
    mapper: object
    child_mapper: object
    params: BreedParams
    max_depth: int
    codon_max: int
    random_max_length: int
    stall_genomes: int = 0
    stalls: bool = False
    adoption_2019: bool = False
    names_2019: object = None
    fittest: bool = False
    keep_fittest: bool = False


@dataclasses.dataclass(frozen=True)
class Gathered:
    """The breeding agents' candidates, read back from the device and the genome pool.

    ``ids``: the agents, sorted, int [n]; ``kind``: why each is listed, int [n]
    (:data:`KIND_STALLED`: it stalled); per agent and candidate column [n, M]: ``cand_id``
    (pool id), ``fitness`` (float64), ``count`` (multiplicity), ``valid`` (filled), and the
    candidates' genomes from the pool: ``codons`` [n, M, W], ``lengths``, ``used``, ``mask``."""

    ids: np.ndarray
    kind: np.ndarray
    cand_id: np.ndarray
    fitness: np.ndarray
    count: np.ndarray
    valid: np.ndarray
    codons: np.ndarray
    lengths: np.ndarray
    used: np.ndarray
    mask: np.ndarray


@dataclasses.dataclass(frozen=True)
class Plan:
    """What each breeding agent adopts (rows as in :class:`Gathered`).

    ``adopted``: the pool id of the stored genome a row keeps or takes, -1 where it adopts a
    new genome, int64 [n]; ``new_rows``: the rows adopting new genomes (children first, then
    stalled agents' random genomes), with their genomes ``new_codons`` [k, W],
    ``new_lengths`` [k] and mappings ``new_mapped`` (a :class:`BatchResult`, row for row), to
    be stored in this order; ``old_rows``: the rows adopting stored genomes."""

    adopted: np.ndarray
    new_rows: np.ndarray
    new_codons: np.ndarray
    new_lengths: np.ndarray
    new_mapped: BatchResult
    old_rows: np.ndarray


def random_genomes(rng, settings, n):
    """``n`` random genomes (PonyGE2's uniform_tree): ``(codons, lengths, used)``."""
    return uniform_tree(rng, settings.grammar, n, max_depth=settings.max_depth, codon_max=settings.codon_max,
                        max_length=settings.random_max_length)


def add_random_candidates(rng, settings, rows, codons, lengths, used, mask, fitness, count, valid):
    """A stalled agent's ``stall_genomes`` random genomes as extra candidates (2019: scored by
    their diversity x 25 under adoption_2019, sf/agent.py step; else fitness 0). ``rows``: the
    stalled rows. Returns the widened ``(codons, lengths, used, mask, fitness, count, valid)``."""
    s = settings.stall_genomes
    n, m, w = codons.shape
    rc, rl, ru = random_genomes(rng, settings, rows.size * s)
    rmapped = settings.mapper.map_batch(rc, rl)
    if settings.adoption_2019:
        rfit = diversity25(behaviour_counts(rmapped), settings.names_2019)
    else:
        rfit = np.zeros(rows.size * s)
    w2 = max(w, rc.shape[1])
    out = np.zeros((n, m + s, w2), np.int64)
    out[:, :m, :w] = codons
    out[rows, m:, : rc.shape[1]] = rc.reshape(rows.size, s, -1)

    def widen(a, fill, new):
        b = np.full((n, m + s), fill, a.dtype)
        b[:, :m] = a
        b[rows, m:] = new.reshape(rows.size, s)
        return b

    return (out, widen(lengths, 0, rl), widen(used, 0, ru), widen(mask, 0, rmapped.behaviour_mask),
            widen(fitness, 0.0, rfit), widen(count, 0, np.ones(rows.size * s, count.dtype)),
            widen(valid, False, np.ones(rows.size * s, bool)))


def keep_own_if_fittest(res, fitness, valid, own):
    """``ge.keep_fittest``: where column ``own`` (the agent's own genome) is valid and strictly
    fitter than every other valid candidate (received genomes, stall genomes), ``res`` (a
    :class:`BreedResult`) adopts it instead of what the breeding chose. A tie keeps the choice:
    an agent that gained nothing (a stalled one, fitness 0) breeds as before."""
    others = np.where(valid, fitness, -np.inf)
    others[:, own] = -np.inf
    keep = valid[:, own] & (fitness[:, own] > others.max(axis=1))
    res.from_child = res.from_child & ~keep
    res.candidate = np.where(keep, own, res.candidate)
    return keep


def plan_genetic_step(gathered, rng, settings):
    """The genetic step of the agents in ``gathered`` (a :class:`Gathered`), drawing from
    ``rng`` (a numpy Generator): which genome each adopts, as a :class:`Plan`. Pure: arrays
    in, arrays out (the mappers' caches aside); nothing is stored or uploaded."""
    g = gathered
    codons, lengths, used, mask = g.codons, g.lengths, g.used, g.mask
    fitness, count, valid = g.fitness, g.count, g.valid
    stalled = np.flatnonzero(g.kind == KIND_STALLED)
    if settings.stalls and stalled.size:
        codons, lengths, used, mask, fitness, count, valid = add_random_candidates(
            rng, settings, stalled, codons, lengths, used, mask, fitness, count, valid)
    if settings.fittest:
        res = adopt_fittest(rng, codons, lengths, used, fitness, valid, settings.child_mapper, settings.params)
    elif settings.adoption_2019:
        res = breed_2019(rng, codons, lengths, used, fitness, count, valid, settings.child_mapper, settings.params,
                         settings.names_2019)
    else:
        res = breed(rng, codons, lengths, used, fitness, valid, mask, settings.child_mapper, settings.params)
    if settings.keep_fittest:
        keep_own_if_fittest(res, fitness, valid, own=g.cand_id.shape[1] - 1)
    n = len(g.ids)
    rows = np.arange(n)
    stored = g.cand_id.shape[1]  # candidate columns from the pool; those beyond are stall genomes
    pick = np.clip(res.candidate, 0, codons.shape[1] - 1)
    adopted = np.where(res.from_child, -1, g.cand_id[rows, np.minimum(pick, stored - 1)]).astype(np.int64)
    # New genomes: the children adopted, and a stalled agent's random genome if it won.
    fresh = res.from_child | (res.candidate >= stored)
    adopted[fresh] = -1
    child_rows = np.flatnonzero(res.from_child)
    rand_rows = np.flatnonzero(fresh & ~res.from_child)
    new_rows = np.concatenate([child_rows, rand_rows])
    w = codons.shape[2]
    new_codons = np.concatenate([_pad(res.child_codons[child_rows], w), codons[rand_rows, pick[rand_rows]]])
    new_lengths = np.concatenate([res.child_lengths[child_rows], lengths[rand_rows, pick[rand_rows]]])
    new_mapped = res.mapped.take(child_rows)  # breed mapped the children already
    if rand_rows.size:
        new_mapped = BatchResult.concat([new_mapped, settings.mapper.map_batch(new_codons[child_rows.size:],
                                                                                new_lengths[child_rows.size:])])
    return Plan(adopted=adopted, new_rows=new_rows, new_codons=new_codons, new_lengths=new_lengths,
                new_mapped=new_mapped, old_rows=np.flatnonzero(~fresh))


def _pad(a, width):
    if a.shape[1] >= width:
        return a[:, :width]
    return np.pad(a, ((0, 0), (0, width - a.shape[1])))
