"""The world's state as struct-of-arrays Taichi fields: agents, items, static objects, arenas.

One set of arrays holds K independent arenas (copies of the same world), so K runs step in the
same kernel launches. Agents and items are laid out arena by arena: agent ``a`` belongs to arena
``a // A`` (A agents per arena) and item ``i`` to arena ``i // I`` (``arena_of``,
``item_arena_of``: derived, not stored, which saves 8 bytes an agent). Nothing ever crosses between arenas: sensing, claims and motion only
look at cells and items of the agent's arena.

All arenas share one coordinate frame, ``[x_min, x_max) x [y_min, y_max)`` with the origin at
the centre, and one layout of static objects (hubs, sites, obstacles); dynamic things (agents,
items, cues, signals) are per arena.

Fields are allocated in the constructor, which must run after ``ti.init``. Sizes and physical
constants come from :class:`Dims` (plain numbers; ``gebt.sim.world`` builds it from the config) and
become compile-time constants of the kernels.

Ownership during a tick (what makes the data-parallel step deterministic, docs/WORLD.md):
an agent writes only its own ``agent_*`` fields, the fields of items it carries (no other agent
can see a carried item: it is in no cell list), and claims (integer ``atomic_min``). Everything
it reads about others (cell lists, item carriers and attachment counts, signals, cues) was
written before the tick began and does not change until the resolve loops.

The stored position of a single-carried item is brought up to date with its carrier's lazily
(``sync_carried``: before scoring, invariant checks and read-back), since nothing reads it in
between.
"""

import numpy as np
import taichi as ti
from taichi.lang.util import to_taichi_type

from gebt.kernels import bytecode as bc
from gebt.kernels import rng

NO_ID = -1
CLAIM_NONE = 0x7FFFFFFF
EXPLORE_BITS_MAX = 2048  # exploration bitset cap per agent (see Dims)
WEIGHT_SCALE = 1000  # weights in fixed point (milli-units) where sums must be exact
HEADING_SCALE = 65536.0  # heading vectors in fixed point for exact heavy-object sums


def static_id_dtype(n_static):
    """The numpy dtype of a field that holds static object ids or NO_ID (-1): int16 while
    every id fits, else int32 (the cover table, memory, signals, cues)."""
    return np.int16 if n_static <= np.iinfo(np.int16).max + 1 else np.int32


# Memory slots of the static object types an agent can remember.
MEM_HUB = 0
MEM_SITES = 1
MEM_OBSTACLES = 2
N_MEM = 3

# Item type columns of the per-cell type counts.
T_FOOD = 0
T_DEBRIS = 1
N_ITEM_TYPES = 2

# Worlds with fewer agents run the loops of their step's launch serially (measured). Not
# the interpreter's SERIAL_TICK_BELOW, which is for standalone Interpreter.tick launches.
SERIAL_STEP_BELOW = 25_000

# agent_flags bits: what the resolve loops have to do for an agent this step.
F_CLAIM = 1  # pick-up claims were made (agent_claims)
F_CUE = 2  # a cue claim was made
F_SIGNAL = 4  # a signal was started
# Per-cell blocking bits (Field.block; world.solid_obstacles and world.traps).
BLOCK_SOLID = 1  # an obstacle covers the cell and obstacles are solid: moves do not enter it
BLOCK_TRAP = 2  # a trap covers the cell: an agent there is caught for good


# Compat switches of gebt.config.CompatConfig that change the world's kernels.
WORLD_COMPAT = ("truncate_positions", "always_true_conditions", "pickup_needs_sense", "task_credit_state",
                "sample_food_stamps", "details_2019")


class Dims:
    """Sizes and constants of one world (plain Python numbers, no Taichi)."""

    def __init__(
        self,
        *,
        n_arenas,
        agents_per_arena,
        items_per_arena,
        n_static,
        nx,
        ny,
        cell_size,
        x_min,
        y_min,
        max_carry,
        agent_weight=5.0,
        agent_force=10.0,
        agent_capacity=10.0,
        boundary=40.0,
        sensing_radius=0,
        ppa_moves=False,
        blocking=False,
        heavy_possible=True,
        debris_possible=True,
        explore_bits=None,
        explore_estimate="count",
        serial=None,
        agent_fitness=True,
        progress=False,
        own_credit=False,
        prospective_undelivered=False,
        net_delivery=False,
        compat=(),
    ):
        self.n_arenas = int(n_arenas)
        self.agents_per_arena = int(agents_per_arena)
        self.items_per_arena = int(items_per_arena)
        self.n_agents = self.n_arenas * self.agents_per_arena
        self.n_items = self.n_arenas * self.items_per_arena
        self.n_static = int(n_static)
        self.nx, self.ny = int(nx), int(ny)
        self.cells_per_arena = self.nx * self.ny
        self.n_cells = self.n_arenas * self.cells_per_arena
        self.cell_size = float(cell_size)
        self.x_min, self.y_min = float(x_min), float(y_min)
        self.x_max = self.x_min + self.nx * self.cell_size
        self.y_max = self.y_min + self.ny * self.cell_size
        self.max_carry = max(1, int(max_carry))
        self.agent_weight = float(agent_weight)
        self.agent_force = float(agent_force)
        self.agent_capacity = float(agent_capacity)
        self.capacity_fx = int(round(agent_capacity * WEIGHT_SCALE))
        self.boundary = float(boundary)
        self.sensing_radius = int(sensing_radius)
        # BeTr-GEESE's moves: MoveTowards / MoveAway X first sense X ("already there": success,
        # no move). Compile-time: without it the kernels are the paper's.
        self.ppa_moves = bool(ppa_moves)
        # Solid obstacles or traps (BeTr-GEESE's world): moves check the cell they enter, and
        # with ppa_moves the moves steer around them. Compile-time: without, no check at all.
        self.blocking = bool(blocking)
        # Whether some item may be heavy (weight >= capacity): without heavy items the resolve
        # loops that move them are left out of the kernels altogether.
        self.heavy_possible = bool(heavy_possible)
        # Whether some item may be debris: only debris is scored by its distance from its home
        # hub, so without it no item stores a home.
        self.debris_possible = bool(debris_possible)
        # Small worlds step faster on one thread: a parallel loop costs a thread-pool hand-off
        # (tens of microseconds) that a few thousand agents do not repay. Same results.
        self.serial = self.n_agents < SERIAL_STEP_BELOW if serial is None else bool(serial)
        # Exploration bitset: one bit per cell of the arena, or a hashed set of `explore_bits`
        # bits (at most 2048, 256 bytes an agent) for arenas with more cells than that: distinct
        # cells are then counted approximately. With explore_estimate "count", E is the number
        # of bits set (2048 bits: about 2.5 % low for 100 cells in a generation, 5 % for 200);
        # with "linear", E is the linear-counting estimate -m ln(1 - set/m), unbiased while
        # the set is far from full (Whang et al. 1990), which lets a small set stand in for a
        # large one (256 bits: 32 bytes an agent).
        hashed = EXPLORE_BITS_MAX if explore_bits is None else int(explore_bits)
        if not 32 <= hashed <= EXPLORE_BITS_MAX:
            raise ValueError(f"explore_bits must lie in [32, {EXPLORE_BITS_MAX}], got {hashed}")
        if explore_estimate not in ("count", "linear"):
            raise ValueError(f"explore_estimate must be 'count' or 'linear', got {explore_estimate!r}")
        self.explore_exact = self.cells_per_arena <= hashed
        self.explore_bits = self.cells_per_arena if self.explore_exact else hashed
        self.explore_words = (self.explore_bits + 31) // 32
        self.explore_linear = explore_estimate == "linear" and not self.explore_exact
        # Per-agent fitness (O, E, P and the visited bitset): the GEESE loop reads it; a
        # test-phase world, which only scores arenas, leaves it out (28+ bytes an agent).
        # Compile-time: without it the accounting is not in the kernels.
        self.agent_fitness = bool(agent_fitness)
        # Progress along the delivery chain (fitness.progress_weight > 0): each item's best
        # distance to its goal so far, and what its carriers gained. Compile-time, and only
        # with per-agent fitness: without it no field is allocated and no loop runs.
        self.progress = bool(progress) and self.agent_fitness
        # Credit for the current genome's own work only (fitness.credit: own): items remember the
        # generation of the agent that picked them up. Compile-time, and only with per-agent
        # fitness: without it no field is allocated and O, P and G are the paper's.
        self.own_credit = bool(own_credit) and self.agent_fitness
        # P counts only loads not yet delivered (fitness.prospective: undelivered): an item that
        # reached its goal once (item_credited) earns its carrier no P. Compile-time, as above.
        self.prospective_undelivered = bool(prospective_undelivered) and self.agent_fitness
        # O is the agent's net change to the weight in goal (fitness.delivery: net): every entry
        # into its goal credits, every pick-up from it (a heavy item pushed out of it) debits.
        # Compile-time, as above: without it O is the paper's, one credit per item.
        self.net_delivery = bool(net_delivery) and self.agent_fitness
        # The 2019 code's semantics that live in the world (gebt.config.CompatConfig names);
        # compile-time switches: with none of them the kernels are the clean ones.
        compat = set(compat)
        unknown = compat - set(WORLD_COMPAT)
        if unknown:
            raise ValueError(f"unknown world compat switches {sorted(unknown)}")
        self.compat = tuple(sorted(compat))

    def as_dict(self):
        return dict(vars(self))


@ti.data_oriented
class WorldState:
    """Struct-of-arrays fields of agents, items, static objects and arenas (see module doc)."""

    def __init__(self, dims):
        self.dims = d = dims
        N, M, K, S, C = max(d.n_agents, 1), max(d.n_items, 1), d.n_arenas, max(d.n_static, 1), d.max_carry
        # Compile-time constants used by the ti.funcs of every module.
        self.A = d.agents_per_arena
        self.I = max(d.items_per_arena, 1)
        self.N = d.n_agents
        self.M = d.n_items
        self.K = K
        self.S = d.n_static
        # Static object ids (memory, signals, cues) in 16 bits while they fit: same values.
        self.SID = to_taichi_type(static_id_dtype(d.n_static))
        self.MAXC = C
        self.HEAVY = d.heavy_possible
        self.DEBRIS = d.debris_possible
        self.NET = d.net_delivery
        self.SERIAL = d.serial
        self.TRUNC = "truncate_positions" in d.compat
        self.ALWAYS_TRUE = "always_true_conditions" in d.compat
        self.SENSE_FIRST = "pickup_needs_sense" in d.compat
        self.CREDIT_STATE = "task_credit_state" in d.compat
        # Items remember who touched them last, with what genome and fitness (2019 stamps).
        self.STAMPS = self.CREDIT_STATE or "sample_food_stamps" in d.compat
        self.x_min, self.y_min, self.x_max, self.y_max = d.x_min, d.y_min, d.x_max, d.y_max
        self.weight = d.agent_weight
        self.force = d.agent_force
        self.capacity_fx = d.capacity_fx
        self.boundary = d.boundary

        # Agents.
        self.agent_x = ti.field(ti.f32, N)
        self.agent_y = ti.field(ti.f32, N)
        # Heading as a unit vector: moving, steering and bouncing then need no sin/cos/atan2.
        self.agent_hx = ti.field(ti.f32, N)
        self.agent_hy = ti.field(ti.f32, N)
        self.agent_ncarry = ti.field(ti.i32, N)  # items in agent_carry[a, 0:ncarry]
        self.agent_carry = ti.field(ti.i32, (N, C))  # carried item ids, oldest first
        self.agent_pending = ti.field(ti.i32, N)  # bit s set: slot s is an unconfirmed pick-up claim
        self.agent_carried_fx = ti.field(ti.i32, N)  # carried weight, fixed point
        self.agent_attached = ti.field(ti.i32, N)  # heavy item the agent is attached to, or -1
        self.agent_memory = ti.field(self.SID, (N, N_MEM))  # remembered static object per type, or -1
        self.agent_signal = ti.field(self.SID, N)  # broadcast static object id, or -1 (read by others)
        self.agent_signal_next = ti.field(self.SID, N)  # set in the tick, published by resolve
        self.agent_flags = ti.field(ti.i8, N)  # F_* bits set during the tick
        self.agent_nclaims = ti.field(ti.i8 if C <= 127 else ti.i32, N)
        self.agent_claims = ti.field(ti.i32, (N, C))  # items claimed this tick (to reset their claim)
        self.agent_cue_cell = ti.field(ti.i32, N)  # cell of a cue claim made this tick
        self.agent_cue_object = ti.field(self.SID, N)
        self.agent_cue_x = ti.field(ti.f32, N)
        self.agent_cue_y = ti.field(ti.f32, N)
        # pickup_needs_sense: the item types the agent's latest NeighbourObjects sensed, and in
        # which step (the 2019 blackboard, reset by every NeighbourObjects).
        NS = N if self.SENSE_FIRST else 1
        self.agent_sense_step = ti.field(ti.i32, NS)
        self.agent_sense_mask = ti.field(ti.i32, NS)
        # Stamps: the genome an agent runs (pool id, -1 in test worlds), its phenotype hash and
        # its fitness as of the end of the last step, as the GEESE loop sets them.
        NT, MT = (N, M) if self.STAMPS else (1, 1)
        self.agent_tag = ti.field(ti.i32, NT)
        self.agent_pheno = ti.field(ti.u64, NT)
        self.agent_fit = ti.field(ti.f32, NT)
        # Whose fitness a stamp shows: the 2019 individual is shared by the agents that adopted
        # it, and the last of them in agent order wrote its fitness into it (the GEESE loop
        # sets this; by default the agent itself).
        self.agent_writer = ti.field(ti.i32, NT)

        # Items (food and debris; heavy ones, weight >= capacity, are carried by attachment).
        self.item_type = ti.field(ti.i32, M)  # bc.OBJ_FOOD or bc.OBJ_DEBRIS
        self.item_weight = ti.field(ti.f32, M)
        self.item_weight_fx = ti.field(ti.i32, M)
        self.item_x = ti.field(ti.f32, M)
        self.item_y = ti.field(ti.f32, M)
        self.item_carrier = ti.field(ti.i32, M)  # single carrier, or -1
        self.item_claim = ti.field(ti.i32, M)  # lowest claim priority this step (atomic_min)
        # Only worlds that can hold heavy items (debris) need attachment counts and delivery
        # steps (home hubs): elsewhere they are 1-entry stubs that no kernel reads.
        MH = M if d.heavy_possible else 1
        MD = M if d.debris_possible else 1
        self.item_attached = ti.field(ti.i32, MH)  # agents attached (heavy items), as of the last resolve
        self.item_credited = ti.field(ti.i32, M)  # 1 once the item reached its goal (credited once)
        self.item_delivered_step = ti.field(ti.i32, MH)  # step a heavy item reached a hub, else -1
        # fitness.delivery: net: a heavy item's entries into its goal all count (item_delivered_step
        # is then its latest entry), and so do its exits.
        self.item_left_step = ti.field(ti.i32, MH if self.NET else 1)  # step it last left its goal, else -1
        self.item_home = ti.field(ti.i32, MD)  # home hub (static id) of debris: the boundary is measured from it
        self.item_toucher = ti.field(ti.i32, MT)  # stamps: the last agent that picked it up or dropped it
        self.item_stamp_genome = ti.field(ti.i32, MT)  # ... the genome it ran then
        self.item_stamp_pheno = ti.field(ti.u64, MT)
        self.item_stamp_fit = ti.field(ti.f32, MT)  # ... and its fitness then
        # Heavy items: their ids, and integer accumulators (sums independent of thread order).
        H = M if d.heavy_possible else 1
        self.n_heavy = ti.field(ti.i32, ())
        self.heavy_ids = ti.field(ti.i32, H)
        self.acc_n = ti.field(ti.i32, H)  # indexed by item id
        self.acc_cos = ti.field(ti.i32, H)
        self.acc_sin = ti.field(ti.i32, H)

        # Static objects (shared by all arenas).
        self.static_type = ti.field(ti.i32, S)  # bc.OBJ_HUB, OBJ_SITES, OBJ_OBSTACLES
        self.static_x = ti.field(ti.f32, S)
        self.static_y = ti.field(ti.f32, S)
        self.static_radius = ti.field(ti.f32, S)
        self.static_anchor_x = ti.field(ti.f32, S)  # centre of the (clipped) cell holding the centre
        self.static_anchor_y = ti.field(ti.f32, S)

        # Arenas.
        self.arena_seed = ti.field(ti.i32, K)
        self.arena_key = ti.field(ti.u32, K)  # this step's hash prefix of (seed, 0, step)
        self.arena_score_fx = ti.field(ti.i64, K)  # sums of a whole arena: 64-bit
        self.arena_total_fx = ti.field(ti.i64, K)
        self.any_signal = ti.field(ti.i32, ())  # 1 once some agent broadcasts
        self.arena_items_dirty = ti.field(ti.i32, K)  # 1: an item of the arena changed cell this step

    # ---- small helpers shared by every module ------------------------------------------------

    @ti.func
    def arena_of(self, a):
        """Arena of agent ``a`` (from the layout)."""
        return a // self.A

    @ti.func
    def item_arena_of(self, i):
        """Arena of item ``i`` (from the layout)."""
        return i // self.I

    @ti.func
    def local_agent(self, a):
        return a % self.A

    @ti.func
    def local_item(self, i):
        return i % self.I

    @ti.func
    def is_heavy(self, i):
        return self.item_weight_fx[i] >= self.capacity_fx

    @ti.func
    def memory_slot(self, obj):
        """Memory slot of a static object type, or -1."""
        s = -1
        if obj == bc.OBJ_HUB:
            s = MEM_HUB
        elif obj == bc.OBJ_SITES:
            s = MEM_SITES
        elif obj == bc.OBJ_OBSTACLES:
            s = MEM_OBSTACLES
        return s

    @ti.func
    def type_column(self, obj):
        """Per-cell count column of an item type, or -1."""
        t = -1
        if obj == bc.OBJ_FOOD:
            t = T_FOOD
        elif obj == bc.OBJ_DEBRIS:
            t = T_DEBRIS
        return t

    @ti.func
    def stamp(self, i, a):
        """Item ``i`` was just picked up or dropped by agent ``a`` (2019 stamps)."""
        if ti.static(self.STAMPS):
            self.item_toucher[i] = a
            self.item_stamp_genome[i] = self.agent_tag[a]
            self.item_stamp_pheno[i] = self.agent_pheno[a]
            self.item_stamp_fit[i] = self.agent_fit[a]

    @ti.func
    def moved(self, x, y):
        """A position after a move: as it is, or truncated toward zero (truncate_positions,
        the 2019 code's int(x + cos(d) v), swarms/behaviors/sbehaviors.py Move.update)."""
        if ti.static(self.TRUNC):
            x = ti.cast(ti.cast(x, ti.i32), ti.f32)
            y = ti.cast(ti.cast(y, ti.i32), ti.f32)
        return x, y

    @ti.func
    def keep_inside(self, x, y):
        """(x, y, bounced): a point that left the world is put back 2 units inside (docs/MODEL.md §3)."""
        bounced = 0
        if x < self.x_min:
            x = self.x_min + 2.0
            bounced = 1
        elif x >= self.x_max:
            x = self.x_max - 2.0
            bounced = 1
        if y < self.y_min:
            y = self.y_min + 2.0
            bounced = 1
        elif y >= self.y_max:
            y = self.y_max - 2.0
            bounced = 1
        return x, y, bounced

    # ---- per-step random keys ------------------------------------------------------------------

    @ti.func
    def prepare_loop(self, step):
        """arena_key[k] := the (seed, 0, step) prefix of the hash chain (a loop over arenas,
        run before the tick): a draw keyed by (seed, 0, step, agent, purpose) then costs two
        rounds instead of five, and gives the same bits as ``rng.hash5``."""
        ti.loop_config(serialize=self.SERIAL)
        for k in range(self.K):
            self.arena_key[k] = rng.hash_prefix(self.arena_seed[k], 0, step)

    @ti.func
    def draw(self, a, purpose):
        """``rng.hash5(seed, 0, step, local agent, purpose)`` of agent ``a`` this step."""
        return rng.hash_suffix(self.arena_key[self.arena_of(a)], self.local_agent(a), purpose)

    @ti.func
    def claim_priority(self, a):
        """This step's claim priority of agent ``a``: a rotation of its arena-local index.

        Unique within the arena (the lower wins a contested claim), the same for all claims of
        the agent in one step, and rotated every step so that no agent always wins.
        """
        off = ti.cast(rng.hash_suffix(self.arena_key[self.arena_of(a)], 0, rng.PURPOSE_PRIORITY) % ti.u32(self.A), ti.i32)
        return (self.local_agent(a) + off) % self.A

    @ti.func
    def sync_carried_loop(self):
        """Bring single-carried items to their carrier's position."""
        for i in range(self.M):
            c = self.item_carrier[i]
            if c >= 0:
                self.item_x[i] = self.agent_x[c]
                self.item_y[i] = self.agent_y[c]

    @ti.kernel
    def sync_carried(self):
        self.sync_carried_loop()

    # ---- host uploads (one kernel each, instead of one small kernel per field) ---------------

    @ti.kernel
    def load_agents(
        self,
        x: ti.types.ndarray(dtype=ti.f32, ndim=1),
        y: ti.types.ndarray(dtype=ti.f32, ndim=1),
        hx: ti.types.ndarray(dtype=ti.f32, ndim=1),
        hy: ti.types.ndarray(dtype=ti.f32, ndim=1),
        home: ti.types.ndarray(dtype=ti.i32, ndim=1),
    ):
        """Place agents (positions, headings, home hub) with empty hands and fresh state."""
        for a in range(self.N):
            self.agent_x[a] = x[a]
            self.agent_y[a] = y[a]
            self.agent_hx[a] = hx[a]
            self.agent_hy[a] = hy[a]
            self.agent_memory[a, 0] = ti.cast(home[a], self.SID)
            for k in ti.static(range(1, N_MEM)):
                self.agent_memory[a, k] = ti.cast(NO_ID, self.SID)
            self.agent_ncarry[a] = 0
            self.agent_pending[a] = 0
            self.agent_carried_fx[a] = 0
            self.agent_attached[a] = NO_ID
            self.agent_signal[a] = ti.cast(NO_ID, self.SID)
            self.agent_signal_next[a] = ti.cast(NO_ID, self.SID)
            self.agent_flags[a] = ti.cast(0, ti.i8)
            self.agent_nclaims[a] = ti.cast(0, self.agent_nclaims.dtype)
            self.agent_cue_cell[a] = NO_ID
            self.agent_cue_object[a] = ti.cast(NO_ID, self.SID)
            for k in range(self.MAXC):
                self.agent_carry[a, k] = NO_ID
                self.agent_claims[a, k] = NO_ID
            if ti.static(self.SENSE_FIRST):
                self.agent_sense_step[a] = -1
                self.agent_sense_mask[a] = 0
            if ti.static(self.STAMPS):
                self.agent_tag[a] = NO_ID
                self.agent_pheno[a] = ti.u64(0)
                self.agent_fit[a] = 0.0
                self.agent_writer[a] = a

    @ti.kernel
    def set_tags(self, ids: ti.types.ndarray(dtype=ti.i32, ndim=1), genome: ti.types.ndarray(dtype=ti.i32, ndim=1),
                 pheno: ti.types.ndarray(dtype=ti.u64, ndim=1), n: ti.i32):
        """Agents ``ids[:n]`` now run genome ``genome[k]`` (phenotype hash ``pheno[k]``): what
        their stamps on items will carry (STAMPS worlds only)."""
        for k in range(n):
            a = ids[k]
            self.agent_tag[a] = genome[k]
            self.agent_pheno[a] = pheno[k]

    @ti.kernel
    def load_items(
        self,
        itype: ti.types.ndarray(dtype=ti.i32, ndim=1),
        w: ti.types.ndarray(dtype=ti.f32, ndim=1),
        wfx: ti.types.ndarray(dtype=ti.i32, ndim=1),
        x: ti.types.ndarray(dtype=ti.f32, ndim=1),
        y: ti.types.ndarray(dtype=ti.f32, ndim=1),
        home: ti.types.ndarray(dtype=ti.i32, ndim=1),
        heavy: ti.types.ndarray(dtype=ti.i32, ndim=1),
        n_heavy: ti.i32,
    ):
        """Place items (type, weight, position, home hub), all lying free and uncredited."""
        for i in range(self.M):
            self.item_type[i] = itype[i]
            self.item_weight[i] = w[i]
            self.item_weight_fx[i] = wfx[i]
            self.item_x[i] = x[i]
            self.item_y[i] = y[i]
            if ti.static(self.DEBRIS):
                self.item_home[i] = home[i]
            self.item_carrier[i] = NO_ID
            self.item_claim[i] = CLAIM_NONE
            self.item_credited[i] = 0
            if ti.static(self.HEAVY):
                self.item_attached[i] = 0
                self.item_delivered_step[i] = -1
                if ti.static(self.NET):
                    self.item_left_step[i] = -1
            if ti.static(self.STAMPS):
                self.item_toucher[i] = NO_ID
                self.item_stamp_genome[i] = NO_ID
                self.item_stamp_pheno[i] = ti.u64(0)
                self.item_stamp_fit[i] = 0.0
        for j in range(self.heavy_ids.shape[0]):
            self.acc_n[j] = 0
            self.acc_cos[j] = 0
            self.acc_sin[j] = 0
            self.heavy_ids[j] = NO_ID
        for j in range(n_heavy):
            self.heavy_ids[j] = heavy[j]
        self.n_heavy[None] = n_heavy
        self.any_signal[None] = 0

    @ti.kernel
    def load_arenas(self, seed: ti.types.ndarray(dtype=ti.i32, ndim=1), total: ti.types.ndarray(dtype=ti.i64, ndim=1)):
        for k in range(self.K):
            self.arena_seed[k] = seed[k]
            self.arena_total_fx[k] = total[k]
            self.arena_items_dirty[k] = 1

    @ti.kernel
    def load_static(
        self,
        stype: ti.types.ndarray(dtype=ti.i32, ndim=1),
        x: ti.types.ndarray(dtype=ti.f32, ndim=1),
        y: ti.types.ndarray(dtype=ti.f32, ndim=1),
        r: ti.types.ndarray(dtype=ti.f32, ndim=1),
        ax: ti.types.ndarray(dtype=ti.f32, ndim=1),
        ay: ti.types.ndarray(dtype=ti.f32, ndim=1),
    ):
        for k in range(self.S):
            self.static_type[k] = stype[k]
            self.static_x[k] = x[k]
            self.static_y[k] = y[k]
            self.static_radius[k] = r[k]
            self.static_anchor_x[k] = ax[k]
            self.static_anchor_y[k] = ay[k]
