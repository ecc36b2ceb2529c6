"""fitness.delivery: net (kernels/fitness.py ``enters_goal``, ``take_out``): O is the agent's net
change to the weight in goal. Every entry of an item into its goal credits the agent that put
it there; every pick-up of an item lying in its goal (every push of a heavy item out of it)
debits the agent that took it. The paper's O (``first``) credits an item once, the first time
it reaches its goal, and never debits. Worked by hand in the lab world (tests/_worlds.py: hub
at (0, 0) radius 10, which covers the cell [0, 10) x [0, 10), food weight 5, heavy food weight 12, debris weight 2 with a boundary of
20 around the hub, agent capacity 10)."""

import numpy as np
import pytest
import yaml
from _worlds import (
    DEBRIS,
    FOOD,
    HEAVY,
    attach_heavy,
    drop_food,
    fresh_lab,
    op_of,
    pick_food,
    probe,
    push_home,
    put_agent,
    put_item,
    resolve,
    settle,
)

from gebt.config import config_from_dict
from gebt.errors import GebtError
from tests._tiny import tiny


@pytest.mark.parametrize("delivery", ["first", "net"])
def test_food_carried_out_of_the_hub_costs_its_taker_only_under_net(ti_cpu, delivery):
    w = fresh_lab(fitness__delivery=delivery)
    assert w.dims.net_delivery == (delivery == "net")
    net = delivery == "net"
    pick_food(w, 0, FOOD[0], -15.0, 0.0)
    assert op_of(w, 0) == (0.0, 5.0)  # picked up outside the hub: nothing taken out
    drop_food(w, 0, 0.0, 0.0, 1)
    assert op_of(w, 0) == (5.0, 0.0)  # delivered: both credit it
    # Picked up again in the hub, by the same agent: net takes the weight back at once.
    pick_food(w, 0, FOOD[0], 0.0, 0.0, step=2)
    assert op_of(w, 0) == ((0.0 if net else 5.0), 5.0)
    drop_food(w, 0, -20.0, 0.0, 3)  # and dropped outside: nothing more either way
    assert op_of(w, 0) == ((0.0 if net else 5.0), 0.0)
    # Brought back in: a second credit under net only.
    pick_food(w, 0, FOOD[0], -20.0, 0.0, step=4)
    drop_food(w, 0, 5.0, 0.0, 5)
    assert op_of(w, 0) == (5.0, 0.0)
    assert int(w.state.item_credited[FOOD[0]]) == 1
    # Another agent takes it out: the debit is the taker's, the credit stays the deliverer's.
    pick_food(w, 1, FOOD[0], 5.0, 0.0, step=6)
    assert op_of(w, 1) == ((-5.0 if net else 0.0), 5.0)
    assert op_of(w, 0) == (5.0, 0.0)


def test_food_placed_in_the_hub_costs_whoever_picks_it_up(ti_cpu):
    w = fresh_lab(fitness__delivery="net")
    put_item(w, FOOD[0], 3.0, 0.0)  # in the hub where placed
    settle(w)
    w.fitness.mark_initial_credit()
    pick_food(w, 0, FOOD[0], 3.0, 0.0)
    assert op_of(w, 0) == (-5.0, 5.0)
    drop_food(w, 0, 7.0, 2.0, 1)  # put back in the hub: even
    assert op_of(w, 0) == (0.0, 0.0)


def test_debris_taken_back_inside_the_boundary_costs_its_taker(ti_cpu):
    w = fresh_lab(fitness__delivery="net")
    d = DEBRIS[0]
    put_item(w, d, -25.0, 0.0)  # 25 from the hub: beyond the boundary of 20, in its goal
    put_agent(w, 0, -25.0, 0.0)
    settle(w)
    probe(w, [0], "CompositeSingleCarry", "Debris")
    resolve(w, 0)
    assert int(w.state.item_carrier[d]) == 0
    assert op_of(w, 0) == (-2.0, 2.0)
    put_agent(w, 0, -10.0, 0.0)  # dropped inside the boundary: stays taken
    settle(w)
    probe(w, [0], "CompositeDrop", "Debris", step=1)
    resolve(w, 1)
    assert op_of(w, 0) == (-2.0, 0.0)


def test_with_own_credit_a_taker_pays_whichever_genome_it_runs(ti_cpu):
    w = fresh_lab(fitness__delivery="net", fitness__credit="own")
    pick_food(w, 0, FOOD[0], -15.0, 0.0)
    w.fitness.reset(np.array([0], np.int32))  # a new genome inherits the load
    drop_food(w, 0, 0.0, 0.0, 1)
    assert op_of(w, 0) == (0.0, 0.0)  # delivered, credited to nobody
    assert int(w.state.item_credited[FOOD[0]]) == 1
    pick_food(w, 0, FOOD[0], 0.0, 0.0, step=2)  # taken out by the current genome: it pays
    assert op_of(w, 0) == (-5.0, 5.0)


@pytest.mark.parametrize("delivery", ["first", "net"])
def test_a_heavy_item_pushed_out_of_the_hub_costs_every_pusher_under_net(ti_cpu, delivery):
    w = fresh_lab(fitness__delivery=delivery)
    net = delivery == "net"
    i = HEAVY[0]
    attach_heavy(w, [0, 1], i, -14.0, 0.0)
    step = push_home(w, [0, 1], i)
    assert int(w.state.item_credited[i]) == 1
    assert [op_of(w, a)[0] for a in (0, 1)] == [12.0, 12.0]
    # Pushed 30 steps away from the hub (0.9 a step: far out of it), then 40 back into it.
    for _ in range(30):
        probe(w, [0, 1], "MoveAway", "Hub", step=step)
        resolve(w, step)
        step += 1
    assert np.hypot(float(w.state.item_x[i]), float(w.state.item_y[i])) > 20.0
    assert [op_of(w, a)[0] for a in (0, 1)] == ([0.0, 0.0] if net else [12.0, 12.0])
    for _ in range(40):
        probe(w, [0, 1], "MoveTowards", "Hub", step=step)
        resolve(w, step)
        step += 1
    assert 0.0 <= float(w.state.item_x[i]) < 10.0 and 0.0 <= float(w.state.item_y[i]) < 10.0
    assert [op_of(w, a)[0] for a in (0, 1)] == [12.0, 12.0]


def test_the_delivery_key_is_checked_and_refused_with_the_2019_state_credit():
    with pytest.raises(GebtError, match="fitness.delivery"):
        config_from_dict(yaml.safe_load(tiny()), ["fitness.delivery=all"])
    with pytest.raises(GebtError, match="fitness.delivery 'net'.*compat.task_credit_state"):
        config_from_dict(yaml.safe_load(tiny()), ["fitness.delivery=net", "compat.task_credit_state=true"])
