import functools
import json
import pathlib
import subprocess
import sys
import time

import numpy as np
import pytest
from _worlds import lone_row, place_agents

from gebt.config import config_from_dict
from gebt.errors import GebtError
from gebt.evolution.geese import RECORD_KEYS, Evolution
from gebt.ge.mapper import map_batch
from gebt.kernels.geese import RULE_2019, RULE_REPOSITORY

HERE = pathlib.Path(__file__).parent
# configure()'s keywords for the paper's repository trigger with no feedback or progress terms.
_PLAIN = dict(rule=RULE_REPOSITORY, stall_steps=100, min_generation_steps=200, lifetime=0, w_feedback=0.0,
              w_progress=0.0)


def _cfg(*overrides):
    return config_from_dict({"task": "foraging"}, ["arenas=2", "evolution.agents=12", "record_every=10", *overrides])


@pytest.fixture(scope="module")
def evo(ti_cpu):
    return Evolution(_cfg("ge.trigger=5"))


def test_exchange_fills_repositories_once_per_sender(evo):
    g = evo.geese
    n = evo.n_agents  # 2 arenas x 12 agents
    g.start(evo.genomes(), 0)
    xy = np.zeros((n, 2))
    # Arena 0: agents 0-3 share a cell, 4-11 are alone in far cells. Arena 1: all 12 share one.
    xy[:4] = [5, 5]
    xy[4:12] = np.stack([np.linspace(-45, 45, 8), np.full(8, -45)], axis=1)
    xy[12:] = [-25, 25]
    place_agents(evo, xy)
    listed = g.exchange(1)
    repo_n = g.repo_n.to_numpy()
    senders = g.senders()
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
    place_agents(evo, xy)
    g.exchange(3)
    after = g.repo_n.to_numpy()
    assert after[4] == 4 and after[:4].tolist() == [4, 4, 4, 4]
    assert all(4 in g.senders()[a, :4].tolist() for a in range(4))



def test_an_agent_that_bred_receives_again_from_the_same_neighbours(evo):
    # The exchange skips a scan of an unchanged neighbourhood whose senders are all stored; a
    # new generation empties the repository, so the same neighbours must be scanned again
    # (mutation run of 76983ff's predecessor: the skip taken after breeding survived).
    g = evo.geese
    n = evo.n_agents
    g.start(evo.genomes(), 0)
    xy = lone_row(n, together=range(6))  # six of arena 0 in one cell, trigger 5: each fills on the other five
    place_agents(evo, xy)
    g.exchange(1)
    assert g.repo_n.to_numpy()[:6].tolist() == [5] * 6
    ids = np.arange(6, dtype=np.int32)
    fresh = evo.genomes()[6:12].astype(np.int32)  # new genomes: those of six other agents
    g.adopt(ids, fresh, 6, 2)
    assert g.repo_n.to_numpy()[:6].tolist() == [0] * 6
    g.exchange(2)  # nobody has moved
    repo_n = g.repo_n.to_numpy()
    assert repo_n[:6].tolist() == [5] * 6
    senders, got = g.senders(), g.repo_id.to_numpy()
    for a in range(6):
        assert sorted(senders[a, :5].tolist()) == [b for b in range(6) if b != a]
        assert got[a, :5].tolist() == fresh[senders[a, :5]].tolist()  # the senders' new genomes
    # A fresh start (a new evolution in the same places) forgets what the last scans saw.
    g.start(evo.genomes(), 4)
    g.exchange(4)
    assert g.repo_n.to_numpy()[:6].tolist() == [5] * 6


def test_after_breeding_a_part_filled_repository_is_refilled_from_the_same_neighbours(evo):
    # The skip's memory of how many entries the last scan left (mutation run: `n - added`
    # there survived): two genomes in one step, two more in the next, then a new generation
    # next to the same four must receive all four again.
    g = evo.geese
    n = evo.n_agents
    g.start(evo.genomes(), 0)
    xy = lone_row(n, together=range(3))  # agent 0 with 1 and 2
    xy[3:5] = [-25, -25]
    place_agents(evo, xy)
    g.exchange(1)
    assert g.repo_n[0] == 2
    xy[3:5] = [5, 5]  # 3 and 4 join
    place_agents(evo, xy)
    g.exchange(2)
    assert g.repo_n[0] == 4 and sorted(g.senders()[0, :4].tolist()) == [1, 2, 3, 4]
    g.adopt(np.zeros(1, np.int32), evo.genomes()[6:7].astype(np.int32), 1, 3)
    g.exchange(3)  # nobody has moved
    assert g.repo_n[0] == 4 and sorted(g.senders()[0, :4].tolist()) == [1, 2, 3, 4]


@pytest.mark.parametrize("joiner", [0, 1])
def test_agent_0_or_1_joining_a_considered_neighbourhood_is_received(evo, joiner):
    # The skip of an unchanged neighbourhood compares a hash of the ids around an agent; every
    # id must count in it, the lowest ones too (mutation run of 76983ff: mixing `b + 0` and
    # `b - 1` made agent 0 or agent 1 invisible, and a neighbourhood it joined looked unchanged).
    g = evo.geese
    n = evo.n_agents
    g.start(evo.genomes(), 0)
    xy = lone_row(n, together=[2, 3])  # 2 and 3 meet: one genome each, below trigger 5
    place_agents(evo, xy)
    g.exchange(1)
    g.exchange(2)  # nothing new: the skip is taken
    assert g.repo_n.to_numpy()[2:4].tolist() == [1, 1]
    xy[joiner] = [5, 5]
    place_agents(evo, xy)
    g.exchange(3)
    repo_n, senders = g.repo_n.to_numpy(), g.senders()
    assert repo_n[2:4].tolist() == [2, 2]
    assert senders[2, :2].tolist() == [3, joiner] and senders[3, :2].tolist() == [2, joiner]

def test_senders_held_by_arena_index_or_by_agent_number_fill_the_same_repositories(ti_cpu):
    # Arenas of at most 32767 agents keep senders as int16 arena indices; larger ones as
    # agent numbers. Both ways, three arenas of agents sharing cells fill the same repositories.
    import taichi as ti

    from gebt.kernels.geese import GenomeExchange

    e = Evolution(_cfg("arenas=3", "evolution.agents=12", "ge.trigger=4", "seed=21"))
    w = e.world
    rng = np.random.default_rng(2)
    place_agents(e, rng.choice([-25.0, 5.0, 25.0], size=(e.n_agents, 2)))
    got = []
    for local in (True, False):
        g = GenomeExchange(w.state, w.field, w.fitness, repo_size=4, exchange_range=0, local_senders=local)
        g.configure(0.9, 1.0, 1.0, 1.0, 4, 21, **_PLAIN)
        assert g.SENDER_LOCAL == local and g.repo_sender.dtype == (ti.i16 if local else ti.i32)
        g.start(e.genomes(), 0)
        g.exchange(5)
        n = g.repo_n.to_numpy()
        senders = g.senders()
        got.append((n, [senders[a, : n[a]].tolist() for a in range(e.n_agents)], g.repo_id.to_numpy()))
        assert any(a // 12 == 2 and len(s) for a, s in enumerate(got[-1][1]))  # the last arena receives too
        for a, s in enumerate(got[-1][1]):
            assert all(b // 12 == a // 12 and b != a for b in s)
    assert np.array_equal(got[0][0], got[1][0]) and got[0][1] == got[1][1]
    assert np.array_equal(got[0][2], got[1][2])


def test_receivers_pick_by_priority_not_by_cell_order(ti_cpu):
    # With more senders than free slots the choice depends only on (seed, step, receiver,
    # sender): both cell sorts (one orders cells by atomics) give the same repositories.
    got = []
    for binning in ("arena", "atomic"):
        e = Evolution(_cfg("ge.trigger=3", "arenas=1", "evolution.agents=20"), binning=binning)
        e.geese.start(e.genomes(), 0)
        place_agents(e, np.full((e.n_agents, 2), 5.0))
        e.geese.exchange(1)
        got.append(e.geese.senders().copy())
    assert np.array_equal(got[0], got[1])


def test_a_small_arena_triggers_at_one_genome_and_the_kernel_refuses_zero(ti_cpu):
    # ge.trigger null is agents per arena // 10, at least 1: with 6 agents that floor is what
    # gives 1 (mutation sample of 402a413: max(1, ...) -> max(0, ...) survived with 12 agents).
    e = Evolution(_cfg("preset=geese2019", "evolution.agents=6"))
    assert e.trigger == 1 and int(e.geese.trigger[None]) == 1
    R = e.geese.R
    for bad in (0, R + 1):
        with pytest.raises(ValueError, match=f"trigger {bad} must be within 1..{R}"):
            e.geese.configure(0.9, 1.0, 1.0, 1.0, bad, 0, **_PLAIN)
    e.geese.configure(0.9, 1.0, 1.0, 1.0, R, 0, **_PLAIN)
    assert int(e.geese.trigger[None]) == R


@pytest.mark.parametrize("exchange", ["repository", "storage"])
def test_a_minimum_lifetime_holds_a_full_repository_until_it_has_passed(ti_cpu, exchange):
    # ge.lifetime (repository rule): 20 agents in one cell fill every repository (trigger 3)
    # at the first exchange; with a lifetime of 5 nobody is listed before the generation's
    # sixth step (age 6 > 5), and the full repository takes nothing more meanwhile.
    got = {}
    for lifetime in (0, 5):
        e = Evolution(_cfg("ge.trigger=3", "arenas=1", "evolution.agents=20", f"ge.exchange={exchange}",
                           f"ge.lifetime={lifetime}"))
        g = e.geese
        g.start(e.genomes(), 0)
        place_agents(e, np.full((e.n_agents, 2), 5.0))
        flagged, repos = [], []
        for step in range(7):
            flagged.append(g.exchange(step))
            repos.append(g.senders().copy() if exchange == "repository" else g.st_n.to_numpy().copy())
        got[lifetime] = flagged
        if exchange == "repository" and lifetime:
            assert all(np.array_equal(r, repos[0]) for r in repos)
    assert got[0] == [20] * 7
    assert got[5] == [0] * 5 + [20, 20]


def test_the_lifetime_belongs_to_the_repository_rule(ti_cpu):
    with pytest.raises(GebtError, match="ge.lifetime"):
        _cfg("preset=geese2019", "ge.lifetime=10")
    with pytest.raises(GebtError, match="ge.lifetime"):
        _cfg("ge.lifetime=-1")
    e = Evolution(_cfg("ge.lifetime=10"))
    with pytest.raises(ValueError, match="repository rule only"):
        e.geese.configure(0.9, 1.0, 1.0, 1.0, 2, 0, **{**_PLAIN, "rule": RULE_2019, "lifetime": 10})


@pytest.mark.parametrize("adoption", ["breed", "fittest"])
def test_an_evolution_only_adopts_valid_genomes_within_the_limits(ti_cpu, adoption):
    e = Evolution(_cfg("preset=geese2019", "ge.mutation_p=0.3", "ge.stall_steps=15", "ge.min_generation_steps=10",
                       "ge.max_genome_length=40", f"ge.adoption={adoption}"))
    assert e.trigger == 1  # geese2019 leaves it null: agents per arena // 10, at least 1
    start = set(e.genomes().tolist())
    t0 = time.perf_counter()
    e.run(120)
    wall = time.perf_counter() - t0
    assert e.genetic_steps > 20 and set(e.genomes().tolist()) - start  # new genomes were adopted
    # The host's and the device's shares of the time (gebt profile, meta.json) fit in the run.
    assert 0 < e.host_seconds and 0 < e.device_seconds and e.host_seconds + e.device_seconds <= wall
    # The ids the pool keeps when it reclaims: every agent's genome and every filled
    # repository slot, computed here from the fields.
    g = e.geese
    filled = g.repo_n.to_numpy()[: e.n_agents]
    repo = g.repo_id.to_numpy()[: e.n_agents]
    assert filled.any() and (filled < repo.shape[1]).any()
    want = set(e.genomes().tolist()) | {int(repo[a, r]) for a in range(e.n_agents) for r in range(filled[a])}
    assert set(e._live_ids().tolist()) == want
    ids = e.genomes()
    codons, lengths, used, _ = e.pool.get(ids)
    mapped = map_batch(e.grammar, codons, lengths, max_depth=0)
    assert not mapped.invalid.any()
    assert mapped.depth.max() <= 10 and lengths.max() <= 40
    assert np.array_equal(mapped.used_codons, used)
    # The programs the agents run are the trees of their genomes.
    from gebt.bt.compiler import compile_tree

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
    # distinct_phenotypes counts distinct derivations (trees), computed here from the codons.
    codons, lengths, _, _ = e.pool.get(e.genomes())
    mapped = e.mapper.map_batch(codons, lengths)
    assert hist[-1]["distinct_phenotypes"] == len({mapped.derivation(i) for i in range(len(mapped))})
    sampled = e.sample("top", 0.25)
    assert len(sampled) == 2 and all(len(s["trees"]) == 3 for s in sampled)
    assert all(s["fitness"] == sorted(s["fitness"], reverse=True) for s in sampled)
    assert len(e.sample("best")[0]["trees"]) == 1


@functools.lru_cache(maxsize=None)  # a pure function of its arguments: tests share runs
def _run(threads, binning, *overrides):
    proc = subprocess.run([sys.executable, str(HERE / "_evolution_run.py"), str(threads), binning, *overrides],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_same_seed_repeats_an_evolution_exactly_on_1_and_2_threads():
    # (test_compat.py's every-switch run of the same script is the bounds-checked one.)
    one = _run(1, "atomic")
    two = _run(2, "atomic")
    again = _run(2, "arena")
    assert one["genetic_steps"] > 10
    assert one == two == again


def test_an_exchange_within_range_stays_inside_the_grid_at_its_edges():
    # Range 2 scans cells off the world's edge, which the exchange must skip; the one-thread
    # run is bounds-checked (debug mode raises on a read of cell -1), the other a release
    # build on two threads (a kernels.geese survivor read `nc >= -1` unseen).
    one = _run("1d", "atomic", "world.exchange_range=2")
    two = _run(2, "arena", "world.exchange_range=2")
    assert one["genetic_steps"] > 10
    assert one == two


def _variant_is_deterministic_and_changes_the_evolution(variant, control):
    """A variant's evolution (overrides ``control`` + ``variant``) is the same bounds-checked on
    one thread and released on two, and differs from ``control``'s."""
    one = _run("1d", "atomic", *control, *variant)
    two = _run(2, "arena", *control, *variant)
    assert one["genetic_steps"] > 10
    assert one == two
    assert one["fitness"] != _run(2, "atomic", *control)["fitness"]


# The food lies in the hub (a site at its centre), so some is carried out after delivery.
_FOOD_IN_HUB = "world.sites=[{position: [0, 0], radius: 5}]"


def test_own_credit_is_deterministic_bounds_checked_and_changes_the_evolution():
    # fitness.credit: own stamps each picked-up item with its carrier's generation.
    _variant_is_deterministic_and_changes_the_evolution(["fitness.credit=own"], ["fitness.progress_weight=1"])


def test_undelivered_prospective_is_deterministic_bounds_checked_and_changes_the_evolution():
    # fitness.prospective: undelivered reads each carried item's credit flag.
    _variant_is_deterministic_and_changes_the_evolution(["fitness.prospective=undelivered"],
                                                        ["fitness.credit=own", _FOOD_IN_HUB])


def test_net_delivery_is_deterministic_bounds_checked_and_changes_the_evolution():
    # fitness.delivery: net debits a pick-up of delivered food in the hub.
    _variant_is_deterministic_and_changes_the_evolution(["fitness.delivery=net"], ["fitness.credit=own", _FOOD_IN_HUB])


def _write(field, rows, values):
    """Set rows of a Taichi field from the host (rows of a 2-D field take rows of values)."""
    arr = field.to_numpy()
    arr[rows] = values
    field.from_numpy(arr)



def test_exchange_priorities_of_distinct_senders_never_tie():
    # The receive scan has no tie-break: for one (seed, receiver, step) the priority hash is a
    # bijection of the sender. 2^20 senders under three keys (extreme words too) give 2^20
    # distinct priorities; a hash that merged any two senders would fail here.
    from gebt.kernels.geese import PURPOSE_EXCHANGE
    from gebt.kernels.rng import hash5_np

    b = np.arange(1 << 20, dtype=np.uint32)
    for seed, a, step in [(0, 0, 0), (12345, 7, 99), (0xFFFFFFFF, 1 << 31, 1 << 30)]:
        h = hash5_np(seed, a, step, b, PURPOSE_EXCHANGE)
        assert len(np.unique(h)) == len(b)

def test_the_exchange_takes_the_senders_of_lowest_hash_priority(ti_cpu):
    from gebt.kernels.geese import PURPOSE_EXCHANGE
    from gebt.kernels.rng import hash5_np

    e = Evolution(_cfg("ge.trigger=3", "arenas=1", "evolution.agents=20", "seed=1234"))
    g = e.geese
    g.start(e.genomes(), 0)
    place_agents(e, np.full((e.n_agents, 2), 5.0))
    fit = e.fitness()
    step = 17
    g.exchange(step)
    senders, ids, fits = g.senders(), g.repo_id.to_numpy(), g.repo_fit.to_numpy()
    genome = e.genomes()
    for a in range(e.n_agents):
        others = [b for b in range(e.n_agents) if b != a]
        # docs/MODEL.md §5: the lowest hash of (seed, receiver, step, sender), never tied (the test above).
        key = {b: (int(hash5_np(1234, a, step, b, PURPOSE_EXCHANGE)), b) for b in others}
        expect = sorted(others, key=key.get)[:3]
        assert senders[a].tolist() == expect
        assert ids[a].tolist() == genome[expect].tolist()
        assert fits[a] == pytest.approx(fit[expect])


def test_fitness_is_eq1_and_adopt_starts_a_new_generation(ti_cpu):
    e = Evolution(_cfg("arenas=1", "evolution.agents=12", "fitness.beta=0.7", "fitness.task_weight=3",
                       "fitness.exploration_weight=0.5", "fitness.prospective_weight=2"))
    g, fit, s = e.geese, e.world.fitness, e.world.state
    n = e.n_agents
    g.start(e.genomes(), 0)
    rng = np.random.default_rng(4)
    O = rng.integers(0, 40, n).astype(np.float32)
    E = rng.integers(1, 60, n).astype(np.int32)
    P_fx = rng.integers(0, 10, n).astype(np.int32) * 1000  # carried weight in milli-units
    A_prev = (rng.random(n) * 50).astype(np.float32)
    fit.task.from_numpy(O)
    fit.explore.from_numpy(E)
    s.agent_carried_fx.from_numpy(P_fx)
    g.fit_prev.from_numpy(A_prev)
    expect = 0.7 * A_prev.astype(np.float64) + 3 * O + 0.5 * E + 2 * (P_fx / 1000)
    assert e.fitness() == pytest.approx(expect, rel=1e-6)
    # Adopt: A_prev := A, the new genome, an empty repository, the next generation from `step`.
    _write(g.repo_n, slice(None), np.full(n, 2, np.int32))
    who = np.array([1, 4, 7], np.int32)
    new = e.genomes()[[0, 0, 2]].astype(np.int32)
    before = {k: getattr(g, k).to_numpy() for k in ("genome", "generation", "gen_start", "repo_n")}
    g.adopt(who, new, len(who), 42)
    fit.reset(who)
    others = np.setdiff1d(np.arange(n), who)
    assert g.fit_prev.to_numpy()[who] == pytest.approx(expect[who], rel=1e-6)
    assert np.array_equal(g.fit_prev.to_numpy()[others], A_prev[others])
    assert g.genome.to_numpy()[who].tolist() == new.tolist()
    assert g.generation.to_numpy()[who].tolist() == [1, 1, 1] and g.gen_start.to_numpy()[who].tolist() == [42] * 3
    assert g.repo_n.to_numpy()[who].tolist() == [0, 0, 0]
    for k, v in before.items():
        assert np.array_equal(getattr(g, k).to_numpy()[others], v[others]), k
    # O := 0 and E := 1 (the cell it stands in) for the new generation; P is the load it carries.
    assert fit.task.to_numpy()[who].tolist() == [0, 0, 0] and fit.explore.to_numpy()[who].tolist() == [1, 1, 1]
    again = 0.7 * expect[who] + 0.5 * 1 + 2 * (P_fx[who] / 1000)
    assert e.fitness()[who] == pytest.approx(again, rel=1e-6)


def test_a_controlled_genetic_step_breeds_the_best_received_genomes(ti_cpu):
    # Marked genomes in the repositories (tests/_marked.py): crossover and mutation off, so the
    # adopted genome is a copy of a parent, and its marks say which. The two received genomes
    # with the best sender fitness are the parents (int(5 / 2) of 5 candidates); they are the
    # least diverse, the own genome (least fit) and the other two the most diverse.
    from _marked import marked_population, marks

    from gebt.bt.compiler import compile_tree

    R = 4
    e = Evolution(_cfg("arenas=1", "evolution.agents=12", f"ge.trigger={R}", "ge.crossover_p=0", "ge.mutation_p=0"))
    g = e.geese
    breeders = np.array([2, 3, 5, 8, 9, 11], np.int32)
    k = len(breeders)
    codons, lengths, _, fitness, _, _, parents = marked_population(seed=8, k=k, m=R + 1, n_low=2)
    ids, _ = e._store_genomes(codons.reshape(k * (R + 1), -1), lengths.reshape(-1))
    ids = ids.reshape(k, R + 1)
    genome = e.genomes().copy()
    genome[breeders] = ids[:, R]
    g.start(genome.astype(np.int32), 0)
    e.world.fitness.reset(np.arange(e.n_agents))  # every agent's own fitness: 0.9 * 0 + E = 1
    assert e.fitness() == pytest.approx(np.ones(e.n_agents))
    _write(g.repo_id, breeders, ids[:, :R].astype(np.int32))
    _write(g.repo_fit, breeders, fitness[:, :R].astype(np.float32))
    _write(g.repo_sender, breeders, g.sender_code((breeders[:, None] + 1 + np.arange(R)) % e.n_agents))
    _write(g.repo_n, breeders, np.full(k, R, np.int32))
    _write(g.flagged, slice(0, k), breeders[::-1])  # the listed order must not matter
    _write(g.flag_kind, slice(0, k), np.ones(k, np.int32))
    untouched = np.setdiff1d(np.arange(e.n_agents), breeders)
    e._genetic_step(k)
    after = e.genomes()
    assert np.array_equal(after[untouched], genome[untouched])
    for row, a in enumerate(breeders):
        got, glen, _, _ = e.pool.get(np.array([after[a]]))
        got = got[0, : glen[0]].astype(np.int64)
        (src,) = set(marks(got, len(got)).tolist())
        assert parents[row, src] and src < R  # a received genome, never the own one
        assert np.array_equal(got, codons[row, src, : lengths[row, src]])
        best = max(_diversity_of(codons[row, j], lengths[row, j]) for j in np.flatnonzero(parents[row]))
        assert _diversity_of(got, len(got)) == best
        assert np.array_equal(e.store.program(int(a)), compile_tree(e.mapper.map([int(c) for c in got]).tree))
    assert g.repo_n.to_numpy()[breeders].tolist() == [0] * k
    assert g.generation.to_numpy()[breeders].tolist() == [1] * k
    assert g.fit_prev.to_numpy()[breeders] == pytest.approx(np.ones(k))
    assert e.genetic_steps == k


def _diversity_of(codons, length):
    from _marked import diversity

    return diversity(codons, int(length))


def test_low_senders_take_a_sender_65536_places_on_for_one_already_met(ti_cpu):
    # world.exact_senders false: in arenas of more than 32,767 agents a repository keeps the low
    # 16 bits of its senders' indices. Receiver 0 meets sender 1 at step 1 and sender 65,537
    # (the same low bits) at step 2: exact senders store both; low senders take the second for
    # the first, already received this generation.
    import taichi as ti

    from gebt.kernels.geese import GenomeExchange
    from gebt.sim.world import World

    n = 65_540
    w = World(config_from_dict({"task": "foraging", "world": {"size": [2600, 2600]}}, ["world.items.0.count=1"]),
              runs=[0], agents=n)
    d = w.dims
    assert d.agents_per_arena == n and d.nx * d.ny >= n
    cells = np.arange(n)
    home = np.stack([d.x_min + (cells % d.nx + 0.5) * 10, d.y_min + (cells // d.nx + 0.5) * 10], axis=1)

    def meet(b):
        xy = home.copy()
        xy[b] = xy[0]  # b joins agent 0 in its cell; everyone else is alone in a cell of its own
        w.state.agent_x.from_numpy(np.ascontiguousarray(xy[:, 0], np.float32))
        w.state.agent_y.from_numpy(np.ascontiguousarray(xy[:, 1], np.float32))
        w.field.rebuild()

    got = {}
    for low in (False, True):
        g = GenomeExchange(w.state, w.field, w.fitness, repo_size=4, exchange_range=0, low_senders=low)
        g.configure(0.9, 1.0, 1.0, 1.0, 4, 7, **_PLAIN)
        assert g.SENDER_LOW == low and g.repo_sender.dtype == (ti.i16 if low else ti.i32)
        g.start(np.arange(n, dtype=np.int32), 0)
        for step, b in ((1, 1), (2, 65_537)):
            meet(b)
            g.exchange(step)
        repo_n, senders = g.repo_n.to_numpy(), g.senders()
        got[low] = senders[0, : repo_n[0]].tolist()
        assert senders[65_537, : repo_n[65_537]].tolist() == [0]  # it had not met agent 0 before
        assert g.repo_id.to_numpy()[0, : repo_n[0]].tolist() == got[low]  # genome ids = agent numbers here
    assert got[False] == [1, 65_537]
    assert got[True] == [1]  # 65,537 & 0xFFFF == 1: taken as known


def test_keep_fittest_reaches_the_plan_and_needs_the_repository_exchange(ti_cpu):
    assert Evolution(_cfg("ge.keep_fittest=true")).plan_settings.keep_fittest
    assert not Evolution(_cfg()).plan_settings.keep_fittest
    with pytest.raises(GebtError, match="keep_fittest needs the repository exchange"):
        Evolution(_cfg("ge.keep_fittest=true", "ge.exchange=storage"))
