"""The compat switches (the 2019 code's semantics, COMPAT2019.md 1-9): each one's effect in a
small world, against the clean semantics, with exact expectations worked out from the 2019
rules; all of them together deterministic on 1 and 2 threads. (With every switch off the
results are the golden set's: tests/test_golden.py.)"""

import functools
import json
import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from _worlds import (
    FOOD,
    OBSTACLE,
    SITE,
    F,
    S,
    lab_config,
    lone_row,
    place_agents,
    probe,
    put_agent,
    put_item,
    resolve,
    settle,
)

from gebt.kernels.world_state import MEM_OBSTACLES, MEM_SITES

HERE = pathlib.Path(__file__).parent


@functools.lru_cache(maxsize=None)
def _lab(*switches):
    from gebt.sim.world import World

    return World(lab_config(**{f"compat.{s}": "true" for s in switches}), runs=[0, 1])


def fresh(*switches):
    """The lab world (tests/_worlds.py) with these compat switches, everything parked."""
    from _worlds import AGENT_PARK, ITEM_PARK

    w = _lab(*sorted(switches))
    w.place()
    s = w.state
    n, m = w.n_agents, w.n_items
    s.agent_x.from_numpy(np.full(n, AGENT_PARK[0], np.float32))
    s.agent_y.from_numpy(np.full(n, AGENT_PARK[1], np.float32))
    s.agent_hx.from_numpy(np.ones(n, np.float32))
    s.agent_hy.from_numpy(np.zeros(n, np.float32))
    s.item_x.from_numpy(np.full(m, ITEM_PARK[0], np.float32))
    s.item_y.from_numpy(np.full(m, ITEM_PARK[1], np.float32))
    s.item_credited.fill(0)
    settle(w)
    w.fitness.reset_all()
    return w


def pos(w, a):
    return float(w.state.agent_x[a]), float(w.state.agent_y[a])


# -- 1. positions truncated toward zero ---------------------------------------------------------


@pytest.mark.parametrize("trunc", [False, True])
def test_truncated_positions_drift_toward_the_origin(ti_cpu, trunc):
    w = fresh("truncate_positions") if trunc else fresh()
    h = (0.6, -0.8)
    put_agent(w, 0, 3.5, 5.5, *h)  # empty: a step of 2
    put_agent(w, 1, -0.5, 7.25, *h)
    settle(w)
    probe(w, [0, 1], "Explore", step=0)  # Explore turns a little: read the heading it took
    hx0, hy0 = float(w.state.agent_hx[0]), float(w.state.agent_hy[0])
    hx1, hy1 = float(w.state.agent_hx[1]), float(w.state.agent_hy[1])
    x0, y0 = 3.5 + 2 * hx0, 5.5 + 2 * hy0
    x1, y1 = -0.5 + 2 * hx1, 7.25 + 2 * hy1
    if trunc:  # 2019: int(x + cos(d) v), toward zero
        x0, y0, x1, y1 = (float(math.trunc(v)) for v in (x0, y0, x1, y1))
    assert pos(w, 0) == pytest.approx((x0, y0), abs=1e-5) and pos(w, 1) == pytest.approx((x1, y1), abs=1e-5)
    if trunc:
        # Carrying one food item (a step of 1): from x = 0 a step of cos < 1 never leaves x = 0.
        put_item(w, FOOD[0], 0.0, 4.0)
        put_agent(w, 2, 0.0, 4.0, 0.6, -0.8)
        settle(w)
        probe(w, [2], "CompositeSingleCarry", "Food", step=1)
        resolve(w, 1)
        for step in range(2, 8):
            probe(w, [2], "MoveAway", "Sites", step)  # no site known: no move
            w.state.agent_memory[2, MEM_SITES] = SITE
            probe(w, [2], "MoveTowards", "Sites", step)
            resolve(w, step)
        x, y = pos(w, 2)
        assert x == int(x) and y == int(y) and x == 0.0  # stuck on the axis: cos(heading) < 1


# -- 2. two conditions that always hold ---------------------------------------------------------


@pytest.mark.parametrize("compat", [False, True])
def test_bare_neighbour_objects_and_is_dropable(ti_cpu, compat):
    w = fresh("always_true_conditions") if compat else fresh()
    put_agent(w, 0, -15, 5)  # alone in an empty cell, away from the hub
    put_agent(w, 1, 5, 5)  # in the hub's cell
    settle(w)
    expect = S if compat else F
    assert probe(w, [0], "NeighbourObjects") == [expect]  # 2019: it senses itself
    assert probe(w, [0, 1], "IsDropable", "Hub") == [expect, S]  # 2019: the hub is remembered
    assert probe(w, [0], "IsDropable", "Obstacles") == [F]  # not remembered (compat), not on one
    w.state.agent_memory[0, MEM_OBSTACLES] = OBSTACLE
    assert probe(w, [0], "IsDropable", "Obstacles") == [expect]
    w.state.agent_memory[0, MEM_SITES] = SITE
    assert probe(w, [0], "IsDropable", "Sites") == [F]  # Sites never accept drops
    assert probe(w, [1], "NeighbourObjects") == [S]  # the hub is there, in both


# -- 7. picking up needs a sense in the same tick -----------------------------------------------


@pytest.mark.parametrize("compat", [False, True])
def test_pick_up_needs_the_last_sense_of_the_tick(ti_cpu, compat):
    w = fresh("pickup_needs_sense") if compat else fresh()
    for i in FOOD[:4]:
        put_item(w, i, -15, 15)
    for a in range(5):
        put_agent(w, a, -15, 15)
    settle(w)
    step = 3
    probe(w, [1], "NeighbourObjects", "Food", step)  # the sense of this tick
    probe(w, [2], "NeighbourObjects", "Food", step)
    probe(w, [2], "NeighbourObjects", "Hub", step)  # ... overwritten by another sense
    probe(w, [3], "NeighbourObjects", step=step)  # a bare sense lists the food too
    probe(w, [4], "NeighbourObjects", "Food", step - 1)  # last tick's sense
    got = probe(w, [0, 1, 2, 3, 4], "CompositeSingleCarry", "Food", step)
    assert got == ([F, S, F, S, F] if compat else [S] * 5)
    resolve(w, step)
    assert w.invariants.check() == []


# -- 6. task credit as a state, and the stamps items carry --------------------------------------


def test_task_credit_is_a_state_of_the_items_in_the_hub(ti_cpu):
    w = fresh("task_credit_state")
    s = w.state
    tag = lambda a, g, p: s.set_tags(np.array([a], np.int32), np.array([g], np.int32),  # noqa: E731
                                     np.array([p], np.uint64), 1)
    tag(0, 7, 70)
    tag(1, 8, 80)
    put_item(w, FOOD[0], 5, 5)  # lying in the hub, untouched: nobody's
    put_agent(w, 0, 5, 5)
    put_agent(w, 1, 5, 5)
    settle(w)
    resolve(w, 0)
    task = lambda: w.fitness.task.to_numpy()[:2].tolist()  # noqa: E731
    assert task() == [0.0, 0.0]
    probe(w, [0], "NeighbourObjects", "Food", 1)
    assert probe(w, [0], "CompositeSingleCarry", "Food", 1) == [S]
    resolve(w, 1)
    assert (int(s.item_toucher[FOOD[0]]), int(s.item_stamp_genome[FOOD[0]])) == (0, 7)
    assert task() == [0.0, 0.0]  # carried: not lying in the hub
    probe(w, [0], "CompositeDrop", "Food", 2)
    resolve(w, 2)
    assert task() == [5.0, 0.0]  # dropped in the hub by agent 0 with its phenotype
    resolve(w, 3)
    assert task() == [5.0, 0.0]  # a state: it stays while the item lies there
    tag(0, 9, 90)  # agent 0 changes phenotype: the stamp no longer holds it
    resolve(w, 4)
    assert task() == [0.0, 0.0]
    tag(0, 7, 70)
    probe(w, [1], "CompositeSingleCarry", "Food", 5)  # agent 1 takes it: agent 0 loses the credit
    resolve(w, 5)
    probe(w, [1], "CompositeDrop", "Food", 6)
    resolve(w, 6)
    assert task() == [0.0, 5.0] and int(s.item_stamp_genome[FOOD[0]]) == 8


# -- 8 (E minus one), 4 (the 2019 exchange), 5 (sampling stamps), 3 (adoption) ------------------


def _evo(*overrides):
    from gebt.config import config_from_dict
    from gebt.evolution.geese import Evolution

    return Evolution(config_from_dict({"task": "foraging"}, ["preset=geese2019", "arenas=1", "evolution.agents=10",
                                                             *overrides]))


def test_exploration_minus_one(ti_cpu):
    clean = _evo()
    minus = _evo("compat.details_2019=true")
    # geese2019: A = E + 4P + 8O; a fresh agent has visited its own cell only.
    assert clean.fitness().tolist() == [1.0] * 10 and minus.fitness().tolist() == [0.0] * 10
    # Beyond the first cell: E - 1 exactly (a fresh sample of 8c5719f found `e - 2` unseen).
    explore = np.array([1, 2, 3, 7, 12, 1, 1, 1, 1, 40], np.int32)
    for e in (clean, minus):
        e.world.fitness.explore.from_numpy(explore)
    assert clean.fitness().tolist() == explore.tolist()
    assert minus.fitness().tolist() == (explore - 1).tolist()
    assert minus.params.mutation_within_used and not clean.params.mutation_within_used


def test_the_2019_exchange_stores_every_cellmate_every_step(ti_cpu):
    e = _evo("compat.exchange_2019=true", "ge.min_generation_steps=1000", "ge.stall_steps=1000")
    g = e.geese
    g.start(e.genomes(), 0)
    xy = lone_row(together=range(3))  # agents 0, 1, 2 share a cell; the others are alone
    place_agents(e, xy)
    for step in range(1, 4):
        g.exchange(step)
    ids = np.arange(10, dtype=np.int32)
    S = e.storage_slots
    out = [np.empty((10, S), t) for t in (np.int32, np.float32, np.int32, np.int32, np.int32)]
    n = np.empty(10, np.int32)
    g.gather_2019(ids, 10, *out, n)
    gid, fit, count, first, sender = out
    genome = e.genomes()
    assert n.tolist() == [3, 3, 3] + [0] * 7
    assert g.st_total.to_numpy()[:4].tolist() == [9, 9, 9, 0]  # 3 cellmates (self too) x 3 steps
    for a in range(3):
        assert sorted(sender[a, :3].tolist()) == [0, 1, 2]  # itself included
        assert count[a, :3].tolist() == [3, 3, 3] and first[a, :3].tolist() == [1, 1, 1]
        assert gid[a, :3].tolist() == genome[sender[a, :3]].tolist()
    # Fitness read at breeding: the sender's fitness now, not when it was stored.
    e.world.fitness.task.from_numpy(np.array([0, 2, 0, 0, 0, 0, 0, 0, 0, 0], np.float32))
    g.gather_2019(ids, 10, *out, n)
    live = e.fitness()
    assert fit[0, :3] == pytest.approx(live[sender[0, :3]])
    assert live[1] == pytest.approx(1 + 8 * 2)


def test_a_full_2019_storage_counts_what_it_drops_and_keeps_stored_fitness_of_switched_senders(ti_cpu):
    # A storage of 2 entries for 3 cellmates: each agent keeps the first two (sender, genome)
    # pairs it meets and drops the third, every step, yet counts every genome stored (the
    # trigger reads the total). An entry whose sender has since switched genome shows the
    # fitness stored with it, not the sender's live one.
    from gebt.kernels.geese import RULE_2019, GenomeExchange

    e = _evo("compat.exchange_2019=true")
    w = e.world
    g = GenomeExchange(w.state, w.field, w.fitness, repo_size=1, exchange_range=0, storage_slots=2)
    g.configure(0.0, 8.0, 1.0, 4.0, 1, 5, rule=RULE_2019, stall_steps=1000, min_generation_steps=1000, lifetime=0,
                w_feedback=0.0, w_progress=0.0)
    genome = e.genomes().copy()
    g.start(genome, 0)
    xy = lone_row(together=range(3))
    place_agents(e, xy)
    task = np.zeros(10, np.float32)
    task[:3] = [1, 2, 3]
    w.fitness.task.from_numpy(task)
    for step in range(2):
        g.exchange(step)
    assert g.st_n.to_numpy()[:4].tolist() == [2, 2, 2, 0]
    assert g.st_total.to_numpy()[:4].tolist() == [6, 6, 6, 0]  # 3 a step, dropped ones too
    assert int(g.st_dropped[None]) == 3 * 2  # one a step for each of the three
    ids = np.arange(3, dtype=np.int32)
    out = [np.empty((3, 2), t) for t in (np.int32, np.float32, np.int32, np.int32, np.int32)]
    n = np.empty(3, np.int32)
    g.gather_2019(ids, 3, *out, n)
    gid, fit, count, first, sender = out
    live = np.empty(10, np.float32)
    g.fitness_all(live)
    assert (count == 2).all() and (first == 0).all() and n.tolist() == [2, 2, 2]
    assert fit == pytest.approx(live[sender])
    # Agent 0's stored sender switches genome and gains fitness: its entries keep the
    # fitness stored at the last step it was met with that genome.
    who = int(sender[1, 0])
    stored = float(fit[1, 0])
    g.genome[who] = int(genome[9])
    task[who] = 40.0
    w.fitness.task.from_numpy(task)
    g.gather_2019(ids, 3, *out, n)
    assert float(out[1][1, 0]) == pytest.approx(stored) and out[0][1, 0] == genome[who]
    g.fitness_all(live)
    assert live[who] == pytest.approx(1 + 8 * 40)


def test_the_2019_storage_counts_exchanges_and_its_genomes_are_live_and_start_clears_it(ti_cpu):
    # Every step each of 3 cellmates stores the 3 of them: 9 exchanges a step. The pool keeps
    # the stored genomes (live ids), including those of senders that switched genome since;
    # a new start forgets every storage.
    e = _evo("compat.exchange_2019=true", "ge.min_generation_steps=1000", "ge.stall_steps=1000")
    g = e.geese
    genome = e.genomes().copy()
    g.start(genome, 0)
    xy = lone_row(together=range(3))
    place_agents(e, xy)
    g.exchange(0)
    g.exchange(1)
    assert int(g.exchanges[None]) == 2 * 9
    switched = genome.copy()
    switched[2] = genome[9]  # agent 2 runs another genome now; its old one is still stored
    g.genome.from_numpy(switched)
    assert set(e._live_ids().tolist()) == set(switched.tolist()) | {int(genome[2])}
    # Adopting starts the agent's storage afresh; the others keep theirs.
    g.adopt(np.array([1], np.int32), np.array([int(genome[7])], np.int32), 1, 2)
    assert g.st_n.to_numpy()[:3].tolist() == [3, 0, 3] and g.st_total.to_numpy()[:3].tolist() == [6, 0, 6]
    g.start(switched, 5)
    assert int(g.exchanges[None]) == 0 and int(g.st_dropped[None]) == 0
    assert not g.st_n.to_numpy().any() and not g.st_total.to_numpy().any()
    assert set(e._live_ids().tolist()) == set(switched.tolist())
    assert (g.gen_start.to_numpy()[:10] == 5).all() and not g.generation.to_numpy().any()


@pytest.mark.parametrize("exchange", ["repository", "storage"])
@pytest.mark.parametrize("busy", ["carrying", "delivered"])
def test_a_2019_stall_needs_an_idle_agent_and_a_full_storage_a_delivery_free_one(ti_cpu, busy, exchange):
    # geese2019 under the paper's repositories and with the 2019 storage: with nothing received,
    # an agent stalls after more than stall_steps only if idle (no load, no delivery, one cell);
    # with a repository (storage) full it breeds after more than min_generation_steps, unless it
    # has delivered.
    e = _evo(f"ge.exchange={exchange}", "ge.min_generation_steps=3", "ge.stall_steps=4")
    g, fit, s = e.geese, e.world.fitness, e.world.state
    g.start(e.genomes(), 0)
    xy = lone_row(together=range(2))  # 0 and 1 share a cell: each fills its repository (trigger 1) at once
    place_agents(e, xy)
    task = np.zeros(10, np.float32)
    carried = np.zeros(10, np.int32)
    if busy == "carrying":
        carried[[1, 5]] = 500  # P = 0.5: not idle, and a load is not a delivery (P = 2 let `P <= 1` pass)
    else:
        task[[1, 5]] = 1.0  # O = 1: not idle, and it delivered (one unit: a run with O = 3 let `O <= 1` pass)
    fit.task.from_numpy(task)
    s.agent_carried_fx.from_numpy(carried)
    flagged = []
    for step in range(6):
        fit.explore.from_numpy(np.ones(10, np.int32))
        n = g.exchange(step)
        ids, kinds = np.empty(10, np.int32), np.empty(10, np.int32)
        g.flagged_list(ids, kinds, n)
        flagged.append(dict(zip(ids[:n].tolist(), kinds[:n].tolist())))
    assert flagged[:3] == [{}, {}, {}]  # ages 1..3: not more than min_generation_steps
    full = {0: 1} if busy == "delivered" else {0: 1, 1: 1}
    assert flagged[3] == full  # age 4 > 3 with a repository full; a delivery holds agent 1 back
    # Age 5 > 4: the idle agents stall, agent 0 too (a stall is checked first); the busy ones
    # (1 and 5) do not, and agent 1 still breeds on its full repository only if it delivered nothing.
    stalled = {a: 2 for a in range(10) if a not in (1, 5)}
    assert flagged[4] == {**stalled, **({1: 1} if busy == "carrying" else {})} and flagged[5] == flagged[4]



def test_a_2019_trigger_under_repositories_breeds_in_the_step_that_fills_one(ti_cpu):
    # geese2019 under the paper's repositories with no minimum lifetime: an agent breeds in
    # the step its first genome arrives (a mutant reading `n - added` waited a step, unseen).
    e = _evo("ge.min_generation_steps=0", "ge.stall_steps=1000")
    g = e.geese
    g.start(e.genomes(), 0)
    place_agents(e, lone_row())  # everyone alone: nothing received, nobody breeds
    assert g.exchange(1) == 0
    place_agents(e, lone_row(together=range(2)))  # 0 and 1 meet: trigger 1
    n = g.exchange(2)
    ids, kinds = np.empty(10, np.int32), np.empty(10, np.int32)
    g.flagged_list(ids, kinds, n)
    assert sorted(zip(ids[:n].tolist(), kinds[:n].tolist())) == [(0, 1), (1, 1)]

@pytest.mark.parametrize("shared", ["agent 0's", "the largest id"])
def test_a_shared_genome_shows_the_fitness_of_its_last_writer(ti_cpu, shared):
    # 2019 stores references to individuals; agents that adopted one individual share the
    # object and each writes its fitness into it in agent order: others see the last writer's.
    # The shared genome is agent 0's, or the largest id that anyone runs (the last entry of
    # the sorted lookup).
    e = _evo("compat.exchange_2019=true", "ge.min_generation_steps=1000", "ge.stall_steps=1000")
    g = e.geese
    genome = e.genomes().copy()
    one = genome[0] if shared == "agent 0's" else genome.max()
    genome[[0, 1, 3, 6]] = one  # agents 0, 1, 3 and 6 (and whoever ran it) run one genome
    writer = int(np.flatnonzero(genome == one).max())
    assert writer >= 6 and int(genome[2]) != int(one)
    g.start(genome, 0)
    xy = lone_row(together=[0, 2])
    place_agents(e, xy)
    g.exchange(1)
    task = np.zeros(10, np.float32)
    task[[0, 1, 3, 6]] = [1, 2, 3, 4]
    task[writer] = 4
    e.world.fitness.task.from_numpy(task)
    ids, fit, count, valid = e._gather(np.array([2], np.int32))
    held = {int(i): f for i, f, v in zip(ids[0], fit[0], valid[0]) if v}
    assert sorted(held) == sorted({int(one), int(genome[2])})  # the entries in use, no more
    live = e.fitness()
    assert held[int(one)] == pytest.approx(live[writer])  # the highest index running it
    assert held[int(genome[2])] == pytest.approx(live[2])
    assert live[writer] == pytest.approx(1 + 8 * 4)


def test_a_2019_storage_entry_is_one_sender_with_one_genome(ti_cpu):
    # Cellmates 1 and 2 run one genome, 0 its own: agent 0 stores three entries (itself
    # included), one per (sender, genome) pair, each met once. Agent 1 then runs another
    # genome: its new pair is a fourth entry, and the old one keeps its count.
    e = _evo("compat.exchange_2019=true", "ge.min_generation_steps=1000", "ge.stall_steps=1000")
    g = e.geese
    genome = e.genomes().copy()
    genome[2] = genome[1]
    g.start(genome, 0)
    place_agents(e, lone_row(together=[0, 1, 2]))

    def entries():
        ids, fit, count, valid = e._gather(np.array([0], np.int32))
        return sorted((int(i), int(c)) for i, c, v in zip(ids[0], count[0], valid[0]) if v)

    g0, g1, g3 = int(genome[0]), int(genome[1]), int(genome[3])
    g.exchange(1)
    assert entries() == sorted([(g0, 1), (g1, 1), (g1, 1)])
    switched = genome.copy()
    switched[1] = genome[3]
    g.genome.from_numpy(switched.astype(np.int32))
    g.exchange(2)
    assert entries() == sorted([(g0, 2), (g1, 1), (g1, 2), (g3, 1)])


def test_a_stamp_shows_the_fitness_of_its_individuals_last_writer(ti_cpu):
    # The fitness a stamp carries is the shared individual's: the last agent (in agent order)
    # that runs the stamper's genome wrote it, so agent 0's stamp shows agent 6's fitness.
    e = _evo("compat.exchange_2019=true", "compat.sample_food_stamps=true",
             "ge.min_generation_steps=1000", "ge.stall_steps=1000")
    g = e.geese
    genome = e.genomes().copy()
    genome[[1, 3, 6]] = genome[0]
    g.start(genome, 0)
    e._share_writers()
    assert e.world.state.agent_writer.to_numpy()[:8].tolist() == [6, 6, 2, 6, 4, 5, 6, 7]
    task = np.zeros(10, np.float32)
    task[[0, 1, 3, 6, 2]] = [1, 2, 3, 4, 5]
    e.world.fitness.task.from_numpy(task)
    g.exchange(1)
    live = e.fitness()
    shown = e.world.state.agent_fit.to_numpy()
    assert shown[[0, 1, 3, 6]] == pytest.approx([live[6]] * 4)
    assert shown[2] == pytest.approx(live[2]) and live[6] != pytest.approx(live[0])


def test_the_2019_triggers_read_the_storage_total(ti_cpu):
    # trigger = 10 agents / 10 = 1 stored genome; breed once more than 5 steps passed and
    # nothing was delivered; stall after 50 steps with nothing gained.
    e = _evo("compat.exchange_2019=true", "ge.min_generation_steps=5", "ge.stall_steps=50")
    g = e.geese
    g.start(e.genomes(), 0)
    xy = lone_row(together=range(2))
    place_agents(e, xy)
    for step in range(0, 5):
        assert g.exchange(step) == 0  # age 1..5: not more than 5 steps yet
    assert g.exchange(5) == 2  # age 6 > 5, storage 12 >= 1
    kinds = np.empty(2, np.int32)
    flagged = np.empty(2, np.int32)
    g.flagged_list(flagged, kinds, 2)
    assert sorted(flagged.tolist()) == [0, 1] and kinds.tolist() == [1, 1]


@pytest.mark.parametrize("exchange", ["repository", "storage"])
def test_a_2019_stall_comes_after_more_than_stall_steps(ti_cpu, exchange):
    # sf/agent.py: `timestamp` is 1 in a generation's first step and an agent that gained
    # nothing stalls once `timestamp > 100`: here, with stall_steps 5, in its 6th step and not
    # in its 5th. Both exchanges (the geese2019 preset's repositories, the 2019 storage) use the
    # same boundary. Lone agents store nothing, so only the stall can flag them. The generation
    # starts at step 100, so the age is counted from its start (a mutant adding the start survived).
    e = _evo(f"ge.exchange={exchange}", "ge.min_generation_steps=1000", "ge.stall_steps=5")
    g, fit = e.geese, e.world.fitness
    g.start(e.genomes(), 100)
    place_agents(e, lone_row())
    explore = np.array([1, 2, 1, 1, 3, 1, 1, 1, 1, 1], np.int32)  # 1 and 4 explored: not idle
    for step in range(100, 105):
        fit.explore.from_numpy(explore)
        assert g.exchange(step) == 0, f"flagged at age {step - 99}, not more than 5"
    fit.explore.from_numpy(explore)
    n = g.exchange(105)
    ids, kinds = np.empty(10, np.int32), np.empty(10, np.int32)
    g.flagged_list(ids, kinds, n)
    assert sorted(ids[:n].tolist()) == [0, 2, 3, 5, 6, 7, 8, 9] and set(kinds[:n].tolist()) == {2}


def test_sampling_ranks_the_stamped_phenotypes_with_the_agents(ti_cpu):
    e = _evo("compat.sample_food_stamps=true", "sampling.fraction=0.3")
    s = e.world.state
    ids = e.genomes()
    fit = e.fitness()  # all 1.0: the stamps decide
    # Three items stamped by hand: a genome no agent runs now (fitness 9), agent 4's (fitness
    # 5: its phenotype keeps the stamp's value, not its agent's 1.0), and one at fitness 3.
    extra, _ = e._store_genomes(*e._random_genomes(1)[:2])
    stamps = {0: (int(extra[0]), 9.0), 1: (int(ids[4]), 5.0), 2: (int(ids[6]), 3.0)}
    g = s.item_stamp_genome.to_numpy()
    f = s.item_stamp_fit.to_numpy()
    for i, (gid, fv) in stamps.items():
        g[i], f[i] = gid, fv
    s.item_stamp_genome.from_numpy(g)
    s.item_stamp_fit.from_numpy(f)
    (got,) = e.sample()
    assert got["fitness"] == [9.0, 5.0, 3.0]  # ceil(0.3 x 10) = 3 best
    assert got["genomes"] == [e.pool.genome(stamps[i][0]) for i in range(3)]
    assert fit.max() == 1.0


def test_adoption_2019_copies_a_fit_stored_genome(ti_cpu):
    # A stored genome whose sender's fitness (40) is above any child's diversity x 25 (< 25)
    # is adopted unchanged (COMPAT2019.md 3).
    e = _evo("compat.adoption_2019=true", "compat.exchange_2019=true", "ge.min_generation_steps=1",
             "ge.stall_steps=1000")
    g = e.geese
    g.start(e.genomes(), 0)
    xy = lone_row(together=range(2))
    place_agents(e, xy)
    before = e.genomes().copy()
    e.world.fitness.task.from_numpy(np.array([0, 5, 0, 0, 0, 0, 0, 0, 0, 0], np.float32))  # agent 1: 8 x 5 = 40
    g.exchange(1)
    e.world.fitness.task.fill(0.0)
    e.world.fitness.task[1] = 5.0
    assert g.exchange(2) == 1  # agent 0 breeds; agent 1 delivered, so it does not
    e._genetic_step(1)
    assert e.genomes()[0] == before[1] and e.genomes()[1] == before[1]


# -- 9. the hand-coded baseline's 2019 world ----------------------------------------------------


def test_the_2019_handcoded_world_has_four_sites_and_food_at_the_first(ti_cpu):
    from gebt.config import config_from_dict
    from gebt.experiments.protocol import handcoded_test_config
    from gebt.sim.world import World

    cfg = config_from_dict({"task": "foraging"}, ["compat.handcoded_world_2019=true", "test.agents=20"])
    assert handcoded_test_config(config_from_dict({"task": "foraging"})).world.sites == cfg.world.sites
    hc = handcoded_test_config(cfg)
    assert [d.position for d in hc.world.sites] == [(-35, -35), (45, -45), (-20, -25), (20, -25)]
    w = World(hc, runs=[0])
    items = w.items_numpy()
    assert np.all(items["x"] == -35) and np.all(items["y"] == -35) and len(items["x"]) == 20


# -- all together: deterministic -----------------------------------------------------------------


def _run(threads, binning, *overrides):
    proc = subprocess.run([sys.executable, str(HERE / "_evolution_run.py"), str(threads), binning, *overrides],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_every_switch_on_is_deterministic_on_1_and_2_threads():
    """... and the one-thread run is bounds-checked (Taichi's debug mode): no kernel of the
    compat paths (task credit as a state, the 2019 exchange, ...) reads or writes outside a
    field, which a release build would let through as a neighbour's memory."""
    on = ["preset=geese2019-exact", "world.size=[60,60]"]
    one = _run("1d", "atomic", *on)
    two = _run(2, "arena", *on)
    assert one["genetic_steps"] > 10
    assert one == two


def test_simulate_tests_the_handcoded_tree_in_the_2019_world(ti_cpu, capsys):
    from gebt.cli import main

    args = ["simulate", "configs/foraging.yaml", "--bt", "handcoded", "--runs", "2", "--steps", "300", "--json",
            "--set", "test.agents=30"]
    assert main(args) == 0
    clean = json.loads(capsys.readouterr().out)
    assert main(args + ["--set", "compat.handcoded_world_2019=true"]) == 0
    old = json.loads(capsys.readouterr().out)
    # The same seeds, another world: the food is 49.5 units from the hub instead of 42.4.
    assert [r["final_score"] for r in clean["runs"]] != [r["final_score"] for r in old["runs"]]
