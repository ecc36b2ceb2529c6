"""Sensing radius and exchange range beyond the agent's own cell (issue 13, item 4).

Every other sensing and exchange test runs at radius 0. Here each test runs at radius (or
exchange range) 1 and 2, in the range lab of ``tests/_worlds.py`` (10 x 10 cells, two sites),
and compares with an exact expectation computed here: by hand geometry, or by a host-side
reference written from the rules (docs/MODEL.md §3-5, the docstring of ``kernels/behaviours.py``),
not from the kernels: cells within R are those at Chebyshev distance <= R in cells, in the
agent's arena and on the grid; the nearest static object by anchor; the nearest cue; the
lowest-id sender; the per-agent pick hash; the exchange's priority hash.
"""

import functools
import math

import numpy as np
import pytest
from _worlds import (
    ARENA1,
    DEBRIS,
    FOOD,
    HEAVY,
    HUB,
    ITEMS1,
    RANGE_AGENT_PARK,
    RANGE_CELLS,
    RANGE_OBSTACLE,
    RANGE_STATICS,
    SITE_A,
    SITE_B,
    F,
    S,
    cell_of,
    chebyshev,
    fresh_range_lab,
    in_cell,
    place_agents,
    probe,
    put_agent,
    put_item,
    resolve,
    settle,
)

from gebt.kernels import rng
from gebt.kernels.world_state import MEM_HUB, MEM_OBSTACLES, MEM_SITES

RADII = [1, 2]
PER_ARENA = 8  # agents per arena of the range lab


@pytest.fixture(params=RADII, ids=lambda r: f"R{r}")
def R(request):
    return request.param


@pytest.fixture
def w(R, ti_cpu):
    return fresh_range_lab(R)


def memory(w, a):
    return [int(w.state.agent_memory[a, k]) for k in range(3)]


def forget(w, agents):
    for a in agents:
        for k in range(3):
            w.state.agent_memory[a, k] = -1


def heading(w, a):
    return float(w.state.agent_hx[a]), float(w.state.agent_hy[a])


def far_side(dx, dy):
    """Fractions of a cell at its side away from an object dx, dy cells off: the Euclidean
    distance is then as large as the cell distance allows, so only cells can decide."""
    return 0.5 + 0.45 * np.sign(dx), 0.5 + 0.45 * np.sign(dy)


# ---- host-side references -------------------------------------------------------------------


def footprint(centre, radius):
    """Cells covered by a static object (docs/MODEL.md §3: its centre's cell when r <= cell, else the
    (2k+1)^2 block around it, k = floor(r / cell), clipped to the world)."""
    cx, cy = cell_of(*centre)
    k = int(radius // 10) if radius > 10 else 0
    n = RANGE_CELLS
    return [(x, y) for x in range(max(cx - k, 0), min(cx + k, n - 1) + 1)
            for y in range(max(cy - k, 0), min(cy + k, n - 1) + 1)]


def anchor(centre):
    return in_cell(*cell_of(*centre))


def nearest_statics(x, y, R):
    """Per memory slot (hub, sites, obstacles): the static object covering a cell within R of
    the point's cell whose anchor is nearest the point, or -1."""
    here = cell_of(x, y)
    best, best_d = [-1, -1, -1], [math.inf] * 3
    for sid, (slot, centre, radius) in enumerate(RANGE_STATICS):
        if any(chebyshev(here, c) <= R for c in footprint(centre, radius)):
            ax, ay = anchor(centre)
            d = (ax - x) ** 2 + (ay - y) ** 2
            assert d != best_d[slot]  # the layouts below avoid ties
            if d < best_d[slot]:
                best[slot], best_d[slot] = sid, d
    return best


def _mix32(h):
    """lowbias32 (kernels/rng.py), on Python ints."""
    h ^= h >> 16
    h = (h * 0x7FEB352D) & 0xFFFFFFFF
    h ^= h >> 15
    h = (h * 0x846CA68B) & 0xFFFFFFFF
    return h ^ (h >> 16)


def hash_chain(seed, *words):
    """The hash chain of kernels/rng.py over any number of words: ``hash_chain(s, r, t, a, p)``
    is ``hash5``, and ``hash_suffix(hash5(...), i, q)`` continues it with two more words."""
    h = _mix32((seed & 0xFFFFFFFF) ^ 0x9E3779B9)
    for word in words:
        h = _mix32(h ^ (word & 0xFFFFFFFF))
    return h


def pick_key(w, agent, item, step):
    """CompositeSingleCarry's order over items (WORLD.md, PURPOSE_CHOICE): the agent's draw
    (arena seed, 0, step, local agent, PURPOSE_CHOICE), continued by the local item and 0."""
    A, I = w.dims.agents_per_arena, w.dims.items_per_arena
    seed = int(w.arena_seeds[agent // A])
    return hash_chain(seed, 0, step, agent % A, rng.PURPOSE_CHOICE, item % I, 0)


def test_the_host_hash_chain_is_rngs_hash5():
    for key in [(0, 0, 0, 0, 0), (11, 0, 3, 7, rng.PURPOSE_CHOICE), (2**31 - 1, 5, 12000, 99, 40)]:
        assert hash_chain(*key) == int(rng.hash5_np(*key))


# ---- NeighbourObjects -----------------------------------------------------------------------


def test_neighbour_objects_senses_items_within_r_cells(w, R):
    item_cell = (2, 3)
    put_item(w, FOOD[0], *in_cell(*item_cell))
    # The own cell and the four corners of the (2R+1)^2 block are in range; R + 1 cells away,
    # straight or diagonally, is not.
    offsets = [(0, 0), (R, R), (-R, -R), (R, -R), (-R, R), (R + 1, 0), (0, -(R + 1)), (R + 1, R + 1)]
    for a, (dx, dy) in enumerate(offsets):
        put_agent(w, a, *in_cell(item_cell[0] + dx, item_cell[1] + dy, *far_side(dx, dy)))
    settle(w)
    expected = [S if max(abs(dx), abs(dy)) <= R else F for dx, dy in offsets]
    assert expected.count(F) == 3
    assert probe(w, range(8), "NeighbourObjects", "Food") == expected
    assert probe(w, range(8), "NeighbourObjects", "Debris") == [F] * 8


def test_neighbour_objects_static_range_and_the_nearest_by_anchor(w, R):
    agents = list(range(2 * PER_ARENA))
    forget(w, agents)
    # Hub (cell (5, 5)): R cells away diagonally and straight, then R + 1.
    hub = [(5 - R, 5 - R), (5 + R, 5), (5 - R - 1, 5), (5, 5 + R + 1)]
    # Obstacle block x 7..9, y 0..2: R and R + 1 cells from its edges.
    obstacle = [(7 - R, 1), (6 - R, 1), (8, 2 + R), (8, 3 + R)]
    for a, c in enumerate(hub + obstacle):
        put_agent(w, a, *in_cell(*c))
    # Both sites in range (cells (1, 1) and (3, 1) around (2, 1)). The first agent's nearest
    # anchor is site A's, though site B's centre is nearer; the second's is site B's.
    put_agent(w, ARENA1, -25.5, -35.0)
    put_agent(w, ARENA1 + 1, -22.0, -35.0)
    settle(w)
    assert probe(w, range(4), "NeighbourObjects", "Hub") == [S, S, F, F]
    assert [memory(w, a)[MEM_HUB] for a in range(4)] == [HUB, HUB, -1, -1]
    assert probe(w, range(4, 8), "NeighbourObjects", "Obstacles") == [S, F, S, F]
    assert [memory(w, a)[MEM_OBSTACLES] for a in range(4, 8)] == [RANGE_OBSTACLE, -1, RANGE_OBSTACLE, -1]
    assert probe(w, [ARENA1, ARENA1 + 1], "NeighbourObjects", "Sites") == [S, S]
    assert memory(w, ARENA1) == [-1, SITE_A, -1] and memory(w, ARENA1 + 1) == [-1, SITE_B, -1]
    # Every cell of the arena, against the host reference: each typed query, and the query
    # without argument, which stores the nearest object of every type sensed.
    points = [in_cell(cx, cy, 0.37, 0.71) for cy in range(RANGE_CELLS) for cx in range(RANGE_CELLS)]
    seen = set()
    for start in range(0, len(points), len(agents)):
        batch = points[start : start + len(agents)]
        ids = agents[: len(batch)]
        for a, (x, y) in zip(ids, batch):
            put_agent(w, a, x, y)
        settle(w)
        refs = [nearest_statics(x, y, R) for x, y in batch]
        forget(w, ids)
        probe(w, ids, "NeighbourObjects")
        assert [memory(w, a) for a in ids] == refs
        forget(w, ids)
        for slot, obj in ((MEM_HUB, "Hub"), (MEM_SITES, "Sites"), (MEM_OBSTACLES, "Obstacles")):
            assert probe(w, ids, "NeighbourObjects", obj) == [S if ref[slot] >= 0 else F for ref in refs]
            assert [memory(w, a)[slot] for a in ids] == [ref[slot] for ref in refs]
        seen.update(tuple(ref) for ref in refs)
    # The sweep met both sites as the nearest one, and cells that sense nothing static.
    assert {ref[MEM_SITES] for ref in seen} == {-1, SITE_A, SITE_B} and (-1, -1, -1) in seen


def test_range_sensing_stays_in_the_arena_and_on_the_grid(w, R):
    forget(w, range(2 * PER_ARENA))
    # Agent 0 at the west edge: a row-major index running off the row would reach the east end
    # of the row below, where food lies.
    put_agent(w, 0, *in_cell(0, 4, 0.1, 0.5))
    put_item(w, FOOD[0], *in_cell(9, 3, 0.9, 0.5))
    # Agent 1 in the top row: the next rows' indices are arena 1's bottom row, with its food.
    put_agent(w, 1, *in_cell(4, 9))
    put_item(w, ITEMS1 + FOOD[1], *in_cell(4, 0))
    # Agent 2 next to arena 1's food (same coordinates, other arena); arena 1's agent at the
    # same place senses it.
    put_agent(w, 2, *in_cell(5, 2))
    put_agent(w, ARENA1, *in_cell(5, 2))
    put_item(w, ITEMS1 + FOOD[2], *in_cell(5, 3))
    # Agent 3 at the west edge too, next to site A: the obstacle block at the east end of the
    # rows below is not sensed, nor stored.
    put_agent(w, 3, *in_cell(0, 2))
    # Agent 4 in the top row, under the obstacle of arena 1's bottom rows (static objects are
    # shared by the arenas, so only the arena boundary keeps them out).
    put_agent(w, 4, *in_cell(8, 9, 0.5, 0.9))
    # Arena 1's agent in its corner cell: an index running off the grid would reach arena 0's
    # last cells, with arena 0's parked food.
    put_agent(w, ARENA1 + 1, *in_cell(0, 0, 0.1, 0.1))
    settle(w)
    assert probe(w, [0, 1, 2, ARENA1, ARENA1 + 1], "NeighbourObjects", "Food") == [F, F, F, S, F]
    assert probe(w, [3, 4], "NeighbourObjects", "Obstacles") == [F, F]
    assert probe(w, [3, 4], "NeighbourObjects", "Sites") == [S, F]
    assert probe(w, [3, 4], "NeighbourObjects", "Hub") == [F, F]
    assert memory(w, 3) == [-1, SITE_A, -1] and memory(w, 4) == [-1, -1, -1]
    probe(w, [4], "NeighbourObjects")  # stores every static type sensed: none
    assert memory(w, 4) == [-1, -1, -1]


# ---- CompositeSingleCarry -------------------------------------------------------------------


def test_single_carry_reaches_r_cells_and_not_r_plus_1(w, R):
    # Agent 0 has one food R cells away (diagonally) and one R + 1 away; agent 1 only one R + 1
    # away.
    put_agent(w, 0, *in_cell(3, 3))
    put_item(w, FOOD[0], *in_cell(3 + R, 3 - R, *far_side(R, -R)))
    put_item(w, FOOD[1], *in_cell(3 - R - 1, 3 + R, *far_side(-R - 1, R)))
    put_agent(w, 1, *in_cell(7, 5))
    put_item(w, FOOD[2], *in_cell(7, 5 - R - 1, *far_side(0, -R - 1)))
    settle(w)
    assert probe(w, [0, 1], "CompositeSingleCarry", "Food") == [S, F]
    resolve(w)
    assert [int(w.state.item_carrier[i]) for i in FOOD[:3]] == [0, -1, -1]
    assert int(w.state.agent_ncarry[0]) == 1 and int(w.state.agent_ncarry[1]) == 0
    assert w.invariants.check() == []


def test_single_carry_chooses_by_the_per_agent_hash(w, R):
    # Five fitting food items in range of the agent, one out of range, a heavy food that does
    # not fit and a debris of the wrong type in range; the same layout in arena 1, whose seed
    # gives another order.
    layout = {
        FOOD[0]: (0, 0), FOOD[1]: (R, R), FOOD[2]: (-R, 0), FOOD[3]: (0, -R), FOOD[5]: (-R, R),
        FOOD[4]: (R + 1, -R), HEAVY[0]: (0, R), DEBRIS[0]: (R, 0),
    }
    candidates = [FOOD[0], FOOD[1], FOOD[2], FOOD[3], FOOD[5]]
    home = (3, 3)
    chosen = []
    for step in range(6):
        w = fresh_range_lab(R)
        for first_agent, first_item in ((0, 0), (ARENA1, ITEMS1)):
            put_agent(w, first_agent, *in_cell(*home))
            for i, (dx, dy) in layout.items():
                put_item(w, first_item + i, *in_cell(home[0] + dx, home[1] + dy, *far_side(dx, dy)))
        settle(w)
        assert probe(w, [0, ARENA1], "CompositeSingleCarry", "Food", step) == [S, S]
        resolve(w, step)
        for a, first_item in ((0, 0), (ARENA1, ITEMS1)):
            items = [first_item + i for i in candidates]
            expected = min(items, key=lambda it: (pick_key(w, a, it, step), it))
            assert int(w.state.agent_carry[a, 0]) == expected
            assert int(w.state.item_carrier[expected]) == a
            assert int(w.state.agent_ncarry[a]) == 1
            chosen.append(expected - first_item)
        assert w.invariants.check() == []
    # The hash, not the id or the distance, decides: the choices differ from step to step.
    assert len(set(chosen)) >= 3


# ---- CompositePickCue -----------------------------------------------------------------------


def test_pick_cue_takes_the_nearest_cue_in_range(w, R):
    # Cues (where their droppers stood) around the pickers' cell (4, 3): X carries site A,
    # R cells north (scanned after Y); Y carries site B, R cells south-west; Z carries the hub,
    # R + 1 cells east, the nearest of all for the third picker but out of its range.
    cues = {
        "X": ((-9.0, -11.0 + 10 * R), "Sites", SITE_A),
        "Y": ((-1.0 - 10 * R, -11.0 - 10 * R), "Sites", SITE_B),
        "Z": ((10.0 * R + 0.5, -15.0), "Hub", HUB),
    }
    droppers = {"X": 5, "Y": 6, "Z": 7}
    for name, ((x, y), _obj, sid) in cues.items():
        a = droppers[name]
        put_agent(w, a, x, y)
        if sid != HUB:
            w.state.agent_memory[a, MEM_SITES] = sid
    settle(w)
    assert probe(w, [5, 6], "CompositeDropCue", "Sites") == [S, S]
    assert probe(w, [7], "CompositeDropCue", "Hub") == [S]
    resolve(w)
    for (x, y), _obj, sid in cues.values():
        cx, cy = cell_of(x, y)
        assert int(w.field.cell_cue[cy * RANGE_CELLS + cx]) == sid
    for a in droppers.values():
        put_agent(w, a, *RANGE_AGENT_PARK)
    pickers = {0: (-5.0, -10.5), 1: (-9.5, -19.5), 2: (-0.1, -15.0), ARENA1: (-5.0, -10.5)}
    for a, p in pickers.items():
        put_agent(w, a, *p)
    forget(w, pickers)
    settle(w)

    def nearest(p, in_range_only=True):
        def d2(name):
            (x, y), _obj, _sid = cues[name]
            return (x - p[0]) ** 2 + (y - p[1]) ** 2

        names = [n for n in cues if not in_range_only or chebyshev(cell_of(*cues[n][0]), cell_of(*p)) <= R]
        return min(names, key=d2) if names else None

    expected = {a: nearest(p) for a, p in pickers.items() if a < ARENA1}
    assert expected[0] == "X" and expected[1] == "Y"
    assert nearest(pickers[2], in_range_only=False) == "Z" != expected[2]
    assert probe(w, list(pickers), "CompositePickCue", "Cue", step=1) == [S, S, S, F]  # arena 1 has no cues
    for a, name in expected.items():
        (x, y), _obj, sid = cues[name]
        assert memory(w, a) == ([-1, sid, -1] if sid != HUB else [HUB, -1, -1])
        px, py = pickers[a]
        n = math.hypot(x - px, y - py)
        assert heading(w, a) == pytest.approx(((x - px) / n, (y - py) / n), abs=1e-6)
    assert memory(w, ARENA1) == [-1, -1, -1] and heading(w, ARENA1) == (1.0, 0.0)


# ---- CompositeReceiveSignal -----------------------------------------------------------------


def test_receive_signal_takes_the_lowest_id_sender_in_range(w, R):
    # Around cell (3, 4): agent 0 broadcasts the obstacle R + 1 cells east; agent 1 (a
    # receiver) broadcasts site A itself; agent 2 broadcasts site B from the last cell scanned
    # (R, R), agent 3 the hub from the first (-R, -R); agent 4 (a receiver) shares agent 1's
    # cell and sends nothing; agent 5 (a receiver) is within R of agent 3 only; arena 1's agent
    # stands in agent 1's cell.
    cells = {0: (4 + R, 4), 1: (3, 4), 2: (3 + R, 4 + R), 3: (3 - R, 4 - R), 4: (3, 4), 5: (3 - R, 4 - 2 * R),
             ARENA1: (3, 4)}
    for a, c in cells.items():
        put_agent(w, a, *in_cell(*c, 0.3 + 0.05 * (a % 8), 0.6))
    settle(w)
    signals = {0: ("Obstacles", MEM_OBSTACLES, RANGE_OBSTACLE), 1: ("Sites", MEM_SITES, SITE_A),
               2: ("Sites", MEM_SITES, SITE_B), 3: ("Hub", MEM_HUB, HUB)}
    for a, (obj, slot, sid) in signals.items():
        w.state.agent_memory[a, slot] = sid
        assert probe(w, [a], "CompositeSendSignal", obj) == [S]
    resolve(w)  # publishes the signals
    assert [int(w.state.agent_signal[a]) for a in range(PER_ARENA)] == [RANGE_OBSTACLE, SITE_A, SITE_B, HUB, -1, -1,
                                                                        -1, -1]
    everyone = list(range(2 * PER_ARENA))
    forget(w, everyone)
    # Host reference: the lowest id of the other agents of the arena within R cells that
    # broadcast, and its object in the slot of its type.
    where = {a: cells.get(a, cell_of(*RANGE_AGENT_PARK)) for a in everyone}
    expected_status, expected_memory = [], []
    for a in everyone:
        senders = [b for b in signals if b != a and b // PER_ARENA == a // PER_ARENA
                   and chebyshev(where[a], where[b]) <= R]
        mem = [-1, -1, -1]
        if senders:
            _obj, slot, sid = signals[min(senders)]
            mem[slot] = sid
        expected_status.append(S if senders else F)
        expected_memory.append(mem)
    # The design: agent 1 takes agent 2's site B (not its own site A, not agent 0's obstacle out
    # of range, not agent 3's hub scanned first); agent 4 takes agent 1's; agent 5 agent 3's.
    assert expected_memory[1] == [-1, SITE_B, -1] and expected_memory[4] == [-1, SITE_A, -1]
    assert expected_memory[5] == [HUB, -1, -1] and expected_status[ARENA1] == F
    assert probe(w, everyone, "CompositeReceiveSignal", "Signal", step=1) == expected_status
    assert [memory(w, a) for a in everyone] == expected_memory
    forget(w, everyone)
    assert probe(w, everyone, "NeighbourObjects", "Signal", step=1) == expected_status


# ---- the genome exchange --------------------------------------------------------------------

TRIGGER = 3
SEED = 12345


@functools.lru_cache(maxsize=None)
def _evolution(exchange_range):
    from gebt.config import config_from_dict
    from gebt.evolution.geese import Evolution

    return Evolution(config_from_dict({"task": "foraging"}, [
        "arenas=2", "evolution.agents=12", "record_every=10", f"seed={SEED}", f"ge.trigger={TRIGGER}",
        f"world.exchange_range={exchange_range}",
    ]))


def _exchange_cells(r):
    """Cells of the 24 agents (arena 0: 0..11, arena 1: 12..23) on the 10 x 10 grid."""
    return [
        # Arena 0: a group around (4, 4) with more candidates than slots, some at r + 1.
        (4, 4), (4, 4), (4 + r, 4 + r), (4 - r, 4), (4, 4 + r + 1), (4 + r + 1, 4 - r), (4 - r, 4 - r),
        # A pair in the top row (the arena boundary above it), then one r + 1 further on.
        (0, 9), (r, 9), (2 * r + 1, 9),
        # The east end of one row and the west end of the next: far apart.
        (9, 5), (0, 6),
        # Arena 1: the same place as arena 0's group, another group.
        (4, 4), (4, 4), (4 + r, 4), (4, 4 - r), (4 - r, 4 + r), (4 + r + 1, 4), (4 - r - 1, 4 - r - 1), (4, 4 + r),
        # Its bottom row (across the boundary from arena 0's top row), and a column at the edge.
        (0, 0), (9, 9), (9, 9 - r), (9, 9 - r - 1),
    ]



def test_a_full_buffer_keeps_the_lower_priority_whatever_the_ids(ti_cpu):
    # One slot (trigger 1) and two candidates: the one met first, in the neighbour cell the
    # scan visits first, has the higher id and the lower priority, so it must stay; a later,
    # lower-id sender with a higher priority must not replace it (mutation run of 76983ff:
    # the full buffer's test read `h != largest and b < its id` and survived).
    from gebt.kernels.geese import PURPOSE_EXCHANGE, RULE_REPOSITORY, GenomeExchange

    evo = _evolution(1)
    w = evo.world
    n = evo.n_agents
    g = GenomeExchange(w.state, w.field, w.fitness, repo_size=1, exchange_range=1)
    g.configure(0.9, 1.0, 1.0, 1.0, 1, SEED, rule=RULE_REPOSITORY, stall_steps=100, min_generation_steps=200, lifetime=0,
                w_feedback=0.0, w_progress=0.0)
    # Receiver 0 at cell (4, 4) with sender 1; sender 5 at (3, 3), the offset (-1, -1) the scan
    # takes first. Everyone else of arena 0 along the far top row, arena 1 in its corner.
    top = [(c, 9) for c in range(9)]
    cells = [(4, 4), (4, 4), *top[:3], (3, 3), *top[3:]] + [(0, 0)] * 12
    assert len(cells) == n and cells[5] == (3, 3)
    prio = {b: {t: int(rng.hash5_np(SEED, 0, t, b, PURPOSE_EXCHANGE)) for t in range(1, 40)} for b in (1, 5)}
    step = next(t for t in range(1, 40) if prio[5][t] < prio[1][t])
    xy = np.array([in_cell(cx, cy, 0.5, 0.5) for cx, cy in cells])
    assert [cell_of(x, y) for x, y in xy] == cells
    g.start(evo.genomes(), 0)
    place_agents(evo, xy)
    g.exchange(step)
    assert g.repo_n[0] == 1 and g.senders()[0, :1].tolist() == [5]
    assert g.repo_id.to_numpy()[0, 0] == evo.genomes()[5]

@pytest.mark.parametrize("r", RADII, ids=lambda r: f"range{r}")
def test_exchange_takes_the_agents_within_range_by_priority(ti_cpu, r):
    from gebt.kernels.geese import PURPOSE_EXCHANGE

    evo = _evolution(r)
    g = evo.geese
    n, per = evo.n_agents, evo.agents_per_arena
    L = evo.world.layout
    assert (n, per, L.nx, L.ny, L.cell, L.x_min, L.y_min) == (24, 12, 10, 10, 10, -50.0, -50.0)
    cells = _exchange_cells(r)
    # Anywhere inside each cell: the exchange works on cells, not distances.
    frac = np.random.default_rng(r).uniform(0.05, 0.95, (n, 2))
    xy = np.array([in_cell(cx, cy, fx, fy) for (cx, cy), (fx, fy) in zip(cells, frac)])
    assert [cell_of(x, y) for x, y in xy] == cells
    g.start(evo.genomes(), 0)
    s = evo.world.state
    s.agent_x.from_numpy(np.ascontiguousarray(xy[:, 0], np.float32))
    s.agent_y.from_numpy(np.ascontiguousarray(xy[:, 1], np.float32))
    evo.world.field.rebuild()
    step = 7
    listed = g.exchange(step)

    genome, fitness = evo.genomes(), evo.fitness()
    expected = {}
    for a in range(n):
        candidates = [b for b in range(n) if b != a and b // per == a // per and chebyshev(cells[a], cells[b]) <= r]
        # Priority: the lowest hash of (seed, receiver, step, sender); senders never tie
        # (test_geese.py: a bijection of the sender), so the id in the sort key is a formality.
        prio = {b: int(rng.hash5_np(SEED, a, step, b, PURPOSE_EXCHANGE)) for b in candidates}
        expected[a] = (len(candidates), sorted(candidates, key=lambda b: (prio[b], b))[:TRIGGER])
    counts = [c for c, _ in expected.values()]
    assert max(counts) > TRIGGER and 0 < min(c for c in counts if c > 0) < TRIGGER and 0 in counts
    # The hash order is not the id order for some receiver with more candidates than slots.
    assert any(c > TRIGGER and chosen != sorted(chosen) for c, chosen in expected.values())

    repo_n, senders = g.repo_n.to_numpy(), g.senders()
    ids, fits = g.repo_id.to_numpy(), g.repo_fit.to_numpy()
    for a, (_count, chosen) in expected.items():
        k = len(chosen)
        assert repo_n[a] == k, a
        assert senders[a, :k].tolist() == chosen, a
        assert ids[a, :k].tolist() == genome[chosen].tolist(), a
        assert fits[a, :k].tolist() == fitness[chosen].tolist(), a
    flagged, kinds = np.empty(listed, np.int32), np.empty(listed, np.int32)
    g.flagged_list(flagged, kinds, listed)
    assert sorted(flagged.tolist()) == [a for a, (_c, chosen) in expected.items() if len(chosen) == TRIGGER]
    assert g.exchanges[None] == sum(len(chosen) for _c, chosen in expected.values())
