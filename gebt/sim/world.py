"""The world on the host: build it from a config, place everything, and drive the steps.

A :class:`World` is K arenas (independent copies of the task world) in one set of Taichi arrays.
Each arena is one *run*: its seed is derived from the config seed and the run index
(:func:`gebt.sim.placement.arena_seeds`), every random draw of the run is keyed by that seed, and
nothing crosses between arenas, so a run gives bit-identical results alone or batched with
any other runs, on any number of threads.

Layout: the arena is a grid of ``world.tiles`` copies of the task's tile (``world.size``); each
tile has its own hubs, sites, obstacles, items and agents (counts are per tile). Static objects
are shared by all arenas; agents and items are per arena. Where they start is computed on the
host as plain arrays (:mod:`gebt.sim.placement`, pure numpy, no Taichi) and uploaded here;
Taichi's runtime (``ti.init``, the world cache) is :mod:`gebt.sim.runtime`.

One step (:meth:`World.step`) is one kernel launch (``gebt.kernels.resolve.Resolver.step``): tick
every agent's program, resolve claims, move heavy items, account, bin for the next step.
Scores are read back only when asked (:meth:`World.scores`, every ``record_every`` steps in
:meth:`World.run`).

Public pieces for the GEESE loop (docs/MODEL.md §5), all on a built world ``w``:

``w.state``        :class:`gebt.kernels.world_state.WorldState` (agent/item/static/arena fields)
``w.field``        :class:`gebt.kernels.field.Field`: cell lists, ``agent_cell``, ``neighbour_cell``
``w.fitness``      :class:`gebt.kernels.fitness.Fitness`: ``task`` (O) and ``explore`` (E) per
                   agent (P is computed where read: ``w.fitness_numpy()``);
                   ``w.fitness.reset(agent_ids)`` starts a new generation for those agents
``w.programs``     the interpreter's :class:`gebt.kernels.interpreter.ProgramBuffer` (pass a
                   ProgramStore's buffer as ``programs=`` to share it)
``w.step()``       one step; ``w.step_index`` is the next step's number
``w.fitness_numpy()``  O, E, P as numpy arrays
"""

import numpy as np

from gebt.errors import GebtError, InternalError
from gebt.kernels.world_state import MEM_HUB, MEM_OBSTACLES, MEM_SITES, WEIGHT_SCALE
from gebt.sim import placement
from gebt.sim.placement import STATIC_HUB, STATIC_OBSTACLE, STATIC_SITE, Layout

# The memory slot an agent remembers a static object in, by kind (placement.STATIC_*).
_MEM_SLOT = np.zeros(3, np.int32)
_MEM_SLOT[[STATIC_HUB, STATIC_SITE, STATIC_OBSTACLE]] = (MEM_HUB, MEM_SITES, MEM_OBSTACLES)


class InvariantError(RuntimeError):
    """A world invariant failed (a bug in the world, never a user error)."""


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
        parallel_slots: the most children a tree's root Parallel may have in :meth:`set_trees`
            (a new program buffer keeps their state; 0: no Parallel)
        agent_fitness: keep per-agent fitness (O, E, P; :meth:`fitness_numpy`). The GEESE
            loop needs it; the protocol's test-phase worlds, which only score arenas, are built
            without it (28 bytes an agent and more in large worlds; the same scores)

    Taichi must be initialised (:func:`gebt.sim.runtime.init_taichi`) before a World is built.
    """

    def __init__(self, cfg, *, runs=None, phase="test", agents=None, start=None, seed=None, programs=None, debug=None,
                 binning=None, extra=None, serial=None, parallel_slots=0, agent_fitness=True):
        from gebt.kernels.behaviours import Behaviours
        from gebt.kernels.field import Field, block_table, static_cover
        from gebt.kernels.fitness import Fitness
        from gebt.kernels.interpreter import Interpreter, ProgramBuffer
        from gebt.kernels.invariants import Invariants
        from gebt.kernels.resolve import Resolver
        from gebt.kernels.world_state import WORLD_COMPAT, Dims, WorldState
        from gebt.sim.runtime import check_field_room

        check_field_room()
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
        self.item_counts = L.item_counts(self.agents_per_tile)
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
            explore_bits=cfg.world.explore_bits,
            explore_estimate=cfg.world.explore_estimate,
            ppa_moves=cfg.world.ppa_moves,
            blocking=L.solid_obstacles or len(L.trap_r) > 0,
            heavy_possible=any(g.weight[1] >= ag.capacity for g in L.items),
            debris_possible=any(g.type != "food" for g in L.items),
            serial=serial,
            agent_fitness=agent_fitness,
            progress=cfg.fitness.progress_weight > 0,
            own_credit=cfg.fitness.credit == "own",
            prospective_undelivered=cfg.fitness.prospective == "undelivered",
            net_delivery=cfg.fitness.delivery == "net",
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
            _MEM_SLOT[L.static_kind], L.static_x, L.static_y, L.static_r,
            nx=L.nx, ny=L.ny, cell_size=L.cell, x_min=L.x_min, y_min=L.y_min,
        )
        self.field.load_cover(cover)
        self.field.load_block(block_table(
            cover[:, MEM_OBSTACLES], L.trap_x, L.trap_y, L.trap_r, solid=L.solid_obstacles,
            nx=L.nx, ny=L.ny, cell_size=L.cell, x_min=L.x_min, y_min=L.y_min,
        ))
        self._load_static(ax, ay)
        # Built once: the programs' buffer, the interpreter over it and the step's resolver (only
        # set_extra builds the resolver again, to fuse other loops into the step).
        # BT feedback (fitness.feedback_weight) needs each tick's successful Selectors counted;
        # nothing reads a world's visit counts (the interpreter's tests and benchmark keep theirs).
        feedback = cfg.fitness.feedback_weight > 0
        if programs is None:
            programs = ProgramBuffer(64, self.n_agents, parallel_slots, keep_visits=False, keep_selectors=feedback)
        self.programs = programs
        self.interpreter = Interpreter(self.programs, self.behaviours, count_selectors=feedback,
                                       count_roles=cfg.fitness.feedback == "intended")
        self._resolver_cls = Resolver
        self.resolver = Resolver(self.state, self.field, self.fitness, self.interpreter, extra)
        self.step_index = 0
        self.arena_seeds = placement.arena_seeds(self.seed, self.runs)
        self.place()

    # ---- sizes -------------------------------------------------------------------------------

    @property
    def n_arenas(self):
        """How many arenas (independent worlds) the world steps together."""
        return self.dims.n_arenas

    @property
    def n_agents(self):
        """Agents in all arenas together."""
        return self.dims.n_agents

    @property
    def n_items(self):
        """Items in all arenas together."""
        return self.dims.n_items

    # ---- placement ---------------------------------------------------------------------------

    def _load_static(self, ax, ay):
        L = self.layout
        if L.n_static:
            f32 = np.float32
            self.state.load_static(L.static_type.astype(np.int32), L.static_x.astype(f32), L.static_y.astype(f32),
                                   L.static_r.astype(f32), ax.astype(f32), ay.astype(f32))

    def reseed(self, runs, seed=None):
        """Reuse this world (no recompilation) for other runs of the same size: new run
        indices (and master seed), then :meth:`place`."""
        runs = np.asarray(list(runs), np.int64)
        if runs.shape != (self.n_arenas,):
            raise InternalError(f"reseed needs {self.n_arenas} run indices, got {runs.size}")
        self.runs = runs
        if seed is not None:
            self.seed = int(seed)
        self.arena_seeds = placement.arena_seeds(self.seed, self.runs)
        self.place()

    def place(self):
        """(Re)place agents and items of every arena from its seed (:func:`gebt.sim.placement.place`)
        and upload them; step_index := 0."""
        p = placement.place(self.layout, self.arena_seeds, self.agents_per_tile, self.start, self.item_counts,
                            truncate_positions=self.cfg.compat.truncate_positions)
        w_fx = np.round(p.item_weight * WEIGHT_SCALE).astype(np.int64)
        if w_fx.sum(axis=1).max(initial=0) >= 2**62:
            raise GebtError("the total item weight of an arena is too large for the world's fixed-point sums")
        self._upload(p, w_fx)

    def _upload(self, p, w_fx):
        s, d = self.state, self.dims
        x, y, heading, home = p.agent_x, p.agent_y, p.agent_heading, p.agent_home
        it_x, it_y, it_type, it_w, item_home = p.item_x, p.item_y, p.item_type, p.item_weight, p.item_home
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
        self.programs.reset_state()

    def _mark_credited_at_start(self):
        # Items placed in their goal can never earn credit (nor count as delivered).
        self.fitness.mark_initial_credit()
        self._credited_at_start = self.state.item_credited.to_numpy() != 0 if self.dims.n_items else np.zeros(0, bool)

    # ---- programs ----------------------------------------------------------------------------

    def set_extra(self, *extras):
        """Run each ``extra.loops(step)`` (a ``@ti.func`` of top-level loops, e.g. the genome
        exchange, a replay's frame buffer) at the end of every step, in the same kernel
        launch, after the binning, in the order given; these replace any fused before.
        Recompiles the step kernel once."""
        from gebt.kernels.resolve import Extras

        extra = None if not extras else extras[0] if len(extras) == 1 else Extras(*extras)
        self.resolver = self._resolver_cls(self.state, self.field, self.fitness, self.interpreter, extra)

    def set_trees(self, trees, assignment=None):
        """Give agents fixed trees: ``trees`` a list of trees (canonical JSON or Tree objects);
        agent ``a`` of every arena gets ``trees[assignment[a % A]]`` (default: tree
        ``(a % A) % len(trees)``, i.e. dealt out in turn; one tree: every agent runs it)."""
        from gebt.bt.compiler import compile_many
        from gebt.bt.store import check_parallel

        if isinstance(trees, (dict, str)) or hasattr(trees, "root"):
            trees = [trees]
        code, offsets, lengths = compile_many(trees if hasattr(trees, "starts") else list(trees))
        check_parallel(self.programs, code, offsets)
        A = self.dims.agents_per_arena
        if assignment is None:
            assignment = np.arange(A) % len(lengths)
        assignment = np.asarray(assignment, np.int64)
        if assignment.shape != (A,) or assignment.min(initial=0) < 0 or assignment.max(initial=0) >= len(lengths):
            raise InternalError(f"tree assignment must give one of {len(lengths)} trees to each of {A} agents")
        p = self.programs
        if p.capacity_words < len(code):
            # To a power of two: the code field's size is compiled into the step's kernels, so
            # sizes that repeat across runs and seeds find their kernels in Taichi's offline
            # cache (an exact fit made almost every test phase compile afresh).
            p.grow(1 << (len(code) - 1).bit_length(), keep_words=0)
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
        p.length.from_numpy(np.tile(np.asarray(lengths, np.int16)[assignment], K))  # below MAX_NODES
        p.reset_state()

    # ---- stepping ----------------------------------------------------------------------------

    def step(self, n=1):
        """Advance ``n`` steps (one kernel launch each; invariants after each when debugging)."""
        for _ in range(int(n)):
            self.resolver.step(self.programs.code, self.step_index)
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

    def delivered(self):
        """The share of every arena's item weight delivered since placement, percent (numpy
        array of length K): items that reached their goal (food dropped in a hub, debris
        dropped beyond the boundary, a heavy item arriving attached), wherever they are now;
        items placed in their goal do not count. BeTr-GEESE's scripts judge a learning trial
        by this (a delivered item vanishes there: ``swarms/behaviors/sbehaviors.py``
        Drop.update), where :meth:`scores` is the weight in goal now."""
        d = self.dims
        if not d.n_items:
            return np.zeros(d.n_arenas)
        s = self.state
        done = (s.item_credited.to_numpy() != 0) & ~self._credited_at_start
        w = s.item_weight_fx.to_numpy().astype(np.float64).reshape(d.n_arenas, d.items_per_arena)
        total = s.arena_total_fx.to_numpy().astype(np.float64)
        return 100.0 * (w * done.reshape(w.shape)).sum(axis=1) / np.maximum(total, 1)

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
        if not f.enabled:
            raise InternalError("this world was built without per-agent fitness (agent_fitness=False)")
        P = np.empty(self.n_agents, np.float32)
        if self.n_agents:
            f.prospective_into(P)
        return f.task.to_numpy(), f.explore_numpy(f.explore.to_numpy()), P

    def agents_numpy(self):
        """The agents' state as numpy arrays (a dict by field name)."""
        s = self.state
        return {
            "arena": np.arange(s.agent_x.shape[0], dtype=np.int32) // s.A, "x": s.agent_x.to_numpy(), "y": s.agent_y.to_numpy(),
            "hx": s.agent_hx.to_numpy(), "hy": s.agent_hy.to_numpy(), "ncarry": s.agent_ncarry.to_numpy(),
            "carry": s.agent_carry.to_numpy(), "carried_fx": s.agent_carried_fx.to_numpy(),
            "attached": s.agent_attached.to_numpy(), "memory": s.agent_memory.to_numpy(),
            "signal": s.agent_signal.to_numpy(), "cell": self.field.agent_cell.to_numpy(),
        }

    def items_numpy(self):
        """The items' state as numpy arrays (a dict by field name)."""
        s = self.state
        s.sync_carried()
        return {
            "arena": np.arange(s.item_type.shape[0], dtype=np.int32) // s.I, "type": s.item_type.to_numpy(), "weight": s.item_weight.to_numpy(),
            "x": s.item_x.to_numpy(), "y": s.item_y.to_numpy(), "carrier": s.item_carrier.to_numpy(),
            "attached": s.item_attached.to_numpy() if s.HEAVY else np.zeros(s.item_type.shape[0], np.int32),
            "credited": s.item_credited.to_numpy(),
            # Only debris is scored from its home hub; a world without debris stores none (-1).
            "home": s.item_home.to_numpy() if s.DEBRIS else np.full(s.item_type.shape[0], -1, np.int32),
        }
