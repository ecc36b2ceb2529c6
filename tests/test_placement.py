"""World placement as pure numpy (gebt.sim.placement): arrays for a config and seeds, no Taichi.

The placement's bit-identity with what worlds always started from is tests/test_golden.py's
job (every golden case starts from it); these tests check its properties on plain arrays, and
that computing it needs neither taichi nor any Taichi module of gebt.kernels. This file
imports neither (the session it runs in may have imported taichi for other tests: the import
check runs in a fresh interpreter).
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from gebt.config import config_from_dict
from gebt.sim import placement
from gebt.sim.placement import Layout

# The pure-numpy modules of gebt.kernels placement may use (no taichi import in any of them).
PURE_KERNELS = {"gebt.kernels", "gebt.kernels.bytecode", "gebt.kernels.rng_host"}

NO_TAICHI = """
import json, sys
from gebt.config import config_from_dict
from gebt.sim import placement
cfg = config_from_dict({"task": "foraging"}, ["world.tiles=[2, 1]"])
lay = placement.Layout(cfg)
p = placement.place(lay, placement.arena_seeds(7, [0, 1]), 10, "uniform")
print(json.dumps({"taichi": sorted(m for m in sys.modules if m.split(".")[0] == "taichi"),
                  "kernels": sorted(m for m in sys.modules if m.startswith("gebt.kernels")),
                  "agents": list(p.agent_x.shape), "items": list(p.item_x.shape)}))
"""


def test_placement_runs_without_taichi():
    # A fresh interpreter: the test session itself has imported taichi long before.
    out = subprocess.run([sys.executable, "-c", NO_TAICHI], capture_output=True, text=True, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["taichi"] == []
    assert set(got["kernels"]) <= PURE_KERNELS, got["kernels"]
    assert got["agents"] == [2, 20]
    assert got["items"][0] == 2


def _layout(task="foraging", tiles=(1, 1)):
    cfg = config_from_dict({"task": task}, [f"world.tiles=[{tiles[0]}, {tiles[1]}]"])
    return Layout(cfg)


@pytest.mark.parametrize("task", ["foraging", "transport", "maintenance"])
@pytest.mark.parametrize("start", ["hub", "uniform"])
def test_placement_shapes_bounds_and_homes(task, start):
    lay = _layout(task, (2, 2))
    seeds = placement.arena_seeds(11, [0, 1, 2])
    counts = lay.item_counts(5)
    p = placement.place(lay, seeds, 5, start, counts)
    K, A, I = 3, 5 * lay.n_tiles, sum(counts) * lay.n_tiles
    assert p.agent_x.shape == p.agent_y.shape == p.agent_heading.shape == p.agent_home.shape == (K, A)
    assert p.item_x.shape == p.item_weight.shape == p.item_home.shape == (K, I) and p.item_type.shape == (I,)
    for x, y in ((p.agent_x, p.agent_y), (p.item_x, p.item_y)):
        assert (x >= lay.x_min).all() and (x < lay.x_max).all() and (y >= lay.y_min).all() and (y < lay.y_max).all()
    assert ((p.agent_heading >= 0) & (p.agent_heading < 2 * np.pi)).all()
    assert np.unique(p.item_type).size == len({g.type for g in lay.items})  # food and/or debris
    # Homes are hubs of the agent's (item's) own tile.
    hub = placement.STATIC_HUB
    assert (lay.static_kind[p.agent_home] == hub).all() and (lay.static_kind[p.item_home] == hub).all()
    assert (p.agent_home // lay.per_tile == np.arange(A) // 5).all()
    if start == "hub":  # at the centre of the home hub, which is the same in every arena
        assert np.array_equal(p.agent_x, np.broadcast_to(lay.static_x[p.agent_home[0]], (K, A)))
        assert np.array_equal(p.agent_y, np.broadcast_to(lay.static_y[p.agent_home[0]], (K, A)))
    else:  # the nearest hub of the tile
        tile = np.broadcast_to(np.arange(A) // 5, (K, A))
        assert np.array_equal(p.agent_home, placement.nearest_hub(lay, tile, p.agent_x, p.agent_y))


def test_placement_is_a_function_of_each_arenas_seed():
    lay = _layout("foraging", (2, 1))
    a = placement.place(lay, placement.arena_seeds(3, [0, 1, 2]), 8, "uniform")
    b = placement.place(lay, placement.arena_seeds(3, [0, 1, 2]), 8, "uniform")
    alone = placement.place(lay, placement.arena_seeds(3, [2]), 8, "uniform")
    for name in ("agent_x", "agent_y", "agent_heading", "agent_home", "item_x", "item_y", "item_weight", "item_home"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
        assert np.array_equal(getattr(a, name)[2], getattr(alone, name)[0]), name  # batched or alone: the same
    assert not np.array_equal(a.agent_x[0], a.agent_x[1])  # other seeds, other places
    assert np.array_equal(a.item_type, alone.item_type)


def test_truncated_positions_are_integers():
    lay = _layout()
    p = placement.place(lay, placement.arena_seeds(5, [0]), 20, "uniform", truncate_positions=True)
    assert np.array_equal(p.agent_x, np.floor(p.agent_x)) and np.array_equal(p.agent_y, np.floor(p.agent_y))
