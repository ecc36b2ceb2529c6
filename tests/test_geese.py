import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from gebt.config import config_from_dict
from gebt.geese import RECORD_KEYS, Evolution
from gebt.mapper import map_batch

HERE = pathlib.Path(__file__).parent


def _cfg(*overrides):
    return config_from_dict({"task": "foraging"}, ["arenas=2", "evolution.agents=12", "record_every=10", *overrides])


@pytest.fixture(scope="module")
def evo(ti_cpu):
    return Evolution(_cfg("ge.trigger=5"))


def _place(evo, xy):
    """Put every agent at the given positions (N x 2) and re-bin."""
    s = evo.world.state
    s.agent_x.from_numpy(np.ascontiguousarray(xy[:, 0], np.float32))
    s.agent_y.from_numpy(np.ascontiguousarray(xy[:, 1], np.float32))
    evo.world.field.rebuild()


def test_exchange_fills_repositories_once_per_sender(evo):
    g = evo.geese
    n = evo.n_agents  # 2 arenas x 12 agents
    g.start(evo.genomes(), 0)
    xy = np.zeros((n, 2))
    # Arena 0: agents 0-3 share a cell, 4-11 are alone in far cells. Arena 1: all 12 share one.
    xy[:4] = [5, 5]
    xy[4:12] = np.stack([np.linspace(-45, 45, 8), np.full(8, -45)], axis=1)
    xy[12:] = [-25, 25]
    _place(evo, xy)
    listed = g.exchange(1)
    repo_n = g.repo_n.to_numpy()
    senders = g.repo_sender.to_numpy()
    ids = g.repo_id.to_numpy()
    genome = evo.genomes()
    assert repo_n[:4].tolist() == [3, 3, 3, 3]  # the three others of the shared cell
    assert repo_n[4:12].tolist() == [0] * 8
    assert np.all(repo_n[12:] == 5)  # 11 others, but the repository holds trigger = 5
    for a in list(range(4)) + list(range(12, 24)):
        got = senders[a, : repo_n[a]]
        assert len(set(got.tolist())) == len(got) and a not in got
        same_arena = (got // 12) == (a // 12)
        assert same_arena.all()  # nothing crosses between arenas
        assert np.array_equal(ids[a, : repo_n[a]], genome[got])
    flagged = np.empty(listed, np.int32)
    kinds = np.empty(listed, np.int32)
    g.flagged_list(flagged, kinds, listed)
    assert sorted(flagged.tolist()) == list(range(12, 24)) and set(kinds.tolist()) == {1}
    assert g.exchanges[None] == 4 * 3 + 12 * 5
    # A second exchange in the same places: a sender enters once per generation, so the
    # agents of arena 0 gain nothing new and the full ones stay full.
    g.exchange(2)
    assert np.array_equal(g.repo_n.to_numpy(), repo_n)
    # Agent 4 walks into the shared cell: it receives from the four there, and they from it.
    xy[4] = [5, 5]
    _place(evo, xy)
    g.exchange(3)
    after = g.repo_n.to_numpy()
    assert after[4] == 4 and after[:4].tolist() == [4, 4, 4, 4]
    assert all(4 in g.repo_sender.to_numpy()[a, :4].tolist() for a in range(4))


def test_receivers_pick_by_priority_not_by_cell_order(ti_cpu):
    # With more senders than free slots the choice depends only on (seed, step, receiver,
    # sender): both cell sorts (one orders cells by atomics) give the same repositories.
    got = []
    for binning in ("arena", "atomic"):
        e = Evolution(_cfg("ge.trigger=3", "arenas=1", "evolution.agents=20"), binning=binning)
        e.geese.start(e.genomes(), 0)
        _place(e, np.full((e.n_agents, 2), 5.0))
        e.geese.exchange(1)
        got.append(e.geese.repo_sender.to_numpy().copy())
    assert np.array_equal(got[0], got[1])


def test_an_evolution_only_adopts_valid_genomes_within_the_limits(ti_cpu):
    e = Evolution(_cfg("preset=geese2019", "ge.mutation_p=0.3", "ge.stall_steps=15", "ge.min_generation_steps=10",
                       "ge.max_genome_length=40"))
    e.run(120)
    assert e.genetic_steps > 20
    ids = e.genomes()
    codons, lengths, used, _ = e.pool.get(ids)
    mapped = map_batch(e.grammar, codons, lengths, max_depth=0)
    assert not mapped.invalid.any()
    assert mapped.depth.max() <= 10 and lengths.max() <= 40
    assert np.array_equal(mapped.used_codons, used)
    # The programs the agents run are the trees of their genomes.
    from gebt.compiler import compile_tree

    for a in range(0, e.n_agents, 5):
        assert np.array_equal(e.store.program(a), compile_tree(e.mapper.map(e.pool.genome(int(ids[a]))).tree))


def test_records(ti_cpu):
    e = Evolution(_cfg("preset=geese2019", "ge.stall_steps=10"))
    e.run(40)
    hist = e.history
    assert [r["step"] for r in hist] == [0, 10, 20, 30, 40]
    for r in hist:
        assert set(RECORD_KEYS) <= set(r)
        assert 0 <= r["task_score"] <= 100 and r["best_fitness"] >= r["mean_fitness"]
        assert 1 <= r["distinct_phenotypes"] <= e.n_agents and r["mean_tree_size"] >= 2
    for a, b in zip(hist, hist[1:]):
        assert b["genetic_steps"] >= a["genetic_steps"] and b["exchanges"] >= a["exchanges"]
    assert hist[-1]["genetic_steps"] > 0
    sampled = e.sample("top", 0.25)
    assert len(sampled) == 2 and all(len(s["trees"]) == 3 for s in sampled)
    assert all(s["fitness"] == sorted(s["fitness"], reverse=True) for s in sampled)
    assert len(e.sample("best")[0]["trees"]) == 1


def _run(threads, binning):
    proc = subprocess.run([sys.executable, str(HERE / "_evolution_run.py"), str(threads), binning],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_same_seed_repeats_an_evolution_exactly_on_1_and_2_threads():
    one = _run(1, "atomic")
    two = _run(2, "atomic")
    again = _run(2, "arena")
    assert one["genetic_steps"] > 10
    assert one == two == again
