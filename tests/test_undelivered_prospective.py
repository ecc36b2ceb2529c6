"""fitness.prospective: undelivered (kernels/fitness.py ``undelivered``): P counts only loads
that never reached their goal. Food picked up inside a hub after it was delivered there (or
placed there) earns its carrier no P, wherever the carrier then takes it; the paper's P
(``carried``) pays for it. Worked by hand in the lab world (tests/_worlds.py: hub at (0, 0)
radius 10, food weight 5, heavy food weight 12, agent capacity 10)."""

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
    push_home,
    put_agent,
    put_item,
    settle,
)

from gebt.config import config_from_dict
from gebt.errors import GebtError
from tests._tiny import tiny


@pytest.mark.parametrize("prospective", ["carried", "undelivered"])
def test_food_taken_out_of_the_hub_again_earns_p_only_under_the_paper_s_p(ti_cpu, prospective):
    w = fresh_lab(fitness__prospective=prospective)
    assert w.dims.prospective_undelivered == (prospective == "undelivered")
    paper = prospective == "carried"
    pick_food(w, 0, FOOD[0], -15.0, 0.0)
    assert op_of(w, 0) == (0.0, 5.0)  # on its way: P counts it either way
    drop_food(w, 0, 0.0, 0.0, 1)
    assert int(w.state.item_credited[FOOD[0]]) == 1 and op_of(w, 0) == (5.0, 0.0)
    # Picked up again in the hub and carried out of it: P under the paper's rule only.
    pick_food(w, 0, FOOD[0], 0.0, 0.0, step=2)
    assert op_of(w, 0)[1] == (5.0 if paper else 0.0)
    put_agent(w, 0, -20.0, 0.0)
    settle(w)
    assert op_of(w, 0)[1] == (5.0 if paper else 0.0)
    # Another agent picks up food never delivered: P counts it in both.
    pick_food(w, 1, FOOD[1], 15.0, 5.0, step=3)
    assert op_of(w, 1)[1] == 5.0
    # The carried-out item dropped outside and brought back: never a second O.
    drop_food(w, 0, -20.0, 0.0, 4)
    pick_food(w, 0, FOOD[0], -20.0, 0.0, step=5)
    assert op_of(w, 0)[1] == (5.0 if paper else 0.0)
    drop_food(w, 0, 0.0, 0.0, 6)
    assert op_of(w, 0) == (5.0, 0.0)


def test_food_placed_in_the_hub_earns_no_p(ti_cpu):
    w = fresh_lab(fitness__prospective="undelivered", agents__capacity="11")  # room for two
    put_item(w, FOOD[0], 3.0, 0.0)  # in the hub where placed: in goal from the start
    put_item(w, FOOD[1], -15.0, 0.0)
    settle(w)
    w.fitness.mark_initial_credit()
    assert [int(w.state.item_credited[i]) for i in FOOD[:2]] == [1, 0]
    pick_food(w, 0, FOOD[0], 3.0, 0.0)
    assert op_of(w, 0)[1] == 0.0
    pick_food(w, 0, FOOD[1], -15.0, 0.0, step=1)  # a second load, this one never delivered
    assert int(w.state.agent_ncarry[0]) == 2 and op_of(w, 0)[1] == 5.0


def test_with_own_credit_both_conditions_hold(ti_cpu):
    w = fresh_lab(fitness__prospective="undelivered", fitness__credit="own")
    pick_food(w, 0, FOOD[0], -15.0, 0.0)
    w.fitness.reset(np.array([0], np.int32))  # an earlier genome's load, never delivered
    assert op_of(w, 0)[1] == 0.0
    drop_food(w, 0, 0.0, 0.0, 1)
    pick_food(w, 0, FOOD[0], 0.0, 0.0, step=2)  # its own load now, but delivered before
    assert op_of(w, 0)[1] == 0.0
    pick_food(w, 1, FOOD[1], -15.0, 0.0, step=3)  # its own, never delivered
    assert op_of(w, 1)[1] == 5.0


def test_a_delivered_heavy_item_earns_the_agents_attached_to_it_no_p(ti_cpu):
    w = fresh_lab(fitness__prospective="undelivered")
    i = HEAVY[0]
    attach_heavy(w, [0, 1], i, -14.0, 0.0)
    assert [op_of(w, a)[1] for a in (0, 1)] == [6.0, 6.0]
    push_home(w, [0, 1], i)
    assert int(w.state.item_credited[i]) == 1  # pushed into the hub
    assert [int(w.state.agent_attached[a]) for a in (0, 1)] == [i, i]  # still attached
    assert [op_of(w, a) for a in (0, 1)] == [(12.0, 0.0), (12.0, 0.0)]


def test_the_prospective_key_is_checked():
    with pytest.raises(GebtError, match="fitness.prospective"):
        config_from_dict(yaml.safe_load(tiny()), ["fitness.prospective=all"])
