"""Progress along the delivery chain, G (fitness.progress_weight; kernels/fitness.py): each item's
weight x the share of its way to its goal covered for the first time, credited to whoever moves
it, with exact expectations worked out by hand in the lab world (tests/_worlds.py: hub at (0, 0)
radius 10, debris boundary 20 around it)."""

import math

import numpy as np
import pytest
from _worlds import DEBRIS, FOOD, HEAVY, fresh_lab, probe, put_agent, put_item, resolve, settle

ON = {"fitness__progress_weight": "1"}


def _lab():
    w = fresh_lab(**ON)
    assert w.dims.progress
    return w


def _start(w, items):
    """Items ``{i: (x, y)}`` placed, their way to the goal measured from there."""
    for i, (x, y) in items.items():
        put_item(w, i, x, y)
    settle(w)
    w.fitness.mark_initial_credit()


def _g(w, a):
    return int(w.fitness.progress_fx[a])


def _walk(w, a, x, y, step):
    put_agent(w, a, x, y)
    resolve(w, step)


def test_a_carried_food_earns_its_weight_once_over_its_way_to_the_hub(ti_cpu):
    w = _lab()
    i = FOOD[0]  # weight 5
    _start(w, {i: (-25.0, 0.0)})  # 25 from the hub's centre: 15 from its edge
    assert float(w.fitness.item_way[i]) == pytest.approx(15.0)
    put_agent(w, 0, -25.0, 0.0)
    settle(w)
    probe(w, [0], "CompositeSingleCarry", "Food")
    resolve(w, 0)
    assert int(w.state.item_carrier[i]) == 0 and _g(w, 0) == 0  # picked up where it lay: no progress yet
    _walk(w, 0, -20.0, 0.0, 1)  # 5 of 15 covered: 5 x 5/15 x 1000
    assert _g(w, 0) == round(5 * 5 / 15 * 1000) == 1667
    _walk(w, 0, -28.0, 0.0, 2)  # back out, then in again to the best distance: nothing new
    _walk(w, 0, -20.0, 0.0, 3)
    assert _g(w, 0) == 1667
    _walk(w, 0, -8.0, 0.0, 4)  # inside the hub: the remaining 10 of 15
    assert _g(w, 0) == 1667 + round(5 * 10 / 15 * 1000) == 5000  # its whole weight in milli-units
    _walk(w, 0, 0.0, 0.0, 5)  # nothing is left of its way
    assert _g(w, 0) == 5000
    others = w.fitness.progress_fx.to_numpy()[1:]
    assert not others.any()


def test_an_item_is_credited_once_across_carriers_and_its_debris_goal_is_the_boundary(ti_cpu):
    w = _lab()
    i = DEBRIS[0]  # weight 2, home hub 0: the goal lies beyond 20 from (0, 0)
    _start(w, {i: (0.0, 5.0)})
    assert float(w.fitness.item_way[i]) == pytest.approx(15.0)
    put_agent(w, 1, 0.0, 5.0)
    settle(w)
    probe(w, [1], "CompositeSingleCarry", "Debris")
    resolve(w, 0)
    assert int(w.state.item_carrier[i]) == 1
    _walk(w, 1, 0.0, 11.0, 1)  # 6 of 15
    assert _g(w, 1) == round(2 * 6 / 15 * 1000) == 800
    # Another agent takes it over at a worse distance: it earns only what is new.
    w.state.item_carrier[i] = 2
    w.state.agent_carried_fx[1], w.state.agent_carried_fx[2] = 0, 2000
    _walk(w, 2, 0.0, 8.0, 2)
    assert _g(w, 2) == 0
    _walk(w, 2, 0.0, 14.0, 3)  # best 9 left -> 6 left: 3 of 15
    assert (_g(w, 1), _g(w, 2)) == (800, round(2 * 3 / 15 * 1000)) == (800, 400)
    _walk(w, 2, 0.0, 30.0, 4)  # beyond the boundary: the last 6 of 15, and no more past it
    assert _g(w, 1) + _g(w, 2) == 2000
    # A generation's reset clears the agent's G, not the item's best distance.
    w.fitness.reset(np.array([2], np.int32))
    assert _g(w, 2) == 0 and float(w.fitness.item_best[i]) == 0.0


def test_a_pushed_heavy_item_splits_its_gain_among_the_attached_agents(ti_cpu):
    w = _lab()
    i = HEAVY[0]  # weight 12: two agents (capacity 10 each) move it
    _start(w, {i: (-25.0, -25.0)})
    way = math.hypot(-25.0, -25.0) - 10.0
    assert float(w.fitness.item_way[i]) == pytest.approx(way, rel=1e-6)
    for a in (0, 1):
        put_agent(w, a, -25.0, -25.0)
    settle(w)
    best, total = way, 0
    for step, (leaf, obj) in enumerate([("CompositeMultipleCarry", "Food"), ("MoveTowards", "Hub"), ("MoveTowards", "Hub")]):
        probe(w, [0, 1], leaf, obj, step=step)
        resolve(w, step)
        assert [int(w.state.agent_attached[a]) for a in (0, 1)] == [i, i] and int(w.state.item_attached[i]) == 2
        x, y = float(w.state.item_x[i]), float(w.state.item_y[i])
        d = math.hypot(x, y) - 10.0
        assert d < best - 0.5  # pushed toward the hub (attaching agents push in their heading)
        gain = int(w.fitness.item_gain[i])
        assert abs(gain - (best - d) / way * 12 * 1000) <= 1  # float32 on the device
        total += gain // 2
        assert (_g(w, 0), _g(w, 1)) == (total, total)
        best = d


def test_fitness_adds_the_weighted_progress(ti_cpu):
    from gebt.config import config_from_dict
    from gebt.evolution.geese import Evolution

    e = Evolution(config_from_dict({"task": "foraging"}, ["arenas=1", "evolution.agents=12", "fitness.beta=0.5",
                                                          "fitness.progress_weight=2.5"]))
    g, fit = e.geese, e.world.fitness
    n = e.n_agents
    g.start(e.genomes(), 0)
    rng = np.random.default_rng(8)
    G_fx = rng.integers(0, 5000, n).astype(np.int32)
    O = rng.integers(0, 9, n).astype(np.float32)
    prev = (rng.random(n) * 10).astype(np.float32)
    fit.progress_fx.from_numpy(G_fx)
    fit.task.from_numpy(O)
    g.fit_prev.from_numpy(prev)
    E = fit.explore.to_numpy().astype(np.float64)
    P = e.world.state.agent_carried_fx.to_numpy()[:n] / 1000
    want = 0.5 * prev + O + E + P + 2.5 * (G_fx / 1000)
    assert e.fitness() == pytest.approx(want, rel=1e-6)


def test_progress_is_off_by_default_and_in_test_worlds(ti_cpu):
    from gebt.config import config_from_dict
    from gebt.sim.world import World

    w = fresh_lab()
    assert not w.dims.progress and w.fitness.progress_fx.shape == (1,) and w.fitness.item_way.shape == (1,)
    cfg = config_from_dict({"task": "foraging"}, ["fitness.progress_weight=1", "test.agents=10"])
    test_world = World(cfg, runs=[0], phase="test", agent_fitness=False)
    assert not test_world.dims.progress
