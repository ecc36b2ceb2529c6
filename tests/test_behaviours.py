"""Every behaviour of docs/MODEL.md §4: a small world, the leaf's status and its effect.

Leaves are run through ``Behaviours.probe`` (one parallel launch over the chosen agents), and
claims are resolved by ``Resolver.post_step``, as in a real step.
"""

import math

import numpy as np
import pytest
from _worlds import (
    AGENT_PARK,
    ARENA1,
    DEBRIS,
    FOOD,
    HEAVY,
    HUB,
    ITEM_PARK,
    ITEMS1,
    OBSTACLE,
    SITE,
    F,
    S,
    fresh_lab,
    probe,
    put_agent,
    put_item,
    resolve,
    settle,
)

from gebt.kernels.world_state import MEM_HUB, MEM_OBSTACLES, MEM_SITES


@pytest.fixture
def w(ti_cpu):
    return fresh_lab()


def pos(w, a):
    return float(w.state.agent_x[a]), float(w.state.agent_y[a])


def memory(w, a):
    return [int(w.state.agent_memory[a, k]) for k in range(3)]


def forget(w, a):
    for k in range(3):
        w.state.agent_memory[a, k] = -1


def carry(w, a, i, step=0):
    """Agent a picks item i (alone in the cell with it) and the claim is granted."""
    x, y = float(w.state.item_x[i]), float(w.state.item_y[i])
    put_agent(w, a, x, y)
    settle(w)
    assert probe(w, [a], "CompositeSingleCarry", "Food" if int(w.state.item_type[i]) == 4 else "Debris", step) == [S]
    resolve(w, step)
    assert int(w.state.item_carrier[i]) == a


# ---- conditions ---------------------------------------------------------------------------


def test_neighbour_objects_static_types_and_memory(w):
    forget(w, 0)
    put_agent(w, 0, 5, 5)  # hub cell
    put_agent(w, 1, -24, -26)  # site cell
    put_agent(w, 2, 19, -5)  # obstacle block (cell 4, 2)? no: y=-5 is cell 2, outside
    put_agent(w, 3, 11, -11)  # obstacle block cell (4, 1)
    settle(w)
    assert probe(w, [0, 1, 2, 3], "NeighbourObjects", "Hub") == [S, F, F, F]
    assert memory(w, 0)[MEM_HUB] == HUB
    assert probe(w, [0, 1, 2, 3], "NeighbourObjects", "Sites") == [F, S, F, F]
    assert memory(w, 1)[MEM_SITES] == SITE
    assert probe(w, [0, 1, 2, 3], "NeighbourObjects", "Obstacles") == [F, F, F, S]
    assert memory(w, 3)[MEM_OBSTACLES] == OBSTACLE and memory(w, 2)[MEM_OBSTACLES] == -1


def test_neighbour_objects_items_only_when_lying(w):
    put_item(w, FOOD[0], -5, 15)
    put_item(w, DEBRIS[0], 15, 15)
    put_agent(w, 0, -4, 14)
    put_agent(w, 1, 14, 14)
    settle(w)
    assert probe(w, [0, 1], "NeighbourObjects", "Food") == [S, F]
    assert probe(w, [0, 1], "NeighbourObjects", "Debris") == [F, S]
    carry(w, 0, FOOD[0])
    put_agent(w, 2, -4, 14)  # next to agent 0, which now carries the food
    settle(w)
    assert probe(w, [2], "NeighbourObjects", "Food") == [F]


def test_neighbour_objects_without_argument(w):
    put_agent(w, 0, -15, 15)
    settle(w)
    assert probe(w, [0], "NeighbourObjects") == [F]  # alone: only itself
    put_agent(w, 1, -14, 16)
    settle(w)
    assert probe(w, [0, 1], "NeighbourObjects") == [S, S]
    put_agent(w, 1, *AGENT_PARK)
    put_item(w, DEBRIS[1], -12, 12)
    settle(w)
    assert probe(w, [0], "NeighbourObjects") == [S]
    forget(w, 2)
    put_agent(w, 2, 26, -20)  # obstacle cell (5, 1): stores every static type sensed
    settle(w)
    assert probe(w, [2], "NeighbourObjects") == [S]
    assert memory(w, 2) == [-1, -1, OBSTACLE]


def test_neighbour_objects_sees_nothing_of_another_arena(w):
    put_item(w, ITEMS1 + FOOD[0], -5, 15)  # arena 1's food
    put_agent(w, ARENA1, -4, 14)  # arena 1's agent
    put_agent(w, 0, -4, 14)  # arena 0's agent at the same coordinates
    settle(w)
    assert probe(w, [0, ARENA1], "NeighbourObjects", "Food") == [F, S]
    assert probe(w, [0], "NeighbourObjects") == [F]


def test_is_dropable(w):
    put_agent(w, 0, 5, 5)
    put_agent(w, 1, -25, -25)
    put_agent(w, 2, 20, -20)
    settle(w)
    assert probe(w, [0, 1, 2], "IsDropable", "Hub") == [S, F, F]
    assert probe(w, [0, 1, 2], "IsDropable", "Sites") == [F, F, F]  # sites never accept drops
    assert probe(w, [0, 1, 2], "IsDropable", "Obstacles") == [F, F, S]


def test_is_visited_before(w):
    assert probe(w, [0], "IsVisitedBefore", "Hub") == [S]  # known from the start
    assert probe(w, [0], "IsVisitedBefore", "Sites") == [F]
    put_agent(w, 0, -25, -25)
    settle(w)
    probe(w, [0], "NeighbourObjects", "Sites")
    assert probe(w, [0], "IsVisitedBefore", "Sites") == [S]
    assert probe(w, [0], "IsVisitedBefore", "Obstacles") == [F]


def test_is_carrying(w):
    assert probe(w, [0], "IsCarrying", "Food") == [F]
    put_item(w, FOOD[1], -15, -5)
    carry(w, 0, FOOD[1])
    assert probe(w, [0], "IsCarrying", "Food") == [S]
    assert probe(w, [0], "IsCarrying", "Debris") == [F]


def test_is_in_partial_attached(w):
    put_item(w, HEAVY[0], -15, -5)
    put_agent(w, 0, -15, -5)
    settle(w)
    assert probe(w, [0], "IsInPartialAttached", "Food") == [F]
    assert probe(w, [0], "CompositeMultipleCarry", "Food") == [S]
    assert probe(w, [0], "IsInPartialAttached", "Food") == [S]  # own state changes at once
    assert probe(w, [0], "IsInPartialAttached", "Debris") == [F]


def test_betr_constraints_and_the_dummy_postcondition(w):
    # IsCarryable X: what CompositeSingleCarry X would find (a free sensed X that fits the
    # remaining capacity), without claiming it. CanMove and DummyNode succeed.
    s = w.state
    put_agent(w, 0, -15, -15)
    put_agent(w, 1, -15, -5)
    settle(w)
    assert probe(w, [0, 1], "CanMove") == [S, S] and probe(w, [0, 1], "DummyNode") == [S, S]
    assert probe(w, [0], "IsCarryable", "Food") == [F]  # nothing there
    put_item(w, HEAVY[0], -15, -15)  # 12 > capacity 10: never alone
    settle(w)
    assert probe(w, [0], "IsCarryable", "Food") == [F]
    put_item(w, FOOD[0], -15, -15)
    settle(w)
    assert probe(w, [0], "IsCarryable", "Food") == [S] and probe(w, [0], "IsCarryable", "Debris") == [F]
    assert int(s.agent_ncarry[0]) == 0 and int(s.agent_nclaims[0]) == 0  # nothing claimed
    assert probe(w, [0], "CompositeSingleCarry", "Food") == [S]
    assert probe(w, [0], "IsCarryable", "Food") == [F]  # and the rest does not fit
    resolve(w)
    # Carrying 5 of 10: a second food (5) does not fit (5 > 5 is false), a debris (2) does.
    put_item(w, FOOD[1], -15, -15)
    put_item(w, DEBRIS[0], -15, -15)
    settle(w)
    assert probe(w, [0], "IsCarryable", "Food") == [F] and probe(w, [0], "IsCarryable", "Debris") == [S]
    # Attached to a heavy item: nothing is carryable.
    put_item(w, HEAVY[1], -15, -5)
    put_item(w, FOOD[2], -15, -5)
    settle(w)
    assert probe(w, [1], "IsCarryable", "Food") == [S]
    assert probe(w, [1], "CompositeMultipleCarry", "Food") == [S]
    assert probe(w, [1], "IsCarryable", "Food") == [F]
    # An item the agent has just claimed (2 of its 10) is not carryable for it again.
    put_agent(w, 2, 15, 15)
    put_item(w, DEBRIS[1], 15, 15)
    settle(w)
    assert probe(w, [2], "IsCarryable", "Debris") == [S]
    assert probe(w, [2], "CompositeSingleCarry", "Debris") == [S]
    assert probe(w, [2], "IsCarryable", "Debris") == [F]


# ---- actions ------------------------------------------------------------------------------


def test_move_towards_heads_for_the_anchor_and_steps_by_force_over_weight(w):
    put_agent(w, 0, -15, 5)
    settle(w)
    assert probe(w, [0], "MoveTowards", "Hub") == [S]
    x, y = pos(w, 0)
    # Toward the hub's anchor (5, 5), the centre of the cell holding its centre: 2 units.
    assert x == pytest.approx(-13.0, abs=1e-5) and y == pytest.approx(5.0, abs=1e-5)
    assert probe(w, [0], "MoveTowards", "Sites") == [F]  # not remembered: no move
    assert pos(w, 0) == (x, y)
    # Carrying one food (weight 5): force 10 / (5 + 5) = 1 unit per move.
    put_item(w, FOOD[2], -13, 5)
    carry(w, 0, FOOD[2])
    probe(w, [0], "MoveTowards", "Hub")
    assert pos(w, 0)[0] == pytest.approx(-12.0, abs=1e-5)


def test_ppa_moves_succeed_without_moving_where_the_object_is_sensed(ti_cpu):
    # BeTr-GEESE's MoveTowards / MoveAway (world.ppa_moves): the postcondition "already
    # there" (NeighbourObjects X) first; as released, MoveAway has the same one.
    w = fresh_lab(world__ppa_moves="true")
    put_agent(w, 0, 5, 5)  # in the hub's cell: the hub is sensed
    put_agent(w, 1, -15, 5)  # next to it: not sensed, remembered (home hub)
    put_agent(w, 2, -25, -25)  # at the site, which it does not remember yet
    settle(w)
    assert probe(w, [0, 1], "MoveTowards", "Hub") == [S, S]
    assert pos(w, 0) == (5.0, 5.0)
    x, y = pos(w, 1)
    assert x == pytest.approx(-13.0, abs=1e-5) and y == pytest.approx(5.0, abs=1e-5)  # moved as before
    assert probe(w, [0], "MoveAway", "Hub") == [S] and pos(w, 0) == (5.0, 5.0)
    assert probe(w, [1], "MoveAway", "Hub") == [S] and pos(w, 1)[0] == pytest.approx(-15.0, abs=1e-5)
    # Sensing it is what a NeighbourObjects would do: the site goes into memory, no move.
    assert memory(w, 2)[MEM_SITES] == -1
    assert probe(w, [2], "MoveTowards", "Sites") == [S] and pos(w, 2) == (-25.0, -25.0)
    assert memory(w, 2)[MEM_SITES] == SITE
    # Not sensed and not remembered: fails, as the paper's MoveTowards.
    put_agent(w, 3, -25, 25)
    settle(w)
    assert probe(w, [3], "MoveTowards", "Sites") == [F] and pos(w, 3) == (-25.0, 25.0)


TRAP = "[{position: [-5, 25], radius: 3}]"  # cell (2, 5): x in [-10, 0), y in [20, 30)


def _towards_obstacle(w, a, moves):
    """Agent a, remembering the obstacle (cells x 4..5, y 0..1), heads for it from (15, -5)
    ``moves`` times: (statuses, positions, headings) after each move."""
    w.state.agent_memory[a, MEM_OBSTACLES] = OBSTACLE
    put_agent(w, a, 15, -5)
    settle(w)
    out = []
    for step in range(moves):
        st = probe(w, [a], "MoveTowards", "Obstacles", step)
        out.append((st[0], pos(w, a), (float(w.state.agent_hx[a]), float(w.state.agent_hy[a]))))
    return out


def test_a_solid_obstacle_is_not_entered_and_a_trap_catches_for_good(ti_cpu):
    # world.solid_obstacles: a move that would end in another cell an obstacle covers does not
    # happen; world.traps: a move into a trap's cell catches the agent (CanMove fails, no move).
    free = _towards_obstacle(fresh_lab(), 0, 6)
    assert free[-1][1][1] < -10  # without solid obstacles it walks in
    w = fresh_lab(world__solid_obstacles="true", world__traps=TRAP)
    moves = _towards_obstacle(w, 0, 6)
    ys = [m[1][1] for m in moves]
    assert all(m[0] == S for m in moves) and ys[1] < -8 and min(ys) > -10  # moved, then stopped at the edge
    assert moves[-1][1] == moves[2][1]
    # A trap: Explore east from cell (1, 5) into cell (2, 5).
    put_agent(w, 1, -13, 25)
    settle(w)
    assert probe(w, [1, 2], "CanMove") == [S, S]
    for step in range(2):
        assert probe(w, [1], "Explore", step=step) == [S]
    x, y = pos(w, 1)
    assert -10 <= x < 0 and 20 <= y < 30
    assert probe(w, [1, 2], "CanMove") == [F, S]
    for step in range(2, 5):
        probe(w, [1], "Explore", step=step)
        probe(w, [1], "MoveTowards", "Hub", step=step)
    assert pos(w, 1) == (x, y)
    # The same Explores without the trap walk on.
    free = fresh_lab()
    put_agent(free, 1, -13, 25)
    settle(free)
    for step in range(5):
        probe(free, [1], "Explore", step=step)
    assert pos(free, 1)[0] > x + 4


def test_ppa_moves_steer_around_solid_obstacles_and_traps(ti_cpu):
    # With ppa_moves, BeTr-GEESE's MoveTowards / Explore turn parallel to the edge of a
    # blocked cell ahead and move on; a caught agent's moves fail (their CanMove).
    w = fresh_lab(world__ppa_moves="true", world__solid_obstacles="true", world__traps=TRAP)
    moves = _towards_obstacle(w, 0, 6)
    assert all(m[0] == S for m in moves) and min(m[1][1] for m in moves) > -10
    # Blocked from the third move on, it turns east along the edge each time: +2 (its step) in x.
    assert moves[1][2] != (1.0, 0.0) and all(m[2] == (1.0, 0.0) for m in moves[2:])
    for k in range(2, 6):
        assert moves[k][1] == pytest.approx((moves[k - 1][1][0] + 2.0, moves[k - 1][1][1]), abs=1e-5)
    # MoveAway Hub from (12, -5) runs into the obstacle's top edge: it turns east along it.
    put_agent(w, 3, 12, -5)
    settle(w)
    away = []
    for step in range(6):
        assert probe(w, [3], "MoveAway", "Hub", step) == [S]
        away.append((pos(w, 3), (float(w.state.agent_hx[3]), float(w.state.agent_hy[3]))))
    assert min(p[1] for p, _ in away) > -10
    turned = [k for k in range(1, 6) if away[k][1] == (1.0, 0.0)]
    assert turned and all(away[k][0] == pytest.approx((away[k - 1][0][0] + 2.0, away[k - 1][0][1]), abs=1e-5)
                          for k in turned)
    # Explore toward the trap turns along the cell edge instead of stepping in.
    put_agent(w, 1, -13, 25)
    settle(w)
    for step in range(2):
        assert probe(w, [1], "Explore", step=step) == [S]
    x, y = pos(w, 1)
    hx, hy = float(w.state.agent_hx[1]), float(w.state.agent_hy[1])
    assert x < -10 and hx == 0.0 and abs(hy) == 1.0 and abs(y - 25) > 1.9
    assert probe(w, [1], "CanMove") == [S]
    # An agent standing in the trap is caught: its moves fail and it stays.
    put_agent(w, 2, -5, 25)
    settle(w)
    assert probe(w, [2], "Explore") == [F] and probe(w, [2], "MoveTowards", "Hub") == [F]
    assert probe(w, [2], "CanMove") == [F] and pos(w, 2) == (-5.0, 25.0)


def test_paper_moves_move_even_where_the_object_is_sensed(w):
    put_agent(w, 1, 2, 5)  # in the hub's cell, west of its anchor (5, 5)
    settle(w)
    assert probe(w, [1], "NeighbourObjects", "Hub") == [S]
    assert probe(w, [1], "MoveTowards", "Hub") == [S]
    assert pos(w, 1)[0] == pytest.approx(4.0, abs=1e-5)


def test_agents_reach_the_hub_cell_from_any_direction(w):
    # Heading for the hub's exact centre (0, 0), a cell corner, would oscillate outside its
    # cell for agents coming from the north-west or south-east; the anchor brings them in.
    starts = [(-25, 25), (25, -5), (-25, -25), (15, 25)]
    for a, (x, y) in enumerate(starts):
        put_agent(w, a, x, y)
    settle(w)
    for step in range(40):
        probe(w, range(4), "MoveTowards", "Hub", step)
    settle(w)
    assert probe(w, range(4), "NeighbourObjects", "Hub") == [S] * 4


def test_move_away(w):
    put_agent(w, 0, -15, 5)
    settle(w)
    assert probe(w, [0], "MoveAway", "Hub") == [S]
    assert pos(w, 0) == pytest.approx((-17.0, 5.0), abs=1e-5)
    assert probe(w, [0], "MoveAway", "Obstacles") == [F]


def test_a_move_out_of_the_world_is_put_back_and_turned(w):
    put_agent(w, 0, 29.5, 0, hx=1.0, hy=0.0)
    settle(w)
    probe(w, [0], "MoveAway", "Sites")  # nothing remembered: no move
    w.state.agent_memory[0, MEM_SITES] = SITE
    probe(w, [0], "MoveAway", "Sites")
    x, y = pos(w, 0)
    assert x == pytest.approx(28.0) and -30 <= y < 30
    assert float(w.state.agent_hx[0]) < 0  # turned by pi: now heading back inside


def test_explore_random_walk(w):
    put_agent(w, 0, 0.5, 0.5, hx=1.0, hy=0.0)
    put_agent(w, 1, 0.5, 0.5, hx=1.0, hy=0.0)
    settle(w)
    assert probe(w, [0, 1], "Explore", step=3) == [S, S]
    for a in (0, 1):
        x, y = pos(w, a)
        assert math.hypot(x - 0.5, y - 0.5) == pytest.approx(2.0, abs=1e-5)
        hx, hy = float(w.state.agent_hx[a]), float(w.state.agent_hy[a])
        assert math.hypot(hx, hy) == pytest.approx(1.0, abs=1e-5)
        assert abs(math.atan2(hy, hx)) < 0.6  # normal(0, 0.1): far below 6 sigma
    assert pos(w, 0) != pos(w, 1)  # different agents, different draws
    # The turning angles over many steps have the standard deviation 0.1.
    angles = []
    for step in range(200):
        put_agent(w, 2, 0.5, 0.5)
        probe(w, [2], "Explore", step=step, ordinal=1)
        angles.append(math.atan2(float(w.state.agent_hy[2]), float(w.state.agent_hx[2])))
    assert 0.08 < np.std(angles) < 0.12 and abs(np.mean(angles)) < 0.03


def test_single_carry_and_capacity(w):
    put_agent(w, 0, -15, -15)
    settle(w)
    assert probe(w, [0], "CompositeSingleCarry", "Food") == [F]  # nothing there
    for i in DEBRIS + [FOOD[0], HEAVY[0]]:
        put_item(w, i, -15, -15)
    settle(w)
    assert probe(w, [0], "CompositeSingleCarry", "Food") == [S]
    assert probe(w, [0], "IsCarrying", "Food") == [S]  # at once, before resolution
    resolve(w)
    assert int(w.state.item_carrier[FOOD[0]]) == 0 and int(w.state.item_carrier[HEAVY[0]]) == -1
    # 10 capacity - 5 carried: a 2-unit debris fits (5 > 2) twice, a third does not (1 < 2).
    assert probe(w, [0], "CompositeSingleCarry", "Debris") == [S]
    assert probe(w, [0], "CompositeSingleCarry", "Debris") == [S]  # a different one
    assert probe(w, [0], "CompositeSingleCarry", "Debris") == [F]
    resolve(w)
    assert int(w.state.agent_ncarry[0]) == 3 and int(w.state.agent_carried_fx[0]) == 9000
    carried = {i for i in DEBRIS if int(w.state.item_carrier[i]) == 0}
    assert len(carried) == 2
    # Debris alone: four at a time (10 > 2, 8 > 2, 6 > 2, 4 > 2, but not 2 > 2).
    for i in DEBRIS:
        put_item(w, i, 15, 15)
    w.state.item_carrier.fill(-1)
    for k in range(w.state.MAXC):
        w.state.agent_carry[1, k] = -1
    put_agent(w, 1, 15, 15)
    w.state.agent_ncarry[0] = 0
    w.state.agent_carried_fx[0] = 0
    settle(w)
    got = [probe(w, [1], "CompositeSingleCarry", "Debris")[0] for _ in range(5)]
    assert got == [S, S, S, S, F]


def test_drop_where_the_agent_stands_and_task_credit(w):
    weights = w.state.item_weight.to_numpy()[: w.dims.items_per_arena]
    share = 100.0 * float(weights[FOOD[3]]) / float(weights.sum())  # of arena 0's item weight
    assert w.delivered()[0] == 0.0
    put_item(w, FOOD[3], -15, 5)
    carry(w, 0, FOOD[3])
    assert probe(w, [0], "CompositeDrop", "Debris") == [F]
    put_agent(w, 0, 6, 4)  # in the hub cell
    assert probe(w, [0], "CompositeDrop", "Food") == [S]
    assert probe(w, [0], "IsCarrying", "Food") == [F]
    assert probe(w, [0], "CompositeDrop", "Food") == [F]  # carries none now
    resolve(w)
    assert int(w.state.item_carrier[FOOD[3]]) == -1
    assert (float(w.state.item_x[FOOD[3]]), float(w.state.item_y[FOOD[3]])) == (6.0, 4.0)
    assert float(w.fitness.task[0]) == 5.0  # food delivered to the hub
    assert w.delivered()[0] == pytest.approx(share) and share > 0
    # Picking it up again and dropping it in the hub again earns nothing: credited once.
    carry(w, 0, FOOD[3], step=1)
    assert probe(w, [0], "CompositeDrop", "Food", step=1) == [S]
    resolve(w, 1)
    assert float(w.fitness.task[0]) == 5.0
    # Carried out of the hub again, it leaves the task score but stays delivered.
    in_hub = w.scores()[0]
    carry(w, 0, FOOD[3], step=2)
    put_agent(w, 0, -15, 5)
    settle(w)
    assert w.scores()[0] == pytest.approx(in_hub - share)
    assert w.delivered()[0] == pytest.approx(share)


def test_drop_debris_beyond_the_boundary_credits_maintenance(w):
    put_item(w, DEBRIS[0], 3, 3)
    carry(w, 1, DEBRIS[0])
    put_agent(w, 1, 18, 0)  # 18 from the hub centre: inside the boundary (20)
    probe(w, [1], "CompositeDrop", "Debris")
    resolve(w)
    assert float(w.fitness.task[1]) == 0.0
    carry(w, 1, DEBRIS[0], step=1)
    put_agent(w, 1, 21, 3)
    probe(w, [1], "CompositeDrop", "Debris", step=1)
    resolve(w, 1)
    assert float(w.fitness.task[1]) == 2.0


def test_multiple_carry_and_drop_partial(w):
    put_item(w, HEAVY[0], -15, -5)
    put_item(w, FOOD[0], -15, -5)
    put_agent(w, 0, -15, -5)
    put_agent(w, 1, -14, -6)
    settle(w)
    assert probe(w, [0], "CompositeMultipleCarry", "Debris") == [F]
    assert probe(w, [0, 1], "CompositeMultipleCarry", "Food") == [S, S]
    assert [int(w.state.agent_attached[a]) for a in (0, 1)] == [HEAVY[0]] * 2  # never the light food
    assert probe(w, [0], "CompositeMultipleCarry", "Food") == [S]  # succeeds while attached
    assert probe(w, [0], "CompositeSingleCarry", "Food") == [F]  # an attached agent carries nothing else
    resolve(w)
    assert int(w.state.item_attached[HEAVY[0]]) == 2
    # Two agents (joint capacity 20 >= 12) move it along their heading (+x) by
    # 2 * 10 / (12 + 2 * 5), and stay with it.
    x, y = float(w.state.item_x[HEAVY[0]]), float(w.state.item_y[HEAVY[0]])
    assert (x, y) == pytest.approx((-15 + 20 / 22, -5.0), abs=1e-5)
    assert pos(w, 0) == (x, y) and pos(w, 1) == (x, y)
    assert probe(w, [0], "CompositeDropPartial", "Debris") == [F]
    assert probe(w, [0], "CompositeDropPartial", "Food") == [S]
    assert probe(w, [0], "IsInPartialAttached", "Food") == [F]
    assert probe(w, [0], "CompositeDropPartial", "Food") == [F]
    resolve(w, 1)
    assert int(w.state.item_attached[HEAVY[0]]) == 1
    # One agent alone cannot move it, and detaching left it where it was.
    assert (float(w.state.item_x[HEAVY[0]]), float(w.state.item_y[HEAVY[0]])) == (x, y)


def test_multiple_carry_joins_the_object_that_needs_helpers(w):
    put_item(w, HEAVY[0], -15, -5)
    put_item(w, HEAVY[1], -15, -5)
    for a in range(4):
        put_agent(w, a, -15, -5)
    settle(w)
    probe(w, [0], "CompositeMultipleCarry", "Food")
    resolve(w)
    first = int(w.state.agent_attached[0])
    probe(w, [1], "CompositeMultipleCarry", "Food", step=1)  # joins the partly attached one
    resolve(w, 1)
    assert int(w.state.agent_attached[1]) == first
    probe(w, [2], "CompositeMultipleCarry", "Food", step=2)  # that one can move: the other
    resolve(w, 2)
    assert int(w.state.agent_attached[2]) == ({HEAVY[0], HEAVY[1]} - {first}).pop()


def test_drop_cue_and_pick_cue(w):
    put_agent(w, 0, -25, -25)  # at the site
    put_agent(w, 1, 15, -15)
    settle(w)
    assert probe(w, [1], "CompositeDropCue", "Sites") == [F]  # no site remembered
    probe(w, [0], "NeighbourObjects", "Sites")
    put_agent(w, 0, 14, -14)
    assert probe(w, [0], "CompositeDropCue", "Sites") == [S]
    assert probe(w, [0], "CompositeDropCue", "Sites") == [F]  # one cue claim per tick
    resolve(w)
    assert int(w.field.cell_cue[w.field.agent_cell[0]]) == SITE
    assert probe(w, [0], "CompositeDropCue", "Sites", step=1) == [F]  # a cue is sensed here
    assert probe(w, [0], "NeighbourObjects", "Cue", step=1) == [S]
    assert probe(w, [1], "IsVisitedBefore", "Sites") == [F]
    put_agent(w, 1, 19, -19)
    assert probe(w, [1], "CompositePickCue", "Cue") == [S]
    assert memory(w, 1)[MEM_SITES] == SITE
    hx, hy = float(w.state.agent_hx[1]), float(w.state.agent_hy[1])
    assert (hx, hy) == pytest.approx((-5 / math.hypot(5, 5), 5 / math.hypot(5, 5)), abs=1e-6)
    put_agent(w, 2, 5, 15)
    settle(w)
    assert probe(w, [2], "CompositePickCue", "Cue") == [F]


def test_send_and_receive_signal(w):
    put_agent(w, 0, -25, -25)
    settle(w)
    assert probe(w, [0], "CompositeSendSignal", "Sites") == [F]  # nothing to send
    probe(w, [0], "NeighbourObjects", "Sites")
    put_agent(w, 0, 15, 15)
    put_agent(w, 1, 16, 14)
    settle(w)
    assert probe(w, [0], "CompositeSendSignal", "Sites") == [S]
    assert probe(w, [1], "CompositeReceiveSignal", "Signal") == [F]  # published at resolve
    resolve(w)
    assert int(w.state.agent_signal[0]) == SITE
    assert probe(w, [0], "CompositeSendSignal", "Hub", step=1) == [F]  # already broadcasting
    assert probe(w, [0, 1], "NeighbourObjects", "Signal", step=1) == [F, S]  # not its own
    assert probe(w, [1], "CompositeReceiveSignal", "Signal", step=1) == [S]
    assert memory(w, 1)[MEM_SITES] == SITE
    assert probe(w, [0], "CompositeReceiveSignal", "Signal", step=1) == [F]
    # The signal moves with its agent.
    put_agent(w, 0, -15, 15)
    put_agent(w, 2, -16, 16)
    settle(w)
    assert probe(w, [2], "CompositeReceiveSignal", "Signal", step=2) == [S]
    assert probe(w, [1], "NeighbourObjects", "Signal", step=2) == [F]


def test_every_behaviour_has_a_test():
    from gebt.kernels.bytecode import BEHAVIOURS

    text = open(__file__).read()
    assert all(f'"{name}"' in text for name in BEHAVIOURS)
    assert ITEM_PARK != AGENT_PARK


def test_claim_cancel_claim_in_one_tick(w):
    # A tree may claim, drop (cancel) and claim again within one tick: the claims stay bounded
    # and the item ends with one holder.
    put_item(w, FOOD[5], -15, -15)
    put_agent(w, 0, -15, -15)
    put_agent(w, 1, -15, -15)
    settle(w)
    for _ in range(4):
        assert probe(w, [0], "CompositeSingleCarry", "Food") == [S]
        assert probe(w, [0], "CompositeDrop", "Food") == [S]  # cancels the claim
    assert probe(w, [0], "CompositeSingleCarry", "Food") == [F]  # this tick's claims are used up
    assert probe(w, [1], "CompositeSingleCarry", "Food") == [S]
    resolve(w)
    assert int(w.state.item_carrier[FOOD[5]]) in (-1, 1)
    assert int(w.state.agent_ncarry[0]) == 0
    assert w.invariants.check() == []
