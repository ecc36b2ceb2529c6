"""fitness.credit: own (kernels/fitness.py): O, P and G credit an agent only for loads its current
genome picked up or attached to. A load picked up under an earlier genome (before the agent's
last adoption, ``fitness.reset``) earns the new genome nothing, and the item stays credited
once. Worked by hand in the lab world (tests/_worlds.py: hub at (0, 0) radius 10, food weight
5, heavy food weight 12, agent capacity 10)."""

import numpy as np
import pytest
import yaml
from _worlds import (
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

OWN = {"fitness__credit": "own"}


@pytest.mark.parametrize("credit", ["all", "own"])
def test_food_picked_up_by_an_earlier_genome_earns_the_new_one_nothing(ti_cpu, credit):
    w = fresh_lab(fitness__credit=credit)
    assert w.dims.own_credit == (credit == "own")
    pick_food(w, 0, FOOD[0], -15.0, 0.0)
    assert op_of(w, 0) == (0.0, 5.0)  # carried by the genome that picked it up: P counts it
    w.fitness.reset(np.array([0], np.int32))  # agent 0 adopts another genome, still carrying
    assert op_of(w, 0)[1] == (5.0 if credit == "all" else 0.0)
    drop_food(w, 0, 0.0, 0.0, 1)
    assert int(w.state.item_credited[FOOD[0]]) == 1  # credited once either way
    assert op_of(w, 0) == ((5.0 if credit == "all" else 0.0), 0.0)
    # Picked up again from the hub by the same (new) genome and dropped again: never twice.
    pick_food(w, 0, FOOD[0], 0.0, 0.0, step=2)
    assert op_of(w, 0)[1] == 5.0
    drop_food(w, 0, 0.0, 0.0, 3)
    assert op_of(w, 0)[0] == (5.0 if credit == "all" else 0.0)
    # A delivery from pick-up to drop within one generation earns its weight.
    pick_food(w, 1, FOOD[1], -15.0, 5.0, step=4)
    drop_food(w, 1, 0.0, 0.0, 5)
    assert op_of(w, 1) == (5.0, 0.0)


def test_a_second_load_of_the_new_genome_counts_and_the_inherited_one_does_not(ti_cpu):
    w = fresh_lab(agents__capacity="11", **OWN)  # room for two food items (weight 5)
    pick_food(w, 0, FOOD[0], -15.0, 0.0)
    w.fitness.reset(np.array([0], np.int32))
    w.fitness.reset(np.array([0], np.int32))  # two adoptions: the count is not a flag
    pick_food(w, 0, FOOD[1], -15.0, 0.0, step=1)
    assert int(w.state.agent_ncarry[0]) == 2 and op_of(w, 0)[1] == 5.0
    # The inherited load is in slot 0, the own one in slot 1: dropping the own one first.
    drop_food(w, 0, 0.0, 0.0, 2)
    assert [int(w.state.item_credited[i]) for i in FOOD[:2]] == [0, 1] and op_of(w, 0) == (5.0, 0.0)
    drop_food(w, 0, 0.0, 0.0, 3)
    assert int(w.state.item_credited[FOOD[0]]) == 1 and op_of(w, 0) == (5.0, 0.0)


def test_progress_with_food_an_earlier_genome_picked_up_earns_nothing(ti_cpu):
    w = fresh_lab(fitness__progress_weight="1", **OWN)
    put_item(w, FOOD[0], -25.0, 0.0)  # each 15 from the hub's edge
    put_item(w, FOOD[1], 0.0, -25.0)
    settle(w)
    w.fitness.mark_initial_credit()  # each item's way to its goal, from where it lies
    pick_food(w, 0, FOOD[0], -25.0, 0.0)
    pick_food(w, 1, FOOD[1], 0.0, -25.0)
    w.fitness.reset(np.array([0], np.int32))
    put_agent(w, 0, -20.0, 0.0)
    put_agent(w, 1, 0.0, -20.0)
    resolve(w, 1)
    g = w.fitness.progress_fx.to_numpy()
    assert g[0] == 0 and g[1] == round(5 * 5 / 15 * 1000)  # agent 1's own load: 5 of its 15


def test_a_heavy_item_credits_only_the_agents_that_attached_in_this_generation(ti_cpu):
    w = fresh_lab(fitness__progress_weight="1", **OWN)
    i = HEAVY[0]
    attach_heavy(w, [0, 1], i, -14.0, 0.0)
    assert [int(w.state.agent_attached[a]) for a in (0, 1)] == [i, i]
    assert [op_of(w, a)[1] for a in (0, 1)] == [6.0, 6.0]
    w.fitness.reset(np.array([0], np.int32))  # agent 0's new genome did not attach
    assert [op_of(w, a)[1] for a in (0, 1)] == [0.0, 6.0]
    step = push_home(w, [0, 1], i)
    assert int(w.state.item_credited[i]) == 1  # pushed into the hub
    assert [op_of(w, a)[0] for a in (0, 1)] == [0.0, 12.0]
    g = w.fitness.progress_fx.to_numpy()
    assert g[0] == 0 and g[1] > 0
    # Attaching again under the new genome makes the load its own.
    probe(w, [0], "CompositeDropPartial", "Food", step=step)
    probe(w, [0], "CompositeMultipleCarry", "Food", step=step)
    resolve(w, step)
    assert op_of(w, 0)[1] == 6.0


def test_own_credit_needs_the_paper_s_o():
    with pytest.raises(GebtError, match="task_credit_state"):
        config_from_dict(yaml.safe_load(tiny()), ["fitness.credit=own", "compat.task_credit_state=true"])
    with pytest.raises(GebtError, match="fitness.credit"):
        config_from_dict(yaml.safe_load(tiny()), ["fitness.credit=mine"])
