"""The world on the host: build it from a config, place everything, and drive the steps.

A :class:`World` is K arenas (independent copies of the task world) in one set of Taichi arrays.
Each arena is one *run*: its seed is derived from the config seed and the run index
(:func:`gebt.kernels.rng.derive_seed`), every random draw of the run is keyed by that seed, and
nothing crosses between arenas, so a run gives bit-identical results alone or batched with
any other runs, on any number of threads.

Layout: the arena is a grid of ``world.tiles`` copies of the task's tile (``world.size``); each
tile has its own hubs, sites, obstacles, items and agents (counts are per tile). Static objects
are shared by all arenas; agents and items are per arena. Placement (host, vectorised numpy
over all arenas at once, with the same counter-based hash as the device):

- agents start at a hub (round robin over the tile's hubs, at its centre) or uniformly in their
  tile; headings are uniform; every agent remembers its home hub (the one it starts at, or the
  nearest of its tile);
- item groups: at the tile's sites (round robin) or hubs (round robin), plus a normal(0, spread)
  offset per axis, or uniformly in the tile; kept inside the world; a ``[min, max]`` weight is
  drawn once per run; an item's home hub is the nearest of its tile.

One step (:meth:`World.step`) is one kernel launch (``gebt.kernels.resolve.Resolver.step``): tick
every agent's program, resolve claims, move heavy items, account, bin for the next step.
Scores are read back only when asked (:meth:`World.scores`, every ``record_every`` steps in
:meth:`World.run`).

Public pieces for the GEESE loop (SPEC section 5), all on a built world ``w``:

``w.state``        :class:`gebt.kernels.world_state.WorldState` (agent/item/static/arena fields)
``w.field``        :class:`gebt.kernels.field.Field`: cell lists, ``agent_cell``, ``neighbour_cell``
``w.fitness``      :class:`gebt.kernels.fitness.Fitness`: ``task`` (O), ``explore`` (E),
                   ``prospective`` (P) per agent; ``w.fitness.reset(agent_ids)`` starts a new
                   generation for those agents
``w.programs``     the interpreter's :class:`gebt.kernels.interpreter.ProgramBuffer` (pass a
                   ProgramStore's buffer as ``programs=`` to share it)
``w.step()``       one step; ``w.step_index`` is the next step's number
``w.fitness_numpy()``  O, E, P as numpy arrays
"""

import contextlib
import math
import os
import sys

# Taichi prints a banner on import and a line on ti.init to stdout, which would corrupt the
# commands' --json output: no banner, and the init line goes to stderr (init_taichi).
os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")

import numpy as np  # noqa: E402

from gebt.errors import GebtError, InternalError  # noqa: E402
from gebt.kernels import bytecode as bc  # noqa: E402
from gebt.kernels import rng  # noqa: E402
from gebt.kernels.world_state import MEM_HUB, MEM_OBSTACLES, MEM_SITES, WEIGHT_SCALE  # noqa: E402

_TI_STATE = {"initialised": False, "args": None}


class InvariantError(RuntimeError):
    """A world invariant failed (a bug in the world, never a user error)."""


def init_taichi(arch="cpu", threads=0, debug=False, reinit=False, profiler=False):
    """``ti.init`` once per process (later calls with other arguments are ignored, with the
    first call's settings kept). ``threads`` 0 means all cores. Returns the taichi module.

    ``reinit``: reset Taichi first (all fields and kernels are dropped) and initialise it with
    these settings; a worker that runs many jobs in one process uses it between jobs.
    """
    os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
    import taichi as ti

    if reinit and _TI_STATE["initialised"]:
        WorldCache.clear_all()  # worlds of the old runtime are gone with it
        ti.reset()
        _TI_STATE["initialised"] = False
    if _TI_STATE["initialised"]:
        return ti
    # A test session (or another caller) may have initialised Taichi already.
    try:
        from taichi.lang import impl

        if impl.get_runtime().prog is not None:
            _TI_STATE["initialised"] = True
            return ti
    except Exception:  # pragma: no cover - internal API changed
        pass
    archs = {"cpu": ti.cpu, "cuda": ti.cuda, "vulkan": ti.vulkan}
    kwargs = dict(arch=archs[arch], default_ip=ti.i32, default_fp=ti.f32, random_seed=0, log_level=ti.WARN, debug=debug,
                  kernel_profiler=bool(profiler))
    if arch == "cpu":
        kwargs["cpu_max_num_threads"] = int(threads) if threads else (os.cpu_count() or 1)
    with contextlib.redirect_stdout(sys.stderr):
        ti.init(**kwargs)
    _TI_STATE.update(initialised=True, args=kwargs)
    return ti


def taichi_init_args():
    """The keyword arguments :func:`init_taichi` passed to ``ti.init`` in this process (a copy;
    empty when it has not initialised Taichi, e.g. a test session did)."""
    return dict(_TI_STATE["args"] or {})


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
        per_tile = [(MEM_HUB, bc.OBJ_HUB, d) for d in w.hubs]
        per_tile += [(MEM_SITES, bc.OBJ_SITES, d) for d in w.sites]
        per_tile += [(MEM_OBSTACLES, bc.OBJ_OBSTACLES, d) for d in w.obstacles]
        self.n_hubs, self.n_sites = len(w.hubs), len(w.sites)
        self.per_tile = len(per_tile)
        T = self.n_tiles
        self.static_slot = np.tile(np.array([p[0] for p in per_tile], np.int32), T)
        self.static_type = np.tile(np.array([p[1] for p in per_tile], np.int32), T)
        rel_x = np.array([p[2].position[0] for p in per_tile], np.float64)
        rel_y = np.array([p[2].position[1] for p in per_tile], np.float64)
        self.static_x = (self.tile_cx[:, None] + rel_x[None, :]).ravel()
        self.static_y = (self.tile_cy[:, None] + rel_y[None, :]).ravel()
        self.static_r = np.tile(np.array([p[2].radius for p in per_tile], np.float64), T)
        self.n_static = len(self.static_type)
        self.hub_rel = np.stack([rel_x[: self.n_hubs], rel_y[: self.n_hubs]], 1)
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


def _uniform(seed, index, kind, purpose):
    return rng.uniform_np(seed, index, rng.STEP_SETUP, kind, purpose).astype(np.float64)


def _normal(seed, index, kind, purpose):
    return rng.normal_np(seed, index, rng.STEP_SETUP, kind, purpose)


class World:
    """K arenas of one task world in Taichi, with placement and the step loop.

    Args:
        cfg: a :class:`gebt.config.Config`
        runs: run indices, one arena each (default ``range(cfg.arenas)``); run r's seed is
            ``derive_seed(seed, r)``
        phase: ``"test"`` or ``"evolution"``: which agent count and start to use
        agents: agents per tile (overrides the phase's)
        start: ``"hub"`` or ``"uniform"`` (overrides the phase's)
        seed: master seed (default ``cfg.seed``)
        programs: a ``ProgramBuffer`` to tick from (default: a new one, see :meth:`set_trees`)
        debug: check the invariants after every step (default ``cfg.debug``)
        binning: ``"arena"`` or ``"atomic"`` to force one implementation of the cell sort
            (default: chosen by size, see :class:`gebt.kernels.field.Field`; results are identical)
        extra: an object whose ``@ti.func loops(step)`` runs at the end of every step's
            launch (see :meth:`set_extra`)
        serial: run the step's loops on one thread (default: for worlds of fewer than
            ``gebt.kernels.world_state.SERIAL_STEP_BELOW`` agents, where it is faster); results are the
            same either way

    Taichi must be initialised (:func:`init_taichi`) before a World is built.
    """

    def __init__(self, cfg, *, runs=None, phase="test", agents=None, start=None, seed=None, programs=None, debug=None,
                 binning=None, extra=None, serial=None):
        from gebt.kernels.behaviours import Behaviours
        from gebt.kernels.field import Field, static_cover
        from gebt.kernels.fitness import Fitness
        from gebt.kernels.invariants import Invariants
        from gebt.kernels.resolve import Resolver
        from gebt.kernels.world_state import WORLD_COMPAT, Dims, WorldState

        if phase not in ("test", "evolution"):
            raise InternalError(f"unknown phase {phase!r}")
        self.cfg = cfg
        self.phase = phase
        self.runs = np.asarray(list(range(cfg.arenas)) if runs is None else list(runs), np.int64)
        if self.runs.size == 0:
            raise InternalError("a world needs at least one run (arena)")
        self.seed = cfg.seed if seed is None else int(seed)
        if agents is None:
            agents = cfg.agents_in_test() if phase == "test" else cfg.evolution_agents()
        self.agents_per_tile = int(agents)
        self.start = start or (cfg.start_in_test() if phase == "test" else cfg.evolution_start())
        self.debug = cfg.debug if debug is None else bool(debug)
        self.layout = L = Layout(cfg)
        self.item_counts = [g.count if g.count is not None else self.agents_per_tile for g in L.items]
        K = len(self.runs)
        A = self.agents_per_tile * L.n_tiles
        I = sum(self.item_counts) * L.n_tiles
        ag = cfg.agents
        self.dims = Dims(
            n_arenas=K,
            agents_per_arena=A,
            items_per_arena=I,
            n_static=L.n_static,
            nx=L.nx,
            ny=L.ny,
            cell_size=L.cell,
            x_min=L.x_min,
            y_min=L.y_min,
            max_carry=L.max_carry(ag.capacity),
            agent_weight=ag.weight,
            agent_force=ag.force,
            agent_capacity=ag.capacity,
            boundary=cfg.world.boundary,
            sensing_radius=cfg.world.sensing_radius,
            heavy_possible=any(g.weight[1] >= ag.capacity for g in L.items),
            serial=serial,
            compat=[name for name in WORLD_COMPAT if getattr(cfg.compat, name)],
        )
        self.state = WorldState(self.dims)
        if binning not in (None, "arena", "atomic"):
            raise InternalError(f"unknown binning {binning!r}")
        self.field = Field(self.state, per_arena=None if binning is None else binning == "arena")
        self.fitness = Fitness(self.state, self.field)
        self.behaviours = Behaviours(self.state, self.field, self.fitness)
        self.invariants = Invariants(self.state)
        cover, ax, ay = static_cover(
            L.static_slot, L.static_x, L.static_y, L.static_r,
            nx=L.nx, ny=L.ny, cell_size=L.cell, x_min=L.x_min, y_min=L.y_min,
        )
        self.field.load_cover(cover)
        self._load_static(ax, ay)
        self._programs = programs
        self._interpreter = None
        self._extra = extra
        self._resolver_cls = Resolver
        self.resolver = Resolver(self.state, self.field, self.fitness)
        self.step_index = 0
        self.arena_seeds = rng.derive_seed(self.seed, self.runs).reshape(-1)
        self.place()

    # ---- sizes -------------------------------------------------------------------------------

    @property
    def n_arenas(self):
        return self.dims.n_arenas

    @property
    def n_agents(self):
        return self.dims.n_agents

    @property
    def n_items(self):
        return self.dims.n_items

    # ---- placement ---------------------------------------------------------------------------

    def _load_static(self, ax, ay):
        L = self.layout
        if L.n_static:
            f32 = np.float32
            self.state.load_static(L.static_type.astype(np.int32), L.static_x.astype(f32), L.static_y.astype(f32),
                                   L.static_r.astype(f32), ax.astype(f32), ay.astype(f32))

    def _clip(self, x, y):
        L = self.layout
        eps = 1e-3
        return np.clip(x, L.x_min, L.x_max - eps), np.clip(y, L.y_min, L.y_max - eps)

    def reseed(self, runs, seed=None):
        """Reuse this world (no recompilation) for other runs of the same size: new run
        indices (and master seed), then :meth:`place`."""
        runs = np.asarray(list(runs), np.int64)
        if runs.shape != (self.n_arenas,):
            raise InternalError(f"reseed needs {self.n_arenas} run indices, got {runs.size}")
        self.runs = runs
        if seed is not None:
            self.seed = int(seed)
        self.arena_seeds = rng.derive_seed(self.seed, self.runs).reshape(-1)
        self.place()

    def place(self):
        """(Re)place agents and items of every arena from its seed; step_index := 0."""
        L, d = self.layout, self.dims
        K, A, I = d.n_arenas, d.agents_per_arena, d.items_per_arena
        seeds = self.arena_seeds[:, None]
        n_tile = self.agents_per_tile
        # Agents.
        j = np.arange(A)[None, :]
        tile = j // n_tile
        within = j % n_tile
        if self.start == "hub":
            hub = within % L.n_hubs
            x = L.tile_cx[tile] + L.hub_rel[hub, 0]
            y = L.tile_cy[tile] + L.hub_rel[hub, 1]
            x, y = np.broadcast_to(x, (K, A)), np.broadcast_to(y, (K, A))
            home = np.broadcast_to(L.hub_id(tile, hub), (K, A))
        else:
            x = L.tile_cx[tile] + (_uniform(seeds, j, 0, rng.PURPOSE_PLACE_X) - 0.5) * L.tile_w
            y = L.tile_cy[tile] + (_uniform(seeds, j, 0, rng.PURPOSE_PLACE_Y) - 0.5) * L.tile_h
            home = self._nearest_hub(np.broadcast_to(tile, (K, A)), x, y)
        x, y = self._clip(x, y)
        if self.cfg.compat.truncate_positions:
            # Integer positions from the start, uniform over the integers as the 2019 code's
            # randint(-w/2, w/2) draws them (sf/model.py create_agents).
            x, y = np.floor(x), np.floor(y)
        heading = _uniform(seeds, j, 0, rng.PURPOSE_HEADING) * (2.0 * math.pi)
        heading = np.broadcast_to(heading, (K, A))
        # Items: tile-major, then group, then index within the group.
        per_tile = sum(self.item_counts)
        idx = np.arange(I)
        it_tile = idx // max(per_tile, 1)
        it_within = idx % max(per_tile, 1)
        it_x = np.zeros((K, I))
        it_y = np.zeros((K, I))
        it_type = np.zeros(I, np.int32)
        it_w = np.zeros((K, I))
        lo = 0
        for gi, (g, count) in enumerate(zip(L.items, self.item_counts)):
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
                u = _uniform(self.arena_seeds[:, None], gi, 2, rng.PURPOSE_WEIGHT)
                if float(wlo).is_integer() and float(whi).is_integer():
                    w = wlo + np.floor(u * (whi - wlo + 1))
                else:
                    w = wlo + u * (whi - wlo)
            it_w[:, sel] = w
            lo += count
        it_x, it_y = self._clip(it_x, it_y)
        item_home = self._nearest_hub(np.broadcast_to(it_tile[None, :], (K, I)), it_x, it_y)
        w_fx = np.round(it_w * WEIGHT_SCALE).astype(np.int64)
        if w_fx.sum(axis=1).max(initial=0) >= 2**62:
            raise GebtError("the total item weight of an arena is too large for the world's fixed-point sums")
        self._upload(x, y, heading, home, it_x, it_y, it_type, it_w, w_fx, item_home)

    def _nearest_hub(self, tile, x, y):
        L = self.layout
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

    def _upload(self, x, y, heading, home, it_x, it_y, it_type, it_w, w_fx, item_home):
        s, d = self.state, self.dims
        K, M = d.n_arenas, d.n_items
        f32, i32 = np.float32, np.int32

        def flat(a, dtype):
            return np.ascontiguousarray(np.asarray(a, dtype).ravel())

        if d.n_agents:
            s.load_agents(flat(x, f32), flat(y, f32), flat(np.cos(heading), f32), flat(np.sin(heading), f32),
                          flat(home, i32))
        heavy = np.flatnonzero(flat(w_fx, np.int64) >= d.capacity_fx).astype(i32) if M else np.zeros(0, i32)
        if heavy.size and not d.heavy_possible:  # pragma: no cover - Dims were built from the same weights
            raise InternalError("internal: heavy items in a world built without heavy-item support")
        if M:
            s.load_items(flat(np.tile(it_type, K), i32), flat(it_w, f32), flat(w_fx, i32), flat(it_x, f32),
                         flat(it_y, f32), flat(item_home, i32), np.ascontiguousarray(heavy) if heavy.size else np.zeros(1, i32),
                         int(heavy.size))
        totals = w_fx.sum(axis=1).astype(i32) if M else np.zeros(K, i32)
        s.load_arenas(flat(self.arena_seeds, i32), flat(totals, np.int64))
        self.field.clear_cues()
        self._mark_credited_at_start()
        self.resolver.settle()
        self.fitness.reset_all()  # after settle: every agent's cell is current, E = 1
        self.step_index = 0
        if self._programs is not None:
            self._programs.reset_state()

    def _mark_credited_at_start(self):
        # Items placed in their goal can never earn credit.
        self.fitness.mark_initial_credit()

    # ---- programs ----------------------------------------------------------------------------

    @property
    def programs(self):
        if self._programs is None:
            from gebt.kernels.interpreter import ProgramBuffer

            self._programs = ProgramBuffer(64, self.n_agents)
        return self._programs

    @property
    def interpreter(self):
        if self._interpreter is None:
            from gebt.kernels.interpreter import Interpreter

            self._interpreter = Interpreter(self.programs, self.behaviours)
            self.resolver = self._resolver_cls(self.state, self.field, self.fitness, self._interpreter, self._extra)
        return self._interpreter

    def set_extra(self, extra):
        """Run ``extra.loops(step)`` (a ``@ti.func`` of top-level loops, e.g. the genome
        exchange) at the end of every step, in the same kernel launch, after the binning.
        Recompiles the step kernel once."""
        self._extra = extra
        if self._interpreter is not None:
            self.resolver = self._resolver_cls(self.state, self.field, self.fitness, self._interpreter, extra)

    def set_trees(self, trees, assignment=None):
        """Give agents fixed trees: ``trees`` a list of trees (canonical JSON or Tree objects);
        agent ``a`` of every arena gets ``trees[assignment[a % A]]`` (default: tree
        ``(a % A) % len(trees)``, i.e. dealt out in turn; one tree: every agent runs it)."""
        from gebt.bt.compiler import compile_many

        if isinstance(trees, (dict, str)) or hasattr(trees, "root"):
            trees = [trees]
        code, offsets, lengths = compile_many(trees if hasattr(trees, "starts") else list(trees))
        A = self.dims.agents_per_arena
        if assignment is None:
            assignment = np.arange(A) % len(lengths)
        assignment = np.asarray(assignment, np.int64)
        if assignment.shape != (A,) or assignment.min(initial=0) < 0 or assignment.max(initial=0) >= len(lengths):
            raise InternalError(f"tree assignment must give one of {len(lengths)} trees to each of {A} agents")
        p = self.programs
        if p.capacity_words < len(code):
            p.grow(len(code), keep_words=0)
        # Upload each distinct program once (through the first agent using it) and point every
        # agent at its program: programs are shared read-only.
        T = len(lengths)
        firsts = np.array([int(np.flatnonzero(assignment == t)[0]) if np.any(assignment == t) else 0 for t in range(T)])
        used = np.array([np.any(assignment == t) for t in range(T)])
        i32 = np.int32
        p.upload(firsts[used].astype(i32), np.asarray(offsets, i32)[used], np.asarray(offsets, i32)[used],
                 np.asarray(lengths, i32)[used], np.ascontiguousarray(code, i32))
        K = self.dims.n_arenas
        p.offset.from_numpy(np.tile(np.asarray(offsets, i32)[assignment], K))
        p.length.from_numpy(np.tile(np.asarray(lengths, i32)[assignment], K))
        p.reset_state()

    # ---- stepping ----------------------------------------------------------------------------

    def step(self, n=1):
        """Advance ``n`` steps (one kernel launch each; invariants after each when debugging)."""
        interp = self.interpreter
        for _ in range(int(n)):
            self.resolver.step(interp.programs.code, self.step_index)
            self.step_index += 1
            if self.debug:
                self.check_invariants()

    def warm_up(self):
        """Compile the step and score kernels (one step, then :meth:`place` again: the world is
        as freshly placed afterwards; programs stay)."""
        self.step(1)
        self.scores()
        self.place()

    def run(self, steps, record_every=None):
        """Run ``steps`` steps; return ``(scores, final)``: ``scores[k, r]`` the task score of
        arena k after step ``(r + 1) * record_every``, ``final[k]`` after the last step."""
        every = int(record_every or self.cfg.record_every)
        records = []
        done = 0
        while done < steps:
            n = min(every - (self.step_index % every), steps - done)
            self.step(n)
            done += n
            if self.step_index % every == 0:
                records.append(self.scores())
        final = self.scores()
        scores = np.stack(records, axis=1) if records else np.zeros((self.n_arenas, 0))
        return scores, final

    def scores(self):
        """The task score of every arena, percent (numpy array of length K)."""
        return self.fitness.scores()

    def check_invariants(self):
        """Raise :class:`InvariantError` naming the failed checks, if any."""
        bad = self.invariants.check()
        if bad:
            text = ", ".join(f"{name} ({count}x, first index {first})" for name, count, first in bad)
            raise InvariantError(f"world invariant failed after step {self.step_index}: {text}")

    # ---- read-back helpers -------------------------------------------------------------------

    def fitness_numpy(self):
        """``(O, E, P)`` per agent as numpy arrays."""
        f = self.fitness
        f.compute_prospective()
        return f.task.to_numpy(), f.explore.to_numpy(), f.prospective.to_numpy()

    def agents_numpy(self):
        s = self.state
        return {
            "arena": s.agent_arena.to_numpy(), "x": s.agent_x.to_numpy(), "y": s.agent_y.to_numpy(),
            "hx": s.agent_hx.to_numpy(), "hy": s.agent_hy.to_numpy(), "ncarry": s.agent_ncarry.to_numpy(),
            "carry": s.agent_carry.to_numpy(), "carried_fx": s.agent_carried_fx.to_numpy(),
            "attached": s.agent_attached.to_numpy(), "memory": s.agent_memory.to_numpy(),
            "signal": s.agent_signal.to_numpy(), "cell": self.field.agent_cell.to_numpy(),
        }

    def items_numpy(self):
        s = self.state
        s.sync_carried()
        return {
            "arena": s.item_arena.to_numpy(), "type": s.item_type.to_numpy(), "weight": s.item_weight.to_numpy(),
            "x": s.item_x.to_numpy(), "y": s.item_y.to_numpy(), "carrier": s.item_carrier.to_numpy(),
            "attached": s.item_attached.to_numpy(), "credited": s.item_credited.to_numpy(),
            "home": s.item_home.to_numpy(),
        }


def in_fresh_process(fn, *args):
    """``fn(*args)`` in a fresh spawned process (its own ``ti.init``, peak memory and
    Taichi state; a process forked after ``ti.init`` hangs); returns its result."""
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(1) as pool:
        return pool.apply(fn, args)


def world_shape_key(cfg, n_arenas):
    """What a test-phase world's arrays and kernels depend on (not the seed, steps or run count)."""
    import json

    from gebt.config import to_dict

    d = to_dict(cfg)
    for k in ("seed", "record_every", "debug", "threads", "sweep", "evolution", "ge", "fitness", "sampling", "preset"):
        d.pop(k, None)
    d["test"] = {k: v for k, v in d["test"].items() if k in ("start", "agents")}
    return json.dumps(d, sort_keys=True), n_arenas


class WorldCache:
    """Test-phase worlds kept for reuse within a process: a new :class:`World` compiles its
    kernels anew, a kept one of the same shape is only reseeded. Each entry is
    ``(world, attach(world))`` (``attach`` fuses extra state into the world's step once, e.g.
    a replay's frame buffer); the least recently used beyond ``keep`` are dropped.
    ``init_taichi(reinit=True)`` empties every cache: its worlds die with the runtime."""

    _caches = []

    def __init__(self, keep, attach=None):
        self.keep, self.attach, self.entries = int(keep), attach, {}
        WorldCache._caches.append(self)

    def get(self, cfg, runs, seed=None):
        """``(world, extra)`` for run indices ``runs``, freshly placed."""
        runs = [int(r) for r in runs]
        key = world_shape_key(cfg, len(runs))
        entry = self.entries.pop(key, None)
        if entry is None:
            world = World(cfg, runs=runs, phase="test", seed=seed)
            entry = (world, self.attach(world) if self.attach else None)
        else:
            entry[0].debug = cfg.debug
            entry[0].reseed(runs, seed=cfg.seed if seed is None else seed)
        self.entries[key] = entry
        while len(self.entries) > self.keep:
            self.entries.pop(next(iter(self.entries)))
        return entry

    @classmethod
    def clear_all(cls):
        for cache in cls._caches:
            cache.entries.clear()
