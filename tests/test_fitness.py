"""Fitness accounting and scores at their edges: goals measured from a hub away from the
origin, the hashed exploration set of large arenas, the prospective share of a heavy item,
arenas without items."""

import numpy as np

from gebt.config import config_from_dict


def build(data, *overrides):
    from gebt.sim.world import World

    return World(config_from_dict(data, list(overrides)), runs=[0])


OFF_CENTRE = {
    "task": "maintenance",
    "world": {"size": [100, 100], "hubs": [{"position": [20, 0], "radius": 10}], "obstacles": [],
              "items": [{"type": "debris", "count": 4, "weight": 2, "placement": "hub", "spread": 0}], "boundary": 15},
    "agents": {"count": 2},
}


def test_debris_goal_is_measured_from_its_home_hub(ti_cpu):
    w = build(OFF_CENTRE)
    s = w.state
    # Distances from the hub at (20, 0): 16 and 25 beyond the boundary of 15; 14 and 5 inside.
    xy = np.array([[36, 0], [20, -25], [6, 0], [15, 0]], np.float32)
    s.item_x.from_numpy(xy[:, 0])
    s.item_y.from_numpy(xy[:, 1])
    w.resolver.settle()
    assert w.scores().tolist() == [50.0]


def test_debris_goal_is_strictly_beyond_the_boundary_in_both_axes(ti_cpu):
    cfg = {**OFF_CENTRE, "world": {**OFF_CENTRE["world"], "hubs": [{"position": [-10, 20], "radius": 10}]}}
    w = build(cfg)
    s = w.state
    # From the hub at (-10, 20), boundary 15: 16 beyond; exactly 15 (not beyond); 10 and 14 inside.
    xy = np.array([[-10, 36], [-10, 5], [-10, 30], [4, 20]], np.float32)
    s.item_x.from_numpy(xy[:, 0])
    s.item_y.from_numpy(xy[:, 1])
    w.resolver.settle()
    assert w.scores().tolist() == [25.0]


def _mix(bit, bits):
    from gebt.kernels.rng import mix32_np

    return int(mix32_np(np.asarray([bit], np.uint32))[0] % np.uint32(bits))


def test_large_arenas_count_exploration_in_a_hashed_set(ti_cpu):
    # 60 x 60 cells (3600 > 2048): a cell's bit is mix32(local cell) % 2048. Walk one agent
    # through cells whose bits are known, one of them sharing another's bit: E counts bits.
    w = build({"task": "foraging", "world": {"size": [600, 600]}, "agents": {"count": 2}})
    assert not w.dims.explore_exact and w.dims.explore_bits == 2048
    nx = w.dims.nx
    row = list(range(40))  # the first row of cells
    extra = next(c for c in range(nx, nx * nx) if _mix(c, 2048) in {_mix(r, 2048) for r in row})
    path = row + [extra]
    s = w.state
    w.fitness.reset_all()
    start = int(w.field.agent_cell[0])  # counted at the reset
    for k, c in enumerate(path):
        s.agent_x[0] = w.dims.x_min + (c % nx + 0.5) * 10
        s.agent_y[0] = w.dims.y_min + (c // nx + 0.5) * 10
        w.resolver.post_step(k)
    bits = {_mix(c, 2048) for c in [start] + path}
    assert int(w.fitness.explore[0]) == len(bits) < len(path) + 1
    words = w.fitness.visited.to_numpy()[0].astype(np.uint64)
    got = {32 * i + b for i, word in enumerate(words) for b in range(32) if (int(word) >> b) & 1}
    assert got == bits


HEAVY_FIRST = {
    "task": "transport",
    "world": {"size": [60, 60], "hubs": [{"position": [0, 0], "radius": 10}],
              "sites": [{"position": [-20, -20], "radius": 10}],
              "items": [{"type": "food", "count": 2, "weight": 12, "placement": "site", "spread": 0},
                        {"type": "food", "count": 2, "weight": 5, "placement": "site", "spread": 0}]},
    "agents": {"count": 3},
}


def test_prospective_is_the_share_of_a_heavy_item_or_the_load(ti_cpu):
    from _worlds import probe

    w = build(HEAVY_FIRST)
    s = w.state
    for a in range(3):
        s.agent_x[a], s.agent_y[a] = -20.0, -20.0
    w.resolver.settle()
    # Item 0 is heavy (12): agent 0 attaches alone, agent 1 picks up a light one, agent 2 idles.
    assert int(s.item_type[0]) and float(s.item_weight[0]) == 12.0
    probe(w, [0], "CompositeMultipleCarry", "Food", step=0)
    probe(w, [1], "CompositeSingleCarry", "Food", step=0)
    w.resolver.post_step(0)
    assert int(s.agent_attached[0]) in (0, 1)
    _, _, P = w.fitness_numpy()
    assert P[:3].tolist() == [12.0, 5.0, 0.0]  # alone: the whole weight
    s.agent_attached[2] = s.agent_attached[0]
    s.item_attached[int(s.agent_attached[0])] = 2
    _, _, P = w.fitness_numpy()
    assert P[[0, 2]].tolist() == [6.0, 6.0]
    # A load is its fixed-point weight times float32(1 / 1000), the product an optimised
    # compile makes of a division by the constant: the same P in every compile mode (a
    # division would give 6.0 unoptimised and 6.0000005 optimised).
    s.agent_carried_fx[1] = 6000
    _, _, P = w.fitness_numpy()
    assert P[1] == np.float32(6000) * np.float32(1 / 1000) and P[1] != np.float32(6.0)


def test_an_arena_without_items_scores_zero(ti_cpu):
    w = build({"task": "foraging", "world": {"items": []}, "agents": {"count": 3}})
    assert w.n_items == 0
    assert w.scores().tolist() == [0.0]


def test_bt_feedback_adds_the_selectors_of_the_last_tick(ti_cpu):
    # fitness.feedback_weight wB: A = beta A_prev + wO O + wE E + wP P + wB B, B the Selectors
    # that returned SUCCESS in the agent's last tick (the interpreter counts them only then).
    from gebt.config import config_from_dict
    from gebt.evolution.geese import Evolution

    sets = ["evolution.agents=30", "fitness.feedback_weight=2.5", "fitness.beta=0.25", "fitness.task_weight=3",
            "fitness.exploration_weight=0.5", "fitness.prospective_weight=2", "ge.grammar=ppa_foraging", "ge.max_depth=17"]
    cfg = config_from_dict({"task": "foraging", "world": {"size": [60, 60]}}, sets)
    evo = Evolution(cfg)
    assert evo.world.interpreter.count_selectors and not evo.world.interpreter.count_roles
    evo.run(1)
    first = evo.store.programs.selectors.to_numpy()[: evo.n_agents].astype(np.int64)
    evo.run(39)
    O, E, P = evo.world.fitness_numpy()
    B = evo.store.programs.selectors.to_numpy()[: evo.n_agents].astype(np.float64)
    prev = evo.geese.fit_prev.to_numpy()[: evo.n_agents]
    want = 0.25 * prev + 3 * O + 0.5 * E + 2 * P + 2.5 * B
    assert np.allclose(evo.fitness(), want, rtol=1e-5) and B.max() >= 2 and (B == 0).any()
    assert evo.history and "arena_task_scores" not in evo.history[0]  # one arena: no per-arena list
    # Any positive weight turns the feedback on, a fraction as well (betr's is 1).
    half = Evolution(config_from_dict({"task": "foraging", "world": {"size": [60, 60]}},
                                      [*sets, "fitness.feedback_weight=0.5"]))
    half.run(40)
    O, E, P = half.world.fitness_numpy()
    B = half.store.programs.selectors.to_numpy()[: half.n_agents].astype(np.float64)
    want = 0.25 * half.geese.fit_prev.to_numpy()[: half.n_agents] + 3 * O + 0.5 * E + 2 * P + 0.5 * B
    assert B.max() >= 2 and np.allclose(half.fitness(), want, rtol=1e-5)

    # fitness.feedback=intended: B also gains +1 per postcondition leaf that returned SUCCESS
    # and -2 per constraint leaf that returned FAILURE (exactly: tests/test_differential.py).
    # Same seed, so the same first trees: after one tick the two counts differ by the role
    # terms alone, within what each agent's tree holds, and the fitness reads the new count.
    from gebt.bt.compiler import decompile

    intended = Evolution(config_from_dict({"task": "foraging", "world": {"size": [60, 60]}}, [*sets, "fitness.feedback=intended"]))
    assert intended.world.interpreter.count_roles
    intended.run(1)
    B1 = intended.store.programs.selectors.to_numpy()[: intended.n_agents].astype(np.int64)
    d = B1 - first
    assert (d > 0).any() and (d < 0).any()
    programs = intended.store.read(np.arange(intended.n_agents))
    for a in range(intended.n_agents):
        leaves = decompile(programs[a]).leaves()  # the tree the agent ran, roles read from its code
        post = sum(leaf.role == "postcondition" for leaf in leaves)
        cons = sum(leaf.role == "constraint" for leaf in leaves)
        assert -2 * cons <= d[a] <= post
    O, E, P = intended.world.fitness_numpy()
    want = 0.25 * intended.geese.fit_prev.to_numpy()[: intended.n_agents] + 3 * O + 0.5 * E + 2 * P + 2.5 * B1
    assert np.allclose(intended.fitness(), want, rtol=1e-5)
    off = Evolution(config_from_dict({"task": "foraging"}, ["evolution.agents=8"]))
    assert not off.world.interpreter.count_selectors


def test_the_lightest_item_scores_its_whole_weight(ti_cpu):
    # Weights are summed in milli-units: one food of weight 0.001 (one unit) lying in the hub
    # is the arena's whole task, 100 %.
    w = build({"task": "foraging", "world": {"size": [60, 60], "items": [
        {"type": "food", "count": 1, "weight": 0.001, "placement": "hub", "spread": 0}]}, "agents": {"count": 2}})
    assert int(w.state.item_weight_fx[0]) == 1
    assert w.scores().tolist() == [100.0]


def test_a_world_without_agent_fitness_scores_the_same_and_holds_no_per_agent_fitness(ti_cpu):
    # The protocol's test-phase worlds leave per-agent fitness out (agent_fitness=False). The
    # hand-coded foraging tree delivers food, so O, E and the credit paths all run in the world
    # with fitness; the arena scores and the agents' and items' state must be the same bits.
    import pytest

    from gebt.errors import InternalError
    from gebt.sim.world import World
    from gebt.tasks import handcoded_tree

    cfg = config_from_dict({"task": "foraging", "seed": 3}, ["test.agents=20"])
    worlds = [World(cfg, runs=[0, 1], agent_fitness=on) for on in (True, False)]
    for w in worlds:
        w.set_trees([handcoded_tree("foraging")])
    runs = [w.run(600, 100) for w in worlds]
    assert np.array_equal(runs[0][0], runs[1][0]) and runs[0][0][:, -1].max() > 0  # food was delivered
    for name in ("agent_x", "agent_y", "agent_carried_fx", "item_x", "item_y", "item_credited", "item_carrier"):
        a, b = (getattr(w.state, name).to_numpy() for w in worlds)
        assert np.array_equal(a, b), name
    task, explore, _ = worlds[0].fitness_numpy()
    assert task.sum() > 0 and (explore > 1).all()
    lean = worlds[1].fitness
    assert all(f.shape[0] == 1 for f in (lean.task, lean.explore, lean.visited))
    with pytest.raises(InternalError, match="without per-agent fitness"):
        worlds[1].fitness_numpy()
    assert worlds[1].invariants.refs is None  # never checked: its scratch counts not allocated
    worlds[1].check_invariants()  # allocated by the first check, and every invariant holds
    assert worlds[1].invariants.refs.shape == (worlds[1].n_items,)


def _linear(counts, m):
    counts = np.asarray(counts, np.float64)
    return -m * np.log(np.maximum(m - counts, 1.0) / m)


def test_a_smaller_hashed_set_takes_its_size_and_words_from_the_config(ti_cpu):
    w = build({"task": "foraging", "world": {"size": [600, 600], "explore_bits": 256}, "agents": {"count": 2}})
    assert not w.dims.explore_exact and w.dims.explore_bits == 256 and w.fitness.visited.shape == (2, 8)
    assert not w.dims.explore_linear  # count, unless asked
    # An arena of no more cells than the set's bits keeps the exact bitset, estimate or not.
    small = build({"task": "foraging", "world": {"explore_bits": 128, "explore_estimate": "linear"},
                   "agents": {"count": 2}})
    assert small.dims.explore_exact and small.dims.explore_bits == 100 and not small.dims.explore_linear


def test_linear_counting_estimates_distinct_cells_where_the_count_runs_low():
    # The estimator over the world's own hash: 40 disjoint sets of 100 cells, each hashed into
    # 256 bits. Counting bits runs ~18 % low (collisions); the linear-counting estimate does not.
    from gebt.kernels.rng import mix32_np

    m, n = 256, 100
    cells = np.arange(40 * n, dtype=np.uint32).reshape(40, n)
    bits = mix32_np(cells) % np.uint32(m)
    counts = np.array([len(set(row.tolist())) for row in bits])
    assert counts.mean() < 0.85 * n
    est = _linear(counts, m)
    assert abs(est.mean() - n) < 0.03 * n
    assert np.std(est) < 0.12 * n


def _evo_big(*overrides):
    from gebt.evolution.geese import Evolution

    # geese2019: A = E + 4P + 8O, so a fresh world's fitness is E.
    return Evolution(config_from_dict({"task": "foraging", "world": {"size": [600, 600]}},
                                      ["preset=geese2019", "arenas=1", "evolution.agents=6", *overrides]))


def test_fitness_reads_the_linear_counting_estimate_of_a_hashed_set(ti_cpu):
    counts = np.array([1, 2, 10, 32, 63, 64], np.int32)
    counted = _evo_big("world.explore_bits=64")
    linear = _evo_big("world.explore_bits=64", "world.explore_estimate=linear")
    minus = _evo_big("world.explore_bits=64", "world.explore_estimate=linear", "compat.details_2019=true")
    for e in (counted, linear, minus):
        e.world.fitness.explore.from_numpy(counts)
    assert counted.fitness().tolist() == counts.tolist()
    want = _linear(counts, 64)  # a full set (64 of 64) reads as 64 ln 64
    np.testing.assert_allclose(linear.fitness(), want, rtol=1e-5)
    np.testing.assert_allclose(minus.fitness(), np.maximum(want - 1, 0), rtol=1e-5)
    # The host's copy (World.fitness_numpy) reads it the same way.
    np.testing.assert_allclose(linear.world.fitness_numpy()[1], want, rtol=1e-5)
    assert counted.world.fitness_numpy()[1].tolist() == counts.tolist()
