"""A genetic step's plan (gebt.evolution.plan) on plain arrays, with no Taichi anywhere.

The plan is what the host decides between gathering the breeding agents' candidates from the
device and committing the adopted genomes to it. Here it runs on arrays made up in the test:
random genomes, random repositories. ``test_plan_runs_without_taichi`` runs it in a fresh
interpreter and checks that neither taichi nor a Taichi module of gebt.kernels was imported
(this file imports neither; the pytest session may have, for other tests). That the plan,
run by an Evolution, gives the results it always gave is tests/test_golden.py's job.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from gebt.config import config_from_dict
from gebt.evolution.breed import BreedParams
from gebt.evolution.breed2019 import names_2019
from gebt.evolution.plan import KIND_STALLED, Gathered, PlanSettings, plan_genetic_step, random_genomes
from gebt.ge.grammar import load_grammar
from gebt.ge.mapper import Mapper

PURE_KERNELS = {"gebt.kernels", "gebt.kernels.bytecode"}


def make_step(seed=1, n=12, pool_size=40, stalled=(), stalls=False, adoption_2019=False):
    """Settings and a Gathered of ``n`` agents, each with a repository of ``trigger`` received
    genomes (some slots empty) plus its own genome, drawn from ``pool_size`` random genomes."""
    cfg = config_from_dict({"task": "foraging"})
    ge = cfg.ge
    grammar = load_grammar(ge.grammar)
    mapper = Mapper(grammar, ge.max_depth, ge.max_wraps)
    settings = PlanSettings(grammar=grammar, mapper=mapper, child_mapper=Mapper(grammar, ge.max_depth, ge.max_wraps,
                                                                               cache_size=0),
                            params=BreedParams.from_config(cfg), max_depth=ge.max_depth, codon_max=ge.codon_max,
                            random_max_length=ge.max_genome_length, stall_genomes=ge.stall_genomes,
                            stalls=stalls, adoption_2019=adoption_2019,
                            names_2019=names_2019(ge.grammar, grammar) if adoption_2019 else None)
    r = np.random.default_rng(seed)
    codons, lengths, _ = random_genomes(r, settings, pool_size)
    mapped = mapper.map_batch(codons, lengths)
    assert not mapped.invalid.any()
    store = np.zeros((pool_size, ge.max_genome_length), np.int64)
    store[:, : codons.shape[1]] = codons
    M = ge.trigger + 1
    cand_id = r.integers(0, pool_size, (n, M)).astype(np.int32)
    valid = r.random((n, M)) < 0.7
    valid[:, -1] = True  # the own genome
    kind = np.zeros(n, np.int32)
    kind[list(stalled)] = KIND_STALLED
    ids = np.sort(r.choice(10 * n, n, replace=False)).astype(np.int32)
    g = Gathered(ids=ids, kind=kind, cand_id=cand_id, fitness=r.random((n, M)), count=valid.astype(np.int32),
                 valid=valid, codons=store[cand_id], lengths=lengths[cand_id].astype(np.int64),
                 used=mapped.used_codons[cand_id].astype(np.int64),
                 mask=mapped.behaviour_mask[cand_id].astype(np.int64))
    return settings, g


def digest(plan):
    return [plan.adopted.tolist(), plan.new_rows.tolist(), plan.new_codons.tolist(), plan.new_lengths.tolist(),
            plan.old_rows.tolist()]


@pytest.mark.parametrize("variant", [{}, {"stalls": True, "stalled": (0, 5)},
                                     {"stalls": True, "adoption_2019": True, "stalled": (3,)}])
def test_plan_on_arrays(variant):
    settings, g = make_step(**variant)
    plan = plan_genetic_step(g, np.random.default_rng(9), settings)
    n = len(g.ids)
    # Every row adopts exactly one genome: a new one (stored by the commit) or a stored candidate of its own.
    assert sorted(plan.new_rows.tolist() + plan.old_rows.tolist()) == list(range(n))
    assert (plan.adopted[plan.new_rows] == -1).all()
    for row in plan.old_rows:
        assert plan.adopted[row] in set(g.cand_id[row][g.valid[row]].tolist())
    # The new genomes come mapped, valid, row for row.
    k = plan.new_rows.size
    assert plan.new_codons.shape[0] == plan.new_lengths.shape[0] == len(plan.new_mapped) == k
    assert not plan.new_mapped.invalid.any()
    if k:
        again = settings.mapper.map_batch(plan.new_codons, plan.new_lengths)
        assert np.array_equal(again.used_codons, plan.new_mapped.used_codons)
    # A pure function of its arrays and the Generator: the same inputs, the same plan.
    settings2, g2 = make_step(**variant)
    assert digest(plan_genetic_step(g2, np.random.default_rng(9), settings2)) == digest(plan)
    assert plan.new_rows.size or plan.old_rows.size


def test_plan_consumes_only_its_generator():
    settings, g = make_step()
    r1, r2 = np.random.default_rng(4), np.random.default_rng(4)
    plan_genetic_step(g, r1, settings)
    plan_genetic_step(g, r2, settings)
    assert r1.integers(1 << 30) == r2.integers(1 << 30)  # the same draws consumed
    assert r1.integers(1 << 30) != np.random.default_rng(4).integers(1 << 30)  # and some were


NO_TAICHI = """
import json, sys
sys.path.insert(0, {tests!r})
import numpy as np
from test_plan import digest, make_step
from gebt.evolution.plan import plan_genetic_step
settings, g = make_step(stalls=True, stalled=(1,))
plan = plan_genetic_step(g, np.random.default_rng(9), settings)
print(json.dumps({{"taichi": sorted(m for m in sys.modules if m.split(".")[0] == "taichi"),
                  "kernels": sorted(m for m in sys.modules if m.startswith("gebt.kernels")),
                  "digest": digest(plan)}}))
"""


def test_plan_runs_without_taichi():
    import pathlib

    script = NO_TAICHI.format(tests=str(pathlib.Path(__file__).parent))
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["taichi"] == []
    assert set(got["kernels"]) <= PURE_KERNELS, got["kernels"]
    settings, g = make_step(stalls=True, stalled=(1,))
    assert got["digest"] == json.loads(json.dumps(digest(plan_genetic_step(g, np.random.default_rng(9), settings))))


@pytest.mark.parametrize("variant", [{}, {"stalls": True, "stalled": (0, 5)}])
def test_keep_fittest_keeps_an_own_genome_no_candidate_beats(variant):
    # ge.keep_fittest: rows whose own genome (last column) is strictly fitter than every other
    # valid candidate adopt it; every other row adopts what the same draws gave without it.
    import dataclasses

    settings, g = make_step(**variant)
    fit = g.fitness.copy()
    own = fit.shape[1] - 1
    fit[::2, own] = 2.0  # above every other candidate (drawn in [0, 1)): kept
    fit[1::4, own] = -1.0  # below them all: breeds
    fit[3, :] = 0.0  # a tie: breeds too
    g = dataclasses.replace(g, fitness=fit)
    plain = plan_genetic_step(g, np.random.default_rng(9), settings)
    kept = plan_genetic_step(g, np.random.default_rng(9), dataclasses.replace(settings, keep_fittest=True))
    keep = np.zeros(len(g.ids), bool)
    keep[::2] = True
    keep[3] = False
    assert (kept.adopted[keep] == g.cand_id[keep, own]).all()
    assert set(kept.old_rows.tolist()) >= set(np.flatnonzero(keep).tolist())
    rest = np.flatnonzero(~keep)
    assert kept.adopted[rest].tolist() == plain.adopted[rest].tolist()
    assert sorted(kept.new_rows.tolist()) == sorted(set(plain.new_rows.tolist()) - set(np.flatnonzero(keep).tolist()))
    assert not np.array_equal(kept.adopted, plain.adopted)  # some kept row had bred a child
