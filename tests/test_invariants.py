"""World invariants: they hold over busy runs, and each check catches its violation."""

import numpy as np
import pytest
from _worlds import (
    DEBRIS,
    FOOD,
    HEAVY,
    F,
    S,
    fresh_lab,
    lab_world,
    probe,
    put_agent,
    put_item,
    resolve,
    settle,
    stress_trees,
)

from gebt.kernels import bytecode as bc
from gebt.sim.world import InvariantError


@pytest.fixture
def w(ti_cpu):
    return fresh_lab()


def test_invariants_hold_every_step_of_a_busy_run(ti_cpu):
    w = lab_world()
    w.place()
    w.set_trees(stress_trees())
    total = w.state.arena_total_fx.to_numpy().copy()
    w.debug = True  # checks after every step; raises on the first violation
    try:
        w.step(300)
    finally:
        w.debug = False
    assert np.array_equal(w.state.arena_total_fx.to_numpy(), total)
    # The run did something: items moved, were carried, heavy items were attached to.
    items = w.items_numpy()
    assert (w.state.agent_ncarry.to_numpy() > 0).any() or (items["carrier"] >= 0).any() or (items["credited"] > 0).any()
    assert (w.programs.status.to_numpy() != bc.INVALID).all()  # every agent's tree was ticked


def _violations(w):
    return {name for name, count, first in w.invariants.check()}


def test_a_clean_world_passes(w):
    assert _violations(w) == set()


def test_agent_outside_the_world(w):
    w.state.agent_x[3] = 31.0
    assert _violations(w) == {"agent_outside"}
    with pytest.raises(InvariantError, match="agent_outside"):
        w.check_invariants()


def test_item_outside_the_world(w):
    w.state.item_y[FOOD[2]] = -30.5
    assert _violations(w) == {"item_outside"}


def test_an_item_carried_by_two_agents(w):
    put_item(w, FOOD[0], -15, -15)
    put_agent(w, 0, -15, -15)
    settle(w)
    assert probe(w, [0], "CompositeSingleCarry", "Food") == [S]
    resolve(w)
    assert _violations(w) == set()
    # A second agent lists the same item.
    w.state.agent_carry[1, 0] = FOOD[0]
    w.state.agent_ncarry[1] = 1
    w.state.agent_carried_fx[1] = 5000
    assert "carrier" in _violations(w)


def test_a_lost_item(w):
    w.state.item_carrier[FOOD[1]] = 4  # claims a carrier that does not list it
    assert "carrier" in _violations(w)


def test_carried_weight_and_capacity(w):
    put_item(w, DEBRIS[0], 15, 15)
    put_agent(w, 2, 15, 15)
    settle(w)
    probe(w, [2], "CompositeSingleCarry", "Debris")
    resolve(w)
    w.state.agent_carried_fx[2] = 1000
    assert _violations(w) == {"carried_weight"}


def test_attachment_count_and_position(w):
    w.state.item_attached[HEAVY[0]] = 2
    assert _violations(w) == {"attachment"}
    w.state.item_attached[HEAVY[0]] = 0
    w.state.agent_attached[0] = FOOD[0]  # not a heavy item
    assert "attachment" in _violations(w)


def test_attached_agent_away_from_its_item(w):
    put_item(w, HEAVY[1], -15, -15)
    put_agent(w, 0, -15, -15)
    settle(w)
    probe(w, [0], "CompositeMultipleCarry", "Food")
    resolve(w)
    assert _violations(w) == set()
    w.state.agent_x[0] = -14.0
    assert _violations(w) == {"position"}


def test_pending_claim_and_weight_total(w):
    w.state.agent_pending[5] = 1
    w.state.item_weight_fx[DEBRIS[3]] = 2500
    assert {"pending", "weight_total"} <= _violations(w)
    assert F != S
