"""Shared small worlds for the world tests (built once per test session: each World compiles
its kernels, so tests reuse a few of them and reset their state instead of building more).

The *lab* world: 2 arenas of one 60 x 60 tile (6 x 6 cells of 10, x and y in [-30, 30)),
8 agents per arena and, per arena, 6 food (weight 5), 2 heavy food (weight 12) and 4 debris
(weight 2). Static objects (ids): 0 hub at (0, 0) r 10 -> cell (3, 3), anchor (5, 5);
1 site at (-25, -25) r 10 -> cell (0, 0); 2 obstacle at (25, -25) r 15 -> cells x 4..5,
y 0..1, anchor (25, -25). Debris boundary 20.

Agent ids: arena 0 has agents 0..7, arena 1 agents 8..15; items of arena 0 are 0..11
(food 0..5, heavy 6..7, debris 8..11), arena 1 items 12..23.
"""

import functools

import numpy as np

from gebt.kernels import bytecode as bc

LAB = {
    "task": "foraging",
    "seed": 11,
    "world": {
        "size": [60, 60],
        "hubs": [{"position": [0, 0], "radius": 10}],
        "sites": [{"position": [-25, -25], "radius": 10}],
        "obstacles": [{"position": [25, -25], "radius": 15}],
        "items": [
            {"type": "food", "count": 6, "weight": 5, "placement": "site"},
            {"type": "food", "count": 2, "weight": 12, "placement": "site"},
            {"type": "debris", "count": 4, "weight": 2, "placement": "hub", "spread": 3},
        ],
        "boundary": 20,
    },
    "agents": {"count": 8},
}
AGENT_PARK = (-25.0, 25.0)  # cell (0, 5): nothing static there
ITEM_PARK = (25.0, 25.0)  # cell (5, 5)
HUB, SITE, OBSTACLE = 0, 1, 2
FOOD = list(range(0, 6))
HEAVY = [6, 7]
DEBRIS = list(range(8, 12))
ARENA1 = 8  # first agent of arena 1
ITEMS1 = 12  # first item of arena 1


def lab_config(**overrides):
    from gebt.config import config_from_dict

    return config_from_dict(LAB, [f"{k}={v}" for k, v in overrides.items()])


@functools.lru_cache(maxsize=None)
def lab_world(**overrides):
    from gebt.sim.world import World

    return World(lab_config(**overrides), runs=[0, 1])


def fresh_lab(**overrides):
    """The lab world (with config ``overrides``, dotted keys as ``world__ppa_moves="true"``)
    with every agent parked at AGENT_PARK (heading +x) and every item at ITEM_PARK, nothing
    carried, memory = home hub only, step 0."""
    w = lab_world(**{k.replace("__", "."): v for k, v in overrides.items()})
    w.place()
    s = w.state
    n, m = w.n_agents, w.n_items
    s.agent_x.from_numpy(np.full(n, AGENT_PARK[0], np.float32))
    s.agent_y.from_numpy(np.full(n, AGENT_PARK[1], np.float32))
    s.agent_hx.from_numpy(np.ones(n, np.float32))
    s.agent_hy.from_numpy(np.zeros(n, np.float32))
    s.item_x.from_numpy(np.full(m, ITEM_PARK[0], np.float32))
    s.item_y.from_numpy(np.full(m, ITEM_PARK[1], np.float32))
    s.item_credited.fill(0)
    settle(w)
    w.fitness.reset_all()
    return w


def settle(w):
    """Recompute cells and cell lists after editing positions from the host."""
    w.resolver.settle()


def put_agent(w, a, x, y, hx=1.0, hy=0.0):
    s = w.state
    s.agent_x[a] = x
    s.agent_y[a] = y
    s.agent_hx[a] = hx
    s.agent_hy[a] = hy


def put_item(w, i, x, y):
    w.state.item_x[i] = x
    w.state.item_y[i] = y


def probe(w, agents, behaviour, obj=None, step=0, ordinal=0):
    """Run one leaf for ``agents`` (all in one parallel launch); their statuses as a list."""
    mask = np.zeros(w.n_agents, np.int32)
    mask[list(agents)] = 1
    st = np.full(w.n_agents, -1, np.int32)
    b = bc.BEHAVIOUR_ID[behaviour]
    o = bc.OBJECT_ID[obj] if obj is not None else bc.OBJ_NONE
    w.behaviours.probe(mask, st, b, o, ordinal, step)
    return [int(st[a]) for a in agents]


def resolve(w, step=0):
    """Resolve the claims of the probes of ``step`` (and bin for the next)."""
    w.resolver.post_step(step)


def op_of(w, a):
    """Agent ``a``'s O and P now, as floats."""
    o, _e, p = w.fitness_numpy()
    return float(o[a]), float(p[a])


def pick_food(w, a, i, x, y, step=0):
    """Agent ``a`` picks up food item ``i``, both put at (x, y) first."""
    put_item(w, i, x, y)
    put_agent(w, a, x, y)
    settle(w)
    probe(w, [a], "CompositeSingleCarry", "Food", step=step)
    resolve(w, step)
    assert int(w.state.item_carrier[i]) == a


def drop_food(w, a, x, y, step):
    """Agent ``a``, put at (x, y), drops the food it carries."""
    put_agent(w, a, x, y)
    settle(w)
    probe(w, [a], "CompositeDrop", "Food", step=step)
    resolve(w, step)


def attach_heavy(w, agents, i, x, y):
    """``agents`` attach to heavy item ``i``, all put at (x, y) first (credit marked from there)."""
    put_item(w, i, x, y)
    for a in agents:
        put_agent(w, a, x, y)
    settle(w)
    w.fitness.mark_initial_credit()
    probe(w, agents, "CompositeMultipleCarry", "Food", step=0)
    resolve(w, 0)


def push_home(w, agents, i, step=1, limit=40):
    """``agents`` move toward the hub until item ``i`` is credited (or ``limit`` steps); the next step."""
    while int(w.state.item_credited[i]) == 0 and step < limit:
        probe(w, agents, "MoveTowards", "Hub", step=step)
        resolve(w, step)
        step += 1
    return step


S, F = bc.SUCCESS, bc.FAILURE


def _c(b, o=None, inv=False):
    return {"type": "condition", "behavior": b, "object": o, "invert": inv}


def _a(b, o=None):
    return {"type": "action", "behavior": b, "object": o, "invert": False}


def _seq(*c):
    return {"type": "sequence", "children": list(c)}


# A tree that exercises every behaviour in the lab world: picking, dropping, attaching,
# detaching, cues and signals, with exploration in between.
STRESS_TREE = {"type": "selector", "children": [
    _seq(_c("IsCarrying", "Food"), _c("IsDropable", "Hub"), _a("CompositeDrop", "Food")),
    _seq(_c("IsCarrying", "Debris"), _c("NeighbourObjects", "Obstacles"), _a("CompositeDrop", "Debris")),
    _seq(_c("IsInPartialAttached", "Food"), _c("NeighbourObjects", "Hub"), _a("CompositeDropPartial", "Food")),
    _seq(_c("IsInPartialAttached", "Food"), _a("MoveTowards", "Hub")),
    _seq(_c("NeighbourObjects", "Food"), _a("CompositeMultipleCarry", "Food"), _a("MoveTowards", "Hub")),
    _seq(_c("NeighbourObjects", "Food"), _a("CompositeSingleCarry", "Food"), _a("Explore")),
    _seq(_c("NeighbourObjects", "Debris"), _a("CompositeSingleCarry", "Debris"), _a("CompositeSingleCarry", "Debris")),
    _seq(_c("NeighbourObjects", "Sites"), _a("CompositeDropCue", "Sites"), _a("CompositeSendSignal", "Sites")),
    _seq(_c("IsVisitedBefore", "Obstacles"), _c("IsCarrying", "Debris"), _a("MoveTowards", "Obstacles")),
    _seq(_c("IsCarrying", "Food"), _a("MoveTowards", "Hub")),
    _seq(_a("CompositePickCue", "Cue"), _a("CompositeReceiveSignal", "Signal"), _a("MoveAway", "Hub")),
    _seq(_c("NeighbourObjects"), _c("IsVisitedBefore", "Sites", True), _a("Explore"), _a("Explore")),
    _a("Explore"),
]}


def stress_trees(n_random=24, seed=5):
    """STRESS_TREE plus random trees (random behaviours and objects), as a list of trees."""
    from gebt.bt.tree import from_json, random_forest

    forest = random_forest(np.random.default_rng(seed), n_random, max_depth=5, node_range=(3, 30))
    return [from_json(STRESS_TREE)] + forest.trees()


def pair_counter(world, r=0):
    """An ``extra`` for ``World.set_extra``: per step, each agent counts the agents sharing a
    cell with it within ``r`` cells (the genome exchange's neighbour query), into
    ``counter.pairs`` (this step) and ``counter.total`` (summed over steps)."""
    import taichi as ti

    @ti.data_oriented
    class PairCounter:
        def __init__(self, w, r):
            self.f = w.field
            self.N = w.n_agents
            self.r = r
            self.pairs = ti.field(ti.i32, self.N)
            self.total = ti.field(ti.i32, self.N)

        @ti.func
        def loops(self, step):
            for a in range(self.N):
                c = self.f.agent_cell[a]
                n = 0
                for dy in ti.static(range(-self.r, self.r + 1)):
                    for dx in ti.static(range(-self.r, self.r + 1)):
                        nb = self.f.neighbour_cell(c, dx, dy)
                        if nb >= 0:
                            start, end = self.f.agent_span(nb)
                            for k in range(start, end):
                                if self.f.cell_agents[k] != a:
                                    n += 1
                self.pairs[a] = n
                self.total[a] += n

    return PairCounter(world, r)


def place_agents(evo, xy):
    """Put every agent of an Evolution at the given positions (N x 2) and re-bin them."""
    s = evo.world.state
    s.agent_x.from_numpy(np.ascontiguousarray(xy[:, 0], np.float32))
    s.agent_y.from_numpy(np.ascontiguousarray(xy[:, 1], np.float32))
    evo.world.field.rebuild()


def lone_row(n=10, together=(), at=(5.0, 5.0)):
    """Positions for ``n`` agents of a 100 x 100 arena, each alone in its own cell along the
    bottom row, except those in ``together``, who share the cell at ``at``."""
    xy = np.stack([np.linspace(-45, 45, n), np.full(n, -45.0)], axis=1)
    xy[list(together)] = at
    return xy


# ---- the range lab: sensing radii > 0 (tests/test_radius.py) ----------------------------------
#
# With a radius of 1 or 2 cells an agent of the 6 x 6 lab would sense most of its arena, parks
# included, so the range tests use a larger variant: 2 arenas of one 100 x 100 tile (10 x 10
# cells of 10, x and y in [-50, 50)), the lab's agents and items, and two sites, so that two
# objects of one type can be in range at once. Static objects (ids): 0 hub at (0, 0) r 10 ->
# cell (5, 5), anchor (5, 5); 1 site at (-35, -35) r 10 -> cell (1, 1), anchor (-35, -35);
# 2 site at (-18, -33) r 10 -> cell (3, 1), anchor (-15, -35), off its centre; 3 obstacle at
# (35, -35) r 15 -> cells x 7..9, y 0..2, anchor (35, -35). Agents park in cell (0, 9), items
# in cell (9, 9), far from the cells the tests use.

RANGE_LAB = {
    **LAB,
    "world": {
        **LAB["world"],
        "size": [100, 100],
        "sites": [{"position": [-35, -35], "radius": 10}, {"position": [-18, -33], "radius": 10}],
        "obstacles": [{"position": [35, -35], "radius": 15}],
    },
}
RANGE_ORIGIN, RANGE_CELL, RANGE_CELLS = -50.0, 10.0, 10
RANGE_AGENT_PARK = (-45.0, 45.0)  # cell (0, 9)
RANGE_ITEM_PARK = (45.0, 45.0)  # cell (9, 9)
SITE_A, SITE_B, RANGE_OBSTACLE = 1, 2, 3
# (memory slot, centre, radius) of each static object, by id, for host-side references.
RANGE_STATICS = [(0, (0.0, 0.0), 10.0), (1, (-35.0, -35.0), 10.0), (1, (-18.0, -33.0), 10.0), (2, (35.0, -35.0), 15.0)]


def range_lab_config(radius, **overrides):
    from gebt.config import config_from_dict

    opts = {"world.sensing_radius": radius, **overrides}
    return config_from_dict(RANGE_LAB, [f"{k}={v}" for k, v in opts.items()])


@functools.lru_cache(maxsize=None)
def range_lab_world(radius):
    from gebt.sim.world import World

    return World(range_lab_config(radius), runs=[0, 1])


def fresh_range_lab(radius):
    """The range lab of sensing radius ``radius``, reset as :func:`fresh_lab` resets the lab:
    agents at RANGE_AGENT_PARK (heading +x), items at RANGE_ITEM_PARK, nothing carried, memory
    = home hub only, no cues or signals, step 0."""
    w = range_lab_world(radius)
    w.place()
    s = w.state
    n, m = w.n_agents, w.n_items
    s.agent_x.from_numpy(np.full(n, RANGE_AGENT_PARK[0], np.float32))
    s.agent_y.from_numpy(np.full(n, RANGE_AGENT_PARK[1], np.float32))
    s.agent_hx.from_numpy(np.ones(n, np.float32))
    s.agent_hy.from_numpy(np.zeros(n, np.float32))
    s.item_x.from_numpy(np.full(m, RANGE_ITEM_PARK[0], np.float32))
    s.item_y.from_numpy(np.full(m, RANGE_ITEM_PARK[1], np.float32))
    s.item_credited.fill(0)
    settle(w)
    w.fitness.reset_all()
    return w


def in_cell(cx, cy, fx=0.5, fy=0.5, origin=RANGE_ORIGIN, cell=RANGE_CELL):
    """The point at fraction (fx, fy) of cell (cx, cy) of a grid starting at ``origin``."""
    return origin + (cx + fx) * cell, origin + (cy + fy) * cell


def cell_of(x, y, origin=RANGE_ORIGIN, cell=RANGE_CELL):
    """(cx, cy) of a point inside the grid (docs/MODEL.md §3: cells are half-open)."""
    return int((x - origin) // cell), int((y - origin) // cell)


def chebyshev(c1, c2):
    return max(abs(c1[0] - c2[0]), abs(c1[1] - c2[1]))
