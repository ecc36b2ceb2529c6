"""The three tasks: hand-coded trees (docs/MODEL.md §6), layouts, scoring and task credit."""

import json
import pathlib

import numpy as np
import pytest

from gebt.bt.tree import from_json
from gebt.config import default_config, load_config
from gebt.kernels import bytecode as bc
from gebt.tasks import TASKS, handcoded_tree

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _leaves(node):
    if node["type"] in ("sequence", "selector"):
        return [leaf for c in node["children"] for leaf in _leaves(c)]
    return [node]


def _spelled(node):
    """The tree in the notation of docs/MODEL.md §6: Selector[ Sequence[NeighbourObjects Hub, ...], ... ]."""
    if node["type"] in ("sequence", "selector"):
        return node["type"].capitalize() + "[" + ", ".join(_spelled(c) for c in node["children"]) + "]"
    text = node["behavior"] + (f" {node['object']}" if node["object"] else "")
    return text + (" (inverted)" if node["invert"] else "")


SPEC_TREES = {
    "foraging": "Selector[Sequence[NeighbourObjects Hub, CompositeDrop Food], "
                "Sequence[NeighbourObjects Sites, NeighbourObjects Food, IsCarrying Food (inverted), CompositeSingleCarry Food], "
                "Selector[Sequence[IsCarrying Food, MoveTowards Hub], Sequence[IsVisitedBefore Sites (inverted), Explore]]]",
    "transport": "Selector[Sequence[NeighbourObjects Hub, CompositeDropPartial Food], "
                 "Sequence[NeighbourObjects Hub (inverted), NeighbourObjects Food, CompositeMultipleCarry Food, "
                 "Sequence[IsInPartialAttached Food, MoveTowards Hub]], "
                 "Selector[IsInPartialAttached Food, Sequence[IsVisitedBefore Sites, IsInPartialAttached Food (inverted), MoveTowards Sites], Explore]]",
    "maintenance": "Selector[Sequence[NeighbourObjects Obstacles, CompositeDrop Debris], "
                   "Sequence[NeighbourObjects Obstacles (inverted), NeighbourObjects Debris, IsCarrying Debris (inverted), CompositeSingleCarry Debris], "
                   "Selector[Sequence[IsVisitedBefore Obstacles, IsCarrying Debris, MoveTowards Obstacles], Explore]]",
}


@pytest.mark.parametrize("task", TASKS)
def test_handcoded_trees_are_the_2019_trees_in_canonical_json(task):
    tree = handcoded_tree(task)
    assert _spelled(tree) == SPEC_TREES[task]
    assert from_json(tree).to_json() == tree  # canonical: survives the round trip unchanged
    text = (ROOT / "gebt" / "tasks" / f"{task}.json").read_text()
    assert json.loads(text) == tree
    for leaf in _leaves(tree):
        assert leaf["behavior"] in bc.BEHAVIOURS and set(leaf) == {"type", "behavior", "object", "invert"}


def _run(ti, task, runs, steps, fitness=False):
    from gebt.sim.simulate import world_for_runs
    from gebt.sim.world import World

    if fitness:  # the test phase's worlds keep no per-agent fitness (O, E, P)
        w = World(default_config(task), runs=range(runs))
    else:
        w = world_for_runs(default_config(task), range(runs))  # shared with the simulate tests
    w.set_trees([handcoded_tree(task)])
    scores, final = w.run(steps, 100)
    return w, scores, final


def test_handcoded_foraging_delivers_food(ti_cpu):
    w, scores, final = _run(ti_cpu, "foraging", 2, 1500, fitness=True)
    assert scores.shape == (2, 15) and np.array_equal(scores[:, -1], final)
    assert (np.diff(scores, axis=1) >= -5).all()  # food accumulates at the hub
    assert (final >= 40).all()
    # Task credit O: 5 per food item an agent dropped in the hub; carried food at the hub
    # counts in the score but earns no credit until dropped.
    items = w.items_numpy()
    task, explore, _ = w.fitness_numpy()
    A = w.dims.agents_per_arena
    for k in range(2):
        credited = items["credited"][items["arena"] == k]
        assert task[k * A:(k + 1) * A].sum() == pytest.approx(5.0 * credited.sum())
        assert final[k] >= credited.sum() - 1e-9  # each item 1 % of the arena's food
    assert (explore > 1).all()
    w.check_invariants()


def test_handcoded_transport_moves_heavy_objects_to_the_hub(ti_cpu):
    w, scores, final = _run(ti_cpu, "transport", 1, 1500, fitness=True)
    assert final[0] >= 10
    items = w.items_numpy()
    assert (items["weight"] >= 11).all() and (items["weight"] <= 14).all()
    assert len(set(items["weight"].tolist())) == 1  # one weight per run
    task = w.fitness_numpy()[0]
    # Every delivered object credits its full weight to each of its (at least two) carriers.
    delivered = items["credited"].sum()
    assert task.sum() >= 2 * items["weight"][0] * delivered - 1e-3 and delivered > 0
    w.check_invariants()


def test_handcoded_maintenance_clears_the_hub(ti_cpu):
    w, scores, final = _run(ti_cpu, "maintenance", 1, 400)
    assert scores[0, 0] < final[0] and final[0] >= 80
    items = w.items_numpy()
    d = np.hypot(items["x"], items["y"])
    lying = items["carrier"] < 0
    # The score is the share of debris beyond the boundary (carried debris counts where its
    # carrier stands).
    assert final[0] == pytest.approx(100.0 * (d > 40).mean())
    assert (d[lying & (items["credited"] > 0)] > 40).all()
    w.check_invariants()


def test_task_configs_scale_by_tiles():
    cfg = load_config(ROOT / "configs" / "foraging.yaml", ["world.tiles=[3, 2]"])
    from gebt.sim.placement import Layout

    lay = Layout(cfg)
    assert (lay.nx, lay.ny, lay.n_tiles, lay.n_static) == (30, 20, 6, 12)
    hubs = sorted(zip(lay.static_x[lay.static_type == bc.OBJ_HUB], lay.static_y[lay.static_type == bc.OBJ_HUB]))
    assert hubs == sorted((x, y) for x in (-100.0, 0.0, 100.0) for y in (-50.0, 50.0))


def test_a_root_parallel_ticks_its_trees_in_the_world_step(ti_cpu):
    # The hand-coded foraging tree under a Parallel, alone or first beside a tree of
    # side-effect-free conditions, moves the swarm exactly as the hand-coded tree alone. (Put
    # second, its leaves' preorder numbers move up, and Explore's random draws are keyed by
    # them: another run.) With more children than the world's program buffer keeps,
    # set_trees refuses.
    from gebt.config import config_from_dict
    from gebt.errors import GebtError
    from gebt.sim.world import World
    from gebt.tasks import handcoded_tree

    cfg = config_from_dict({"task": "foraging"}, ["test.agents=20"])
    hc = handcoded_tree("foraging")
    reads = {"type": "sequence", "children": [
        {"type": "condition", "behavior": "IsCarrying", "object": "Food", "invert": False},
        {"type": "condition", "behavior": "IsInPartialAttached", "object": "Food", "invert": True}]}
    w = World(cfg, runs=[0], parallel_slots=2)

    def run(tree):
        w.reseed([0])
        w.set_trees([tree])
        w.step(150)
        a = w.agents_numpy()
        return np.stack([a["x"], a["y"]]), w.scores().tolist(), w.programs.status.to_numpy()[:20]

    alone, score, _ = run(hc)
    for children in ([hc], [hc, reads]):
        xy, s, status = run({"type": "parallel", "children": children})
        assert np.array_equal(xy, alone) and s == score
        assert set(status.tolist()) <= {0, 1}  # these leaves never run long: SUCCESS or FAILURE
    assert score[0] > 0
    with pytest.raises(GebtError, match="root parallel has 3 children"):
        w.set_trees([{"type": "parallel", "children": [hc, reads, reads]}])
