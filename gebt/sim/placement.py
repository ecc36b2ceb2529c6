"""Where everything starts: the static layout of a world and the placement of its agents and items.

Pure numpy, no Taichi: these functions return arrays, and :class:`gebt.sim.world.World` uploads
them. Draws use the device's counter-based hash (:mod:`gebt.kernels.rng_host`, the numpy mirror
of :mod:`gebt.kernels.rng`) keyed by (arena seed, 0 for agents, 1 for items or 2 for a group's
weight, ``STEP_SETUP``, index, purpose), vectorised over all arenas at once:

- agents start at a hub (round robin over the tile's hubs, at its centre) or uniformly in their
  tile; headings are uniform; every agent remembers its home hub (the one it starts at, or the
  nearest of its tile);
- item groups: at the tile's sites (round robin) or hubs (round robin), plus a normal(0, spread)
  offset per axis, or uniformly in the tile; kept inside the world; a ``[min, max]`` weight is
  drawn once per run; an item's home hub is the nearest of its tile.

Agents and items are laid out tile-major (agent ``j`` of an arena is in tile
``j // agents_per_tile``; items by tile, then group, then index within the group).
"""

import dataclasses
import math

import numpy as np

from gebt.kernels import bytecode as bc
from gebt.kernels import rng_host as rng

# What a static object is, per tile in this order: hubs, then sites, then obstacles.
STATIC_HUB = 0
STATIC_SITE = 1
STATIC_OBSTACLE = 2

_EDGE = 1e-3  # positions are kept this far inside the grid's upper edges


class Layout:
    """Static layout of a world: the grid, the static objects, and per-tile item groups."""

    def __init__(self, cfg):
        w = cfg.world
        self.tile_w, self.tile_h = w.size
        self.tiles_x, self.tiles_y = w.tiles
        self.n_tiles = self.tiles_x * self.tiles_y
        self.cell = w.cell_size
        self.width = self.tile_w * self.tiles_x
        self.height = self.tile_h * self.tiles_y
        self.nx = max(1, math.ceil(self.width / self.cell - 1e-9))
        self.ny = max(1, math.ceil(self.height / self.cell - 1e-9))
        self.x_min = -self.width / 2.0
        self.y_min = -self.height / 2.0
        self.x_max = self.x_min + self.nx * self.cell  # the grid may overhang a partial cell
        self.y_max = self.y_min + self.ny * self.cell
        # Tile centres, row-major (tile t = ty * tiles_x + tx).
        tx, ty = np.meshgrid(np.arange(self.tiles_x), np.arange(self.tiles_y))
        self.tile_cx = (self.x_min + (tx.ravel() + 0.5) * self.tile_w).astype(np.float64)
        self.tile_cy = (self.y_min + (ty.ravel() + 0.5) * self.tile_h).astype(np.float64)
        # Static objects per tile: hubs, then sites, then obstacles.
        per_tile = [(STATIC_HUB, bc.OBJ_HUB, d) for d in w.hubs]
        per_tile += [(STATIC_SITE, bc.OBJ_SITES, d) for d in w.sites]
        per_tile += [(STATIC_OBSTACLE, bc.OBJ_OBSTACLES, d) for d in w.obstacles]
        self.n_hubs, self.n_sites = len(w.hubs), len(w.sites)
        self.per_tile = len(per_tile)
        T = self.n_tiles
        self.static_kind = np.tile(np.array([p[0] for p in per_tile], np.int32), T)  # STATIC_*
        self.static_type = np.tile(np.array([p[1] for p in per_tile], np.int32), T)
        rel_x = np.array([p[2].position[0] for p in per_tile], np.float64)
        rel_y = np.array([p[2].position[1] for p in per_tile], np.float64)
        self.static_x = (self.tile_cx[:, None] + rel_x[None, :]).ravel()
        self.static_y = (self.tile_cy[:, None] + rel_y[None, :]).ravel()
        self.static_r = np.tile(np.array([p[2].radius for p in per_tile], np.float64), T)
        self.n_static = len(self.static_type)
        self.hub_rel = np.stack([rel_x[: self.n_hubs], rel_y[: self.n_hubs]], 1)
        # Traps are not static objects (nothing senses, remembers or drops at them): only
        # their footprints, per tile, which catch agents (WorldConfig.traps).
        self.trap_x = (self.tile_cx[:, None] + np.array([d.position[0] for d in w.traps])[None, :]).ravel()
        self.trap_y = (self.tile_cy[:, None] + np.array([d.position[1] for d in w.traps])[None, :]).ravel()
        self.trap_r = np.tile(np.array([d.radius for d in w.traps], np.float64), T)
        self.solid_obstacles = bool(w.solid_obstacles and w.obstacles)
        self.site_rel = np.stack([rel_x[self.n_hubs : self.n_hubs + self.n_sites], rel_y[self.n_hubs : self.n_hubs + self.n_sites]], 1)
        self.items = w.items

    def hub_id(self, tile, k):
        """Static id of hub ``k`` of ``tile``."""
        return tile * self.per_tile + k

    def max_carry(self, capacity):
        """How many items one agent can carry at most (strict remaining-capacity rule)."""
        weights = [g.weight[0] for g in self.items if g.weight[0] < capacity]
        if not weights:
            return 1
        wmin, n, rem = min(weights), 0, capacity
        while rem > wmin and n < 16:
            n, rem = n + 1, rem - wmin
        return max(n, 1)

    def item_counts(self, agents_per_tile):
        """Items per tile of each item group (a group without a count has one per agent)."""
        return [g.count if g.count is not None else int(agents_per_tile) for g in self.items]


@dataclasses.dataclass(frozen=True)
class Placement:
    """Start positions of K arenas (one row each): A agents and I items per arena.

    ``agent_x``, ``agent_y``, ``agent_heading`` (radians): float64 [K, A]; ``agent_home``: the
    home hub's static id, int64 [K, A]; ``item_x``, ``item_y``, ``item_weight``: float64
    [K, I]; ``item_type``: ``bc.OBJ_FOOD`` or ``bc.OBJ_DEBRIS``, int32 [I] (the same in every
    arena); ``item_home``: int64 [K, I]."""

    agent_x: np.ndarray
    agent_y: np.ndarray
    agent_heading: np.ndarray
    agent_home: np.ndarray
    item_x: np.ndarray
    item_y: np.ndarray
    item_type: np.ndarray
    item_weight: np.ndarray
    item_home: np.ndarray


def arena_seeds(seed, runs):
    """The seed of each run (arena) under master seed ``seed``: int64 [len(runs)]."""
    return rng.derive_seed(seed, np.asarray(list(runs), np.int64)).reshape(-1)


def _uniform(seed, index, kind, purpose):
    return rng.uniform_np(seed, index, rng.STEP_SETUP, kind, purpose).astype(np.float64)


def _normal(seed, index, kind, purpose):
    return rng.normal_np(seed, index, rng.STEP_SETUP, kind, purpose)


def clip_to_world(layout, x, y):
    """``(x, y)`` kept inside the world's grid."""
    L = layout
    return np.clip(x, L.x_min, L.x_max - _EDGE), np.clip(y, L.y_min, L.y_max - _EDGE)


def nearest_hub(layout, tile, x, y):
    """The static id of the hub of ``tile`` nearest to ``(x, y)`` (elementwise; the first of
    equally near ones)."""
    L = layout
    best = np.zeros(np.shape(x), np.int64)
    best_d = np.full(np.shape(x), np.inf)
    for k in range(L.n_hubs):
        dx = x - (L.tile_cx[tile] + L.hub_rel[k, 0])
        dy = y - (L.tile_cy[tile] + L.hub_rel[k, 1])
        d = dx * dx + dy * dy
        better = d < best_d
        best = np.where(better, k, best)
        best_d = np.where(better, d, best_d)
    return L.hub_id(tile, best)


def place_agents(layout, seeds, agents_per_tile, start, truncate_positions=False):
    """Agents of every arena (``seeds``: the arena seeds, [K]): ``(x, y, heading, home)``, each
    [K, A] with A = ``agents_per_tile * layout.n_tiles``. ``start``: ``"hub"`` or ``"uniform"``;
    ``truncate_positions``: integer positions (the 2019 code's ``randint`` placement)."""
    L = layout
    seeds = np.asarray(seeds, np.int64)[:, None]
    K, n_tile = seeds.shape[0], int(agents_per_tile)
    A = n_tile * L.n_tiles
    j = np.arange(A)[None, :]
    tile = j // n_tile
    within = j % n_tile
    if start == "hub":
        hub = within % L.n_hubs
        x = L.tile_cx[tile] + L.hub_rel[hub, 0]
        y = L.tile_cy[tile] + L.hub_rel[hub, 1]
        x, y = np.broadcast_to(x, (K, A)), np.broadcast_to(y, (K, A))
        home = np.broadcast_to(L.hub_id(tile, hub), (K, A))
    else:
        x = L.tile_cx[tile] + (_uniform(seeds, j, 0, rng.PURPOSE_PLACE_X) - 0.5) * L.tile_w
        y = L.tile_cy[tile] + (_uniform(seeds, j, 0, rng.PURPOSE_PLACE_Y) - 0.5) * L.tile_h
        home = nearest_hub(L, np.broadcast_to(tile, (K, A)), x, y)
    x, y = clip_to_world(L, x, y)
    if truncate_positions:
        # Integer positions from the start, uniform over the integers as the 2019 code's
        # randint(-w/2, w/2) draws them (sf/model.py create_agents).
        x, y = np.floor(x), np.floor(y)
    heading = _uniform(seeds, j, 0, rng.PURPOSE_HEADING) * (2.0 * math.pi)
    heading = np.broadcast_to(heading, (K, A))
    return x, y, heading, home


def place_items(layout, seeds, counts):
    """Items of every arena: ``(x, y, type, weight, home)``; ``counts``: items per tile of
    each of ``layout.items`` (:meth:`Layout.item_counts`). ``type`` is [I], the rest [K, I]
    with I = ``sum(counts) * layout.n_tiles``."""
    L = layout
    arena = np.asarray(seeds, np.int64)
    seeds = arena[:, None]
    K = seeds.shape[0]
    per_tile = sum(counts)
    I = per_tile * L.n_tiles
    idx = np.arange(I)
    it_tile = idx // max(per_tile, 1)
    it_within = idx % max(per_tile, 1)
    it_x = np.zeros((K, I))
    it_y = np.zeros((K, I))
    it_type = np.zeros(I, np.int32)
    it_w = np.zeros((K, I))
    lo = 0
    for gi, (g, count) in enumerate(zip(L.items, counts)):
        sel = (it_within >= lo) & (it_within < lo + count)
        m = (it_within[sel] - lo)[None, :]
        t = it_tile[sel][None, :]
        ii = idx[sel][None, :]
        if g.placement == "uniform":
            gx = L.tile_cx[t] + (_uniform(seeds, ii, 1, rng.PURPOSE_PLACE_X) - 0.5) * L.tile_w
            gy = L.tile_cy[t] + (_uniform(seeds, ii, 1, rng.PURPOSE_PLACE_Y) - 0.5) * L.tile_h
        else:
            rel = L.site_rel if g.placement == "site" else L.hub_rel
            k = m % len(rel) if g.site is None or g.placement != "site" else np.full_like(m, g.site)
            gx = L.tile_cx[t] + rel[k, 0]
            gy = L.tile_cy[t] + rel[k, 1]
            if g.spread > 0:
                gx = gx + g.spread * _normal(seeds, ii, 1, rng.PURPOSE_SPREAD_X)
                gy = gy + g.spread * _normal(seeds, ii, 1, rng.PURPOSE_SPREAD_Y)
        it_x[:, sel] = np.broadcast_to(gx, (K, int(sel.sum())))
        it_y[:, sel] = np.broadcast_to(gy, (K, int(sel.sum())))
        it_type[sel] = bc.OBJ_FOOD if g.type == "food" else bc.OBJ_DEBRIS
        wlo, whi = g.weight
        if wlo == whi:
            w = np.full((K, 1), wlo)
        else:
            u = _uniform(arena[:, None], gi, 2, rng.PURPOSE_WEIGHT)
            if float(wlo).is_integer() and float(whi).is_integer():
                w = wlo + np.floor(u * (whi - wlo + 1))
            else:
                w = wlo + u * (whi - wlo)
        it_w[:, sel] = w
        lo += count
    it_x, it_y = clip_to_world(L, it_x, it_y)
    item_home = nearest_hub(L, np.broadcast_to(it_tile[None, :], (K, I)), it_x, it_y)
    return it_x, it_y, it_type, it_w, item_home


def place(layout, seeds, agents_per_tile, start, counts=None, truncate_positions=False):
    """Agents and items of every arena from its seed (``seeds``: [K]): a :class:`Placement`.
    ``counts`` defaults to :meth:`Layout.item_counts` of ``agents_per_tile``."""
    if counts is None:
        counts = layout.item_counts(agents_per_tile)
    x, y, heading, home = place_agents(layout, seeds, agents_per_tile, start, truncate_positions)
    it_x, it_y, it_type, it_w, it_home = place_items(layout, seeds, counts)
    return Placement(x, y, heading, home, it_x, it_y, it_type, it_w, it_home)
