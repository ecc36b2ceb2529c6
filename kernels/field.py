"""The spatial field: a uniform grid per arena, rebuilt every step by a counting sort.

Cells are squares of side ``cell_size``, half-open ``[lo, lo + cell)``, laid out row-major
within an arena and arena after arena::

    cell = arena * cells_per_arena + cy * nx + cx          local cell = cy * nx + cx

Every step :meth:`Field.bin_loops` (called inside the step kernel, so it costs no launch of its
own) counts the agents and the items lying in each cell, turns the counts into offsets by a
prefix sum, and scatters agent and item ids into ``cell_agents`` / ``cell_items``. There is no
all-pairs loop anywhere: every proximity question reads the few cells around a point. The
*order* of ids within one cell may depend on thread scheduling (the atomic implementation
scatters with atomic cursors), so every consumer must use a rule that does not depend on it (a
minimum over a key, a count, an existence test); all behaviours here do, and so must the
genome exchange.

What lies in a cell: every agent whose position is in it; every item that is not carried by a
single agent (items lying on the ground, and heavy items, attached or not); one cue at most;
and, from ``cover``, the static objects whose footprint covers it (per type, the lowest id).
A static object of radius r <= cell occupies its centre's cell (clamped into the world), else the
(2k+1) x (2k+1) block around it, k = floor(r / cell), clipped to the world (docs/MODEL.md §3).

API for other kernels (the genome exchange of docs/MODEL.md §5 in particular), all ``ti.func``
unless marked::

    field.cell_xy(x, y)                -> (cx, cy) clamped into the grid
    field.cell_index(arena, cx, cy)    -> global cell id
    field.agent_cell[a]                (field) a's cell as of the last binning (end of the last step)
    field.agent_span(c)                -> (start, end): cell c's agents are cell_agents[start:end]
    field.cell_agents[k]               (field) agent ids
    field.neighbour_cell(cell, dx, dy) -> the cell dx, dy away in the same arena, or -1 outside
                                          (dx, dy compile time; neighbour_cell_rt: run time)
    field.item_span(c), field.cell_items[k]      lying items, likewise
    field.cell_agent_count[c], field.cell_type_count[c, t]   (fields) counts

Agents sharing a cell within range r (``world.exchange_range``): for agent a with cell c, loop
``dy, dx`` over ``[-r, r]``, take ``n = neighbour_cell(c, dx, dy)`` when it is not -1 and visit
``cell_agents[k]`` for k in ``agent_span(n)``, skipping a itself. :meth:`Field.count_pairs` is a
reference implementation (it counts such ordered pairs) used by the tests.
"""

import numpy as np
import taichi as ti
from taichi.lang.util import to_taichi_type

from gebt.kernels.world_state import BLOCK_SOLID, BLOCK_TRAP, CLAIM_NONE, N_ITEM_TYPES, N_MEM, NO_ID, static_id_dtype

SCAN_BLOCK = 1024


@ti.data_oriented
class Field:
    """Cell lists of one world's arenas (see module doc)."""

    def __init__(self, state, per_arena=None):
        d = state.dims
        self.s = state
        self.nx, self.ny = d.nx, d.ny
        self.CPA = d.cells_per_arena
        self.NC = d.n_cells
        self.cell = d.cell_size
        self.inv_cell = 1.0 / d.cell_size
        self.R = d.sensing_radius
        self.NB = (self.NC + SCAN_BLOCK - 1) // SCAN_BLOCK
        # Per-arena serial binning when there are enough arenas to keep the threads busy, or
        # when arenas are small; otherwise the atomic version (see bin_loops). Same result.
        self.per_arena = bool(d.n_arenas >= 8 or d.agents_per_arena + d.items_per_arena <= 4096)
        if per_arena is not None:
            self.per_arena = bool(per_arena)
        N, M, C = max(d.n_agents, 1), max(d.n_items, 1), self.NC

        self.cell_agent_count = ti.field(ti.i32, C)
        self.cell_agent_end = ti.field(ti.i32, C)  # agents of c: cell_agents[end - count : end]
        self.cell_type_count = ti.field(ti.i32, (C, N_ITEM_TYPES))  # items lying in the cell, per type
        self.cell_item_end = ti.field(ti.i32, C)  # items of c: cell_items[end - count : end]
        self.cell_signal_count = ti.field(ti.i32, C)  # agents broadcasting a signal
        self.cell_cue = ti.field(state.SID, C)  # static object id carried by the cell's cue, or -1
        self.cell_cue_x = ti.field(ti.f32, C)
        self.cell_cue_y = ti.field(ti.f32, C)
        self.cell_cue_claim = ti.field(ti.i32, C)
        self.cell_agents = ti.field(ti.i32, N)
        self.cell_items = ti.field(ti.i32, M)
        self.agent_cell = ti.field(ti.i32, N)
        self.item_cell = ti.field(ti.i32, M)
        self.block_agents = ti.field(ti.i32, self.NB)
        self.block_items = ti.field(ti.i32, self.NB)
        # Static footprints per local cell (shared by all arenas): lowest covering id per type,
        # int16 while the ids fit (a large world's table is as big as its cells).
        self._cover_dtype = cover_dtype(d.n_static)
        self.cover = ti.field(to_taichi_type(self._cover_dtype), (self.CPA, N_MEM))
        # BLOCK_* bits per local cell (a 1-cell stub in worlds without solid obstacles or traps).
        self.BLOCKING = d.blocking
        self.block = ti.field(ti.i32, self.CPA if self.BLOCKING else 1)

    # ---- host side ---------------------------------------------------------------------------

    def load_cover(self, cover):
        """Upload the (cells_per_arena, 3) cover table (see :func:`static_cover`)."""
        self.cover.from_numpy(np.ascontiguousarray(cover, dtype=self._cover_dtype))

    def load_block(self, block):
        """Upload the cells_per_arena BLOCK_* bits (see :func:`block_table`); a world built
        without ``blocking`` has no table and takes none."""
        block = np.ascontiguousarray(block, dtype=np.int32)
        if not self.BLOCKING:
            if block.any():
                raise ValueError("a world built without blocking cannot hold solid obstacles or traps")
            return
        self.block.from_numpy(block)

    @ti.kernel
    def clear_cues(self):
        for c in range(self.NC):
            self.cell_cue[c] = ti.cast(NO_ID, self.cell_cue.dtype)
            self.cell_cue_x[c] = 0.0
            self.cell_cue_y[c] = 0.0
            self.cell_cue_claim[c] = CLAIM_NONE
            self.cell_signal_count[c] = 0

    @ti.kernel
    def rebuild(self):
        """Compute cells from positions and bin (after the host placed or edited a world)."""
        for k in range(self.s.K):
            self.s.arena_items_dirty[k] = 1
        self.cells_loops()
        self.bin_loops()

    # ---- coordinates -------------------------------------------------------------------------

    @ti.func
    def cell_xy(self, x, y):
        # Truncation is floor for the non-negative offsets of points inside the world; the
        # clamp covers the rest (and is cheaper than a floor call).
        cx = ti.cast(ti.max((x - self.s.x_min) * self.inv_cell, 0.0), ti.i32)
        cy = ti.cast(ti.max((y - self.s.y_min) * self.inv_cell, 0.0), ti.i32)
        return ti.min(cx, self.nx - 1), ti.min(cy, self.ny - 1)

    @ti.func
    def cell_index(self, arena, cx, cy):
        return arena * self.CPA + cy * self.nx + cx

    @ti.func
    def cell_of(self, arena, x, y):
        cx, cy = self.cell_xy(x, y)
        return self.cell_index(arena, cx, cy)

    @ti.func
    def local_cell(self, cell):
        return cell % self.CPA

    @ti.func
    def item_count(self, c):
        n = 0
        for t in ti.static(range(N_ITEM_TYPES)):
            n += self.cell_type_count[c, t]
        return n

    @ti.func
    def agent_span(self, c):
        end = self.cell_agent_end[c]
        return end - self.cell_agent_count[c], end

    @ti.func
    def item_span(self, c):
        end = self.cell_item_end[c]
        return end - self.item_count(c), end

    @ti.func
    def neighbour_cell(self, cell, dx: ti.template(), dy: ti.template()):
        """The cell ``(dx, dy)`` away from ``cell`` in the same arena, or -1 outside the grid
        (``dx``, ``dy`` compile-time integers)."""
        out = cell
        if ti.static(dx != 0 or dy != 0):
            out = self.neighbour_cell_rt(cell, dx, dy)
        return out

    @ti.func
    def neighbour_cell_rt(self, cell, dx, dy):
        """:meth:`neighbour_cell` for offsets known only at run time."""
        local = cell % self.CPA
        cx = local % self.nx + dx
        cy = local // self.nx + dy
        out = -1
        if cx >= 0 and cx < self.nx and cy >= 0 and cy < self.ny:
            out = cell - local + cy * self.nx + cx
        return out

    @ti.func
    def around(self, cell, j, r: ti.template()):
        """The ``j``-th of the (2r+1)^2 cells within ``r`` of ``cell`` (row by row: dy outer,
        dx inner), or -1 off the grid; ``r`` a compile-time integer. A run-time loop over ``j``
        compiles once whatever ``r`` is, and with ``r`` 0 it is ``cell`` itself, no arithmetic."""
        out = cell
        if ti.static(r > 0):
            span = 2 * r + 1
            out = self.neighbour_cell_rt(cell, j % span - r, j // span - r)
        return out

    @ti.func
    def block_at(self, x, y):
        """BLOCK_* bits of the cell holding (x, y) (always 0 in a world without blocking)."""
        bits = 0
        if ti.static(self.BLOCKING):
            cx, cy = self.cell_xy(x, y)
            bits = self.block[cy * self.nx + cx]
        return bits

    @ti.func
    def covers(self, cell, mem_slot):
        """Lowest id of a static object of memory slot ``mem_slot`` covering ``cell``, or -1."""
        return self.cover_at(cell % self.CPA, mem_slot)

    @ti.func
    def cover_at(self, local, mem_slot):
        """``covers`` for a local cell."""
        return ti.cast(self.cover[local, mem_slot], ti.i32)

    @ti.func
    def cell_centre(self, cell):
        local = cell % self.CPA
        return (
            self.s.x_min + (ti.cast(local % self.nx, ti.f32) + 0.5) * self.cell,
            self.s.y_min + (ti.cast(local // self.nx, ti.f32) + 0.5) * self.cell,
        )

    # ---- binning -----------------------------------------------------------------------------

    @ti.func
    def bin_loops(self):
        """Counting sort of agents and lying items into cells (top-level loops).

        Reads ``agent_cell`` and ``item_cell`` (-1: carried, not binned), which the resolve
        loops have just computed. Two equivalent implementations, chosen at compile time:
        with many arenas, one thread sorts a whole arena serially (no atomics, arena-local
        memory, agent and item slots of arena k start at k * A and k * I); with few large
        arenas, atomic counts, a global blocked prefix sum and an atomic scatter.
        """
        if ti.static(self.per_arena):
            self._bin_per_arena()
        else:
            self._bin_atomic()

    @ti.func
    def _bin_per_arena(self):
        s = self.s
        ti.loop_config(serialize=s.SERIAL)
        for k in range(s.K):
            c0 = k * self.CPA
            signals = s.any_signal[None] == 1
            for c in range(c0, c0 + self.CPA):
                self.cell_agent_count[c] = 0
                if signals:
                    self.cell_signal_count[c] = 0
            for j in range(s.A):
                a = k * s.A + j
                c = self.agent_cell[a]
                # Plain read-modify-write, not +=: only this thread touches arena k's cells.
                self.cell_agent_count[c] = self.cell_agent_count[c] + 1
                if signals:
                    if s.agent_signal[a] >= 0:
                        self.cell_signal_count[c] = self.cell_signal_count[c] + 1
            # Offsets: arena k's agents have the slots from k * A on.
            ra = k * s.A
            for c in range(c0, c0 + self.CPA):
                self.cell_agent_end[c] = ra  # a cursor during the scatter, the end after it
                ra += self.cell_agent_count[c]
            for j in range(s.A):
                a = k * s.A + j
                c = self.agent_cell[a]
                slot = self.cell_agent_end[c]
                self.cell_agent_end[c] = slot + 1
                self.cell_agents[slot] = a
            # Items are sorted again only when one of the arena's items changed cell (most
            # steps none does: items lie still until picked up).
            if s.arena_items_dirty[k] == 1:
                s.arena_items_dirty[k] = 0
                for c in range(c0, c0 + self.CPA):
                    for t in ti.static(range(N_ITEM_TYPES)):
                        self.cell_type_count[c, t] = 0
                for j in range(s.M // s.K):
                    i = k * s.I + j
                    c = self.item_cell[i]
                    if c >= 0:
                        t = s.type_column(s.item_type[i])
                        self.cell_type_count[c, t] = self.cell_type_count[c, t] + 1
                ri = k * s.I
                for c in range(c0, c0 + self.CPA):
                    self.cell_item_end[c] = ri
                    ri += self.item_count(c)
                for j in range(s.M // s.K):
                    i = k * s.I + j
                    c = self.item_cell[i]
                    if c >= 0:
                        slot = self.cell_item_end[c]
                        self.cell_item_end[c] = slot + 1
                        self.cell_items[slot] = i

    @ti.func
    def _bin_atomic(self):
        s = self.s
        for c in range(self.NC):
            self.cell_agent_count[c] = 0
            self.cell_signal_count[c] = 0
            for t in ti.static(range(N_ITEM_TYPES)):
                self.cell_type_count[c, t] = 0
        for k in range(s.K):
            s.arena_items_dirty[k] = 0
        for a in range(s.N):
            c = self.agent_cell[a]
            ti.atomic_add(self.cell_agent_count[c], 1)
            if s.agent_signal[a] >= 0:
                ti.atomic_add(self.cell_signal_count[c], 1)
        for i in range(s.M):
            c = self.item_cell[i]
            if c >= 0:
                ti.atomic_add(self.cell_type_count[c, s.type_column(s.item_type[i])], 1)
        # Blocked exclusive prefix sum: block sums, a serial scan over the blocks, then each
        # block's own running sum (written as the scatter's starting cursors).
        for b in range(self.NB):
            sa = 0
            si = 0
            for c in range(b * SCAN_BLOCK, ti.min((b + 1) * SCAN_BLOCK, self.NC)):
                sa += self.cell_agent_count[c]
                si += self.item_count(c)
            self.block_agents[b] = sa
            self.block_items[b] = si
        for _ in range(1):
            ra = 0
            ri = 0
            for b in range(self.NB):
                ta = self.block_agents[b]
                tb = self.block_items[b]
                self.block_agents[b] = ra
                self.block_items[b] = ri
                ra += ta
                ri += tb
        for b in range(self.NB):
            ra = self.block_agents[b]
            ri = self.block_items[b]
            for c in range(b * SCAN_BLOCK, ti.min((b + 1) * SCAN_BLOCK, self.NC)):
                self.cell_agent_end[c] = ra
                ra += self.cell_agent_count[c]
                self.cell_item_end[c] = ri
                ri += self.item_count(c)
        for a in range(s.N):
            k = ti.atomic_add(self.cell_agent_end[self.agent_cell[a]], 1)
            self.cell_agents[k] = a
        for i in range(s.M):
            c = self.item_cell[i]
            if c >= 0:
                k = ti.atomic_add(self.cell_item_end[c], 1)
                self.cell_items[k] = i

    @ti.func
    def cells_loops(self):
        """Compute ``agent_cell`` and ``item_cell`` from the positions (carried items: -1)."""
        s = self.s
        for a in range(s.N):
            self.agent_cell[a] = self.cell_of(s.arena_of(a), s.agent_x[a], s.agent_y[a])
        for i in range(s.M):
            c = -1
            if s.item_carrier[i] < 0:
                c = self.cell_of(s.item_arena_of(i), s.item_x[i], s.item_y[i])
            self.item_cell[i] = c

    # ---- reference neighbour query -------------------------------------------------------------

    @ti.kernel
    def count_pairs(self, r: ti.i32) -> ti.i32:
        """Ordered pairs (a, b), a != b, whose cells are at most ``r`` cells apart (same arena)."""
        total = 0
        for a in range(self.s.N):
            c = self.agent_cell[a]
            n = 0
            for dy in range(-r, r + 1):
                for dx in range(-r, r + 1):
                    nb = self.neighbour_cell_rt(c, dx, dy)
                    if nb >= 0:
                        start, end = self.agent_span(nb)
                        for k in range(start, end):
                            if self.cell_agents[k] != a:
                                n += 1
            total += n
        return total


def footprint(x, y, r, *, nx, ny, cell_size, x_min, y_min):
    """(local cells covered, anchor cell (cx, cy)) of a disc at (x, y) of radius r: the cell
    holding its centre and, when r > cell_size, the (2k+1)^2 block around it, k = floor(r /
    cell_size), cut at the grid's edges (a block wholly outside: the clamped centre cell)."""
    cx = int(np.floor((x - x_min) / cell_size))
    cy = int(np.floor((y - y_min) / cell_size))
    k = int(np.floor(r / cell_size)) if r > cell_size else 0
    ccx, ccy = min(max(cx, 0), nx - 1), min(max(cy, 0), ny - 1)
    x0, x1 = max(cx - k, 0), min(cx + k, nx - 1)
    y0, y1 = max(cy - k, 0), min(cy + k, ny - 1)
    if k == 0 or x0 > x1 or y0 > y1:  # one cell, or a block entirely outside: clamp
        x0 = x1 = ccx
        y0 = y1 = ccy
    rows = np.arange(y0, y1 + 1)[:, None] * nx + np.arange(x0, x1 + 1)[None, :]
    return rows.ravel(), (ccx, ccy)


def block_table(cover_obstacles, trap_x, trap_y, trap_r, *, solid, nx, ny, cell_size, x_min, y_min):
    """BLOCK_* bits per local cell: BLOCK_SOLID where an obstacle covers it (``cover_obstacles``:
    the obstacle column of :func:`static_cover`'s table) if obstacles are ``solid``, BLOCK_TRAP
    where a trap's footprint (as a static object's) covers it."""
    block = np.zeros(nx * ny, np.int32)
    if solid:
        block[np.asarray(cover_obstacles) != NO_ID] |= BLOCK_SOLID
    for x, y, r in zip(trap_x, trap_y, trap_r):
        cells, _ = footprint(x, y, r, nx=nx, ny=ny, cell_size=cell_size, x_min=x_min, y_min=y_min)
        block[cells] |= BLOCK_TRAP
    return block


# The cover table's numpy dtype for n static objects: it holds static ids (int16 while they fit).
cover_dtype = static_id_dtype


def static_cover(kinds, xs, ys, radii, *, nx, ny, cell_size, x_min, y_min):
    """Footprints of static objects: (cover, anchor_x, anchor_y).

    ``cover[local_cell, slot]`` is the lowest id of an object of memory slot ``slot`` (0 hub,
    1 sites, 2 obstacles; ``kinds`` gives each object's slot) covering the cell, or -1.
    The anchor of an object is the centre of the cell holding its centre, clamped into the
    grid: what MoveTowards heads for, so that an agent that arrives stands in the footprint.
    """
    cover = np.full((ny * nx, N_MEM), NO_ID, dtype=np.int32)
    n = len(kinds)
    ax = np.zeros(n, np.float32)
    ay = np.zeros(n, np.float32)
    for sid in range(n - 1, -1, -1):  # descending, so the lowest id is written last
        cells, (ccx, ccy) = footprint(xs[sid], ys[sid], radii[sid], nx=nx, ny=ny, cell_size=cell_size,
                                      x_min=x_min, y_min=y_min)
        cover[cells, kinds[sid]] = sid
        ax[sid] = x_min + (ccx + 0.5) * cell_size
        ay[sid] = y_min + (ccy + 0.5) * cell_size
    return cover, ax, ay
