"""Claims -> grants by the deterministic priority, heavy-object motion, credit, isolation."""

import math

import numpy as np
import pytest
from _worlds import ARENA1, DEBRIS, FOOD, HEAVY, ITEMS1, F, S, fresh_lab, probe, put_agent, put_item, resolve, settle

from gebt.kernels import rng


@pytest.fixture
def w(ti_cpu):
    return fresh_lab()


def priority(w, a, step):
    """The claim priority, computed independently on the host (docs/WORLD.md)."""
    A = w.dims.agents_per_arena
    arena = a // A
    seed = int(w.arena_seeds[arena])
    off = int(rng.hash5_np(seed, 0, step, 0, rng.PURPOSE_PRIORITY)) % A
    return (a % A + off) % A


def test_contested_item_goes_to_the_lowest_priority(w):
    put_item(w, FOOD[0], -15, 15)
    agents = [0, 3, 5, 6]
    for a in agents:
        put_agent(w, a, -14, 14)
    settle(w)
    for step in (0, 1, 2, 3):
        assert probe(w, agents, "CompositeSingleCarry", "Food", step) == [S] * 4  # every claim is made
        resolve(w, step)
        holders = [a for a in agents if int(w.state.agent_ncarry[a]) == 1]
        expected = min(agents, key=lambda a: priority(w, a, step))
        assert holders == [expected] and int(w.state.item_carrier[FOOD[0]]) == expected
        losers = [a for a in agents if a != expected]
        assert all(int(w.state.agent_carried_fx[a]) == 0 for a in losers)
        assert w.invariants.check() == []
        # Put it back for the next round.
        probe(w, [expected], "CompositeDrop", "Food", step)
        resolve(w, step)
        settle(w)
    # The rotation changes the winner from step to step.
    winners = {min(agents, key=lambda a: priority(w, a, s)) for s in range(20)}
    assert len(winners) > 1


def test_many_claimants_many_items_no_duplicates(w):
    for i in FOOD + DEBRIS:
        put_item(w, i, 5, -15)
    for a in range(8):
        put_agent(w, a, 5, -15)
    settle(w)
    for step in range(6):
        probe(w, range(8), "CompositeSingleCarry", "Debris", step)
        resolve(w, step)
        assert w.invariants.check() == []
    carriers = w.state.item_carrier.to_numpy()[DEBRIS]
    assert (carriers >= 0).all()  # 4 debris, 8 agents, 6 rounds: all taken
    slots = w.state.agent_carry.to_numpy()[:8]
    held = [(a, i) for a in range(8) for i in slots[a, : int(w.state.agent_ncarry[a])]]
    assert sorted(i for _, i in held) == sorted(DEBRIS)  # each item held by exactly one agent
    assert all(carriers[DEBRIS.index(i)] == a for a, i in held)


def test_claims_never_cross_arenas(w):
    put_item(w, FOOD[0], -15, 15)
    put_agent(w, ARENA1, -15, 15)  # arena 1 agent where arena 0's food lies
    put_item(w, ITEMS1 + FOOD[0], 15, -5)
    put_agent(w, 0, 15, -5)  # arena 0 agent where arena 1's food lies
    settle(w)
    assert probe(w, [0, ARENA1], "CompositeSingleCarry", "Food") == [F, F]


def test_a_lone_agent_cannot_move_a_heavy_object(w):
    put_item(w, HEAVY[0], -5, 15)
    put_agent(w, 0, -5, 15, hx=0.0, hy=-1.0)
    settle(w)
    probe(w, [0], "CompositeMultipleCarry", "Food")
    for step in range(5):
        resolve(w, step)
        probe(w, [0], "MoveTowards", "Hub", step + 1)  # steers only
    assert (float(w.state.item_x[HEAVY[0]]), float(w.state.item_y[HEAVY[0]])) == (-5.0, 15.0)
    assert (float(w.state.agent_x[0]), float(w.state.agent_y[0])) == (-5.0, 15.0)


def test_heavy_object_moves_along_the_mean_heading(w):
    put_item(w, HEAVY[1], -5, 15)
    h = math.sqrt(0.5)
    put_agent(w, 0, -5, 15, hx=1.0, hy=0.0)
    put_agent(w, 1, -5, 15, hx=h, hy=h)
    put_agent(w, 2, -5, 15, hx=0.0, hy=-1.0)
    settle(w)
    assert probe(w, [0, 1, 2], "CompositeMultipleCarry", "Food") == [S, S, S]
    resolve(w)
    # Direction of the summed unit vectors, speed 3 * 10 / (12 + 3 * 5).
    vx, vy = 1 + h, h - 1
    n = math.hypot(vx, vy)
    speed = 30 / 27
    expect = (-5 + speed * vx / n, 15 + speed * vy / n)
    got = (float(w.state.item_x[HEAVY[1]]), float(w.state.item_y[HEAVY[1]]))
    assert got == pytest.approx(expect, abs=1e-4)
    for a in (0, 1, 2):
        assert (float(w.state.agent_x[a]), float(w.state.agent_y[a])) == got
    assert w.invariants.check() == []


def test_transport_credit_goes_to_every_attached_agent_once(w):
    put_item(w, HEAVY[0], -1, 5)
    put_agent(w, 0, -1, 5)
    put_agent(w, 1, -1, 5)
    settle(w)
    probe(w, [0, 1], "CompositeMultipleCarry", "Food")
    step = 0
    while float(w.state.item_x[HEAVY[0]]) < 0 and step < 20:
        probe(w, [0, 1], "MoveTowards", "Hub", step)
        resolve(w, step)
        step += 1
    task = w.fitness.task.to_numpy()
    assert task[0] == task[1] == 12.0 and task[2] == 0.0
    for _ in range(5):
        probe(w, [0, 1], "MoveTowards", "Hub", step)
        resolve(w, step)
        step += 1
    assert w.fitness.task.to_numpy()[0] == 12.0  # delivered once
    assert w.fitness_numpy()[2][0] == pytest.approx(6.0)  # half of 12


def test_cue_contention_one_cue_per_cell(w):
    from gebt.kernels.world_state import MEM_OBSTACLES, MEM_SITES

    for a in (0, 1, 2):
        w.state.agent_memory[a, MEM_SITES] = 1
        w.state.agent_memory[a, MEM_OBSTACLES] = 2
        put_agent(w, a, 15 + a * 0.5, 15)
    settle(w)
    assert probe(w, [0, 1], "CompositeDropCue", "Sites") == [S, S]
    assert probe(w, [2], "CompositeDropCue", "Obstacles") == [S]
    resolve(w, 4)
    winner = min((0, 1, 2), key=lambda a: priority(w, a, 4))
    cell = int(w.field.agent_cell[0])
    assert int(w.field.cell_cue[cell]) == (2 if winner == 2 else 1)
    assert float(w.field.cell_cue_x[cell]) == pytest.approx(15 + winner * 0.5)


def test_prospective_is_the_weight_carried_now(w):
    put_item(w, DEBRIS[0], 15, -5)
    put_item(w, DEBRIS[1], 15, -5)
    put_agent(w, 4, 15, -5)
    settle(w)
    probe(w, [4], "CompositeSingleCarry", "Debris")
    probe(w, [4], "CompositeSingleCarry", "Debris")
    resolve(w)
    assert w.fitness_numpy()[2][4] == pytest.approx(4.0)
    probe(w, [4], "CompositeDrop", "Debris", 1)
    resolve(w, 1)
    assert w.fitness_numpy()[2][4] == pytest.approx(2.0)


def test_exploration_counts_distinct_cells_and_resets_per_agent(w):
    put_agent(w, 0, -25, 5, hx=1.0, hy=0.0)
    put_agent(w, 1, -25, 5, hx=1.0, hy=0.0)
    settle(w)
    w.fitness.reset_all()
    for step in range(10):
        probe(w, [0], "MoveAway", "Sites", step)  # no site remembered: fails, no move
        resolve(w, step)
    assert w.fitness.explore.to_numpy()[0] == 1  # cell (0, 3), counted once
    w.state.agent_memory[0, 1] = 1  # the site at (-25, -25): away is due north along x = -25
    for step in range(10, 40):
        probe(w, [0], "MoveAway", "Sites", step)
        resolve(w, step)
    # Cells (0, 3), (0, 4), (0, 5); at the border it is put back inside, it never leaves x = -25.
    assert w.fitness.explore.to_numpy()[0] == 3
    assert float(w.state.agent_y[0]) >= 20
    w.fitness.reset(np.array([0]))  # a new generation starts in the cell it stands in
    assert w.fitness.explore.to_numpy()[0] == 1 and w.fitness.explore.to_numpy()[1] == 1
    w.state.agent_memory[0, 1] = -1
    resolve(w, 40)
    assert w.fitness.explore.to_numpy()[0] == 1
    put_agent(w, 0, -25, -5)  # back into cell (0, 2), visited before the reset: counted again
    for step in range(41, 46):
        resolve(w, step)
    assert w.fitness.explore.to_numpy()[0] == 2


def test_split_claims_an_agent_wins_one_of_two_same_tick_claims_and_loses_the_other(w):
    # Agent 0 claims two debris in one tick; agent 1 claims the one agent 0 claimed *first*
    # and has the lower priority. Agent 0 must lose its first claim and keep the second: its
    # carry slots shift when the lost one is removed, which must not skip the won one.
    a, b = 0, 1
    pair = DEBRIS[:2]
    for step in range(64):
        w = fresh_lab()
        for i in pair:
            put_item(w, i, 15, -5)
        put_agent(w, a, 15, -5)
        put_agent(w, b, 15, -5)
        settle(w)
        assert probe(w, [a], "CompositeSingleCarry", "Debris", step) == [S]
        assert probe(w, [a], "CompositeSingleCarry", "Debris", step) == [S]
        assert probe(w, [b], "CompositeSingleCarry", "Debris", step) == [S]
        first, second = (int(w.state.agent_carry[a, k]) for k in (0, 1))
        if int(w.state.agent_carry[b, 0]) == first and priority(w, b, step) < priority(w, a, step):
            break
    else:
        pytest.fail("no step in 0..63 sets up the split")
    resolve(w, step)
    assert int(w.state.agent_ncarry[a]) == 1 and int(w.state.agent_carry[a, 0]) == second
    assert int(w.state.item_carrier[second]) == a and int(w.state.item_carrier[first]) == b
    assert int(w.state.agent_ncarry[b]) == 1 and int(w.state.agent_carry[b, 0]) == first
    assert int(w.state.agent_carried_fx[a]) == int(w.state.agent_carried_fx[b]) == 2000
    assert int(w.state.agent_pending[a]) == 0
    assert w.invariants.check() == []


def _heavy_world(weight):
    from gebt.config import config_from_dict
    from gebt.sim.world import World

    return World(config_from_dict({"task": "transport", "world": {
        "size": [60, 60], "hubs": [{"position": [0, 0], "radius": 10}], "sites": [{"position": [-20, -20], "radius": 10}],
        "items": [{"type": "food", "count": 1, "weight": weight, "placement": "site", "spread": 0}]},
        "agents": {"count": 2}}), runs=[0])


@pytest.mark.parametrize("weight, moves", [(20, True), (21, False)])
def test_a_heavy_object_moves_once_joint_capacity_reaches_its_weight(ti_cpu, weight, moves):
    # docs/MODEL.md §4: it moves when the attached agents' capacity (2 x 10) reaches its weight.
    w = _heavy_world(weight)
    for a in (0, 1):
        put_agent(w, a, -20, -20, hx=1.0, hy=0.0)
    settle(w)
    assert probe(w, [0, 1], "CompositeMultipleCarry", "Food") == [S, S]
    resolve(w)
    x = float(w.state.item_x[0])
    assert (x > -20) == moves and w.invariants.check() == []
    if moves:
        assert x == pytest.approx(-20 + 20 / (weight + 10), abs=1e-5)


def _pulled_apart():
    """The heavy world (weight 20) with agents 0 and 1 attached to the item, heading +x and -x."""
    w = _heavy_world(20)
    put_agent(w, 0, -20, -20, hx=1.0, hy=0.0)
    put_agent(w, 1, -20, -20, hx=-1.0, hy=0.0)
    settle(w)
    probe(w, [0, 1], "CompositeMultipleCarry", "Food")
    return w


def test_opposite_pulls_cancel_and_the_object_stays(ti_cpu):
    w = _pulled_apart()
    resolve(w)
    assert (float(w.state.item_x[0]), float(w.state.item_y[0])) == (-20.0, -20.0)
    assert all(math.isfinite(float(w.state.agent_x[a])) for a in (0, 1)) and w.invariants.check() == []


def test_a_lost_claim_leaves_no_stale_slot(ti_cpu):
    # An agent that fills every carry slot by claims and loses the last one: the slot is
    # emptied (the invariant "carrier" checks the slots beyond the count).
    w = fresh_lab()
    s = w.state
    C = w.dims.max_carry
    for i in DEBRIS:
        put_item(w, i, 15, -5)
    put_agent(w, 0, 15, -5)
    put_agent(w, 1, 15, -5)
    settle(w)
    for step in range(64):
        w = fresh_lab()
        for i in DEBRIS:
            put_item(w, i, 15, -5)
        put_agent(w, 0, 15, -5)
        put_agent(w, 1, 15, -5)
        settle(w)
        for _ in range(C):
            probe(w, [0], "CompositeSingleCarry", "Debris", step)
        last = int(s.agent_carry[0, int(s.agent_ncarry[0]) - 1])
        probe(w, [1], "CompositeSingleCarry", "Debris", step)
        if int(s.agent_carry[1, 0]) == last and priority(w, 1, step) < priority(w, 0, step):
            break
    else:
        pytest.fail("no step sets it up")
    n_before = int(s.agent_ncarry[0])
    resolve(w, step)
    assert int(s.agent_ncarry[0]) == n_before - 1 and int(s.agent_carry[0, n_before - 1]) == -1
    assert w.invariants.check() == []


def test_the_smallest_mean_pull_moves_the_object_at_full_speed_along_it(ti_cpu):
    # docs/MODEL.md §4: the mean heading gives the direction only; the speed depends on the
    # number attached. Two opposite pulls cancel exactly in the fixed-point sums (headings x
    # 65536); one unit more along +y (1/65536 of a heading) leaves a mean pull of length 1.
    w = _pulled_apart()
    w.state.acc_sin[0] = 1
    resolve(w)
    assert float(w.state.item_x[0]) == -20.0
    assert float(w.state.item_y[0]) == pytest.approx(-20 + 20 / (20 + 10), abs=1e-5)
    assert int(w.state.acc_sin[0]) == 0 and w.invariants.check() == []
    # The sums start from zero again: the same two opposite pulls next step leave it there.
    y = float(w.state.item_y[0])
    probe(w, [0, 1], "CompositeMultipleCarry", "Food", step=1)
    resolve(w, 1)
    assert (float(w.state.item_x[0]), float(w.state.item_y[0])) == (-20.0, y)
