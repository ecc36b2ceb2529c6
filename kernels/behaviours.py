"""The behaviours of docs/MODEL.md §4 as Taichi functions, called by the bytecode interpreter.

``Behaviours.leaf(agent, behaviour, obj, ordinal, step)`` runs one leaf of one agent's tree and
returns ``bytecode.SUCCESS`` or ``FAILURE`` (GEESE behaviours never return RUNNING; the
interpreter applies ``invert``). ``behaviour`` and ``obj`` are ``gebt.kernels.bytecode`` ids,
``ordinal`` is the leaf's preorder index among the tree's leaves (it separates the random draws
of two Explore leaves of one tree), ``step`` the simulation step.

What an agent senses: the cells within ``sensing_radius`` (default 0: its own cell) around its
*current* position, as the cell lists were at the start of the step (docs/WORLD.md):
other agents, items lying there (not those carried by a single agent; heavy items always),
cues, signals of other agents, and static objects whose footprint covers a sensed cell.
The (2R+1)^2 cells are visited by one run-time loop, dy outer, dx inner (``Field.around``):
unrolled (``ti.static``) they made a world of radius 2 take minutes to compile.

Conditions
    NeighbourObjects X     an X is sensed; a sensed Hub/Sites/Obstacles is stored in memory
                           (the nearest by anchor). No X: anything but the agent itself is
                           sensed; every static object type sensed is stored.
    IsDropable X           the agent's own cell is covered by an X that accepts drops
                           (Hub, Obstacles; never Sites or anything else).
    IsVisitedBefore X      the agent remembers an X (every agent knows its home hub).
    IsCarrying X           the agent carries (single carry) an item of type X.
    IsInPartialAttached X  the agent is attached to a heavy item of type X.
    CanMove                the agent can move: it is not caught in a trap (BeTr-GEESE's
                           constraint; it always succeeds in a world without traps).
    IsCarryable X          a sensed free item of type X fits the agent's remaining capacity
                           and the agent could take it (not attached, a carry slot free):
                           what CompositeSingleCarry X would find; nothing is claimed.
    DummyNode              succeeds (BeTr-GEESE's postcondition that always holds).

Actions
    MoveTowards X / MoveAway X   (``world.ppa_moves``, BeTr-GEESE: succeed without moving when X
                           is sensed, as NeighbourObjects X senses it; otherwise as follows)
                           fail when no X is remembered; else head for (away from) the
                           remembered X's anchor, the centre of the cell holding its centre,
                           and move. (Heading for the exact centre of the hub at (0, 0), a
                           cell corner, would leave agents oscillating on a line through the
                           corner, never entering the hub's cell.)
    Explore                heading += normal(0, 0.1) (inversion from a 4096-level table of the
                           normal's quantiles), move.
    With ``ppa_moves`` in a world with solid obstacles or traps, the three moves are
    BeTr-GEESE's small PPA trees (swarms/behaviors/scbehaviors.py): after setting the heading
    (MoveTowards / MoveAway only when X is remembered) they fail for a caught agent (CanMove);
    when the move would enter a cell that a solid obstacle or a trap covers, the agent turns
    parallel to the cell edge it would cross (BeTr's AvoidSObjects turns along the obstacle's
    bounding box) and moves, and succeeds; otherwise it moves as above (MoveTowards / MoveAway
    fail when nothing is remembered and nothing is in the way).
    CompositeSingleCarry X picks a sensed free item of type X that fits (remaining capacity >
                           its weight), chosen by a per-agent hash so that agents at one pile
                           pick different items; claims it. Fails when none fits, when
                           attached, or when all carry slots (or this tick's claims) are used.
    CompositeDrop X        drops the most recently picked item of type X where the agent
                           stands; fails when it carries none. Credits O when the drop puts a
                           not yet credited item in its goal.
    CompositeMultipleCarry X  succeeds while attached to a heavy X; otherwise (carrying nothing)
                           attaches to a sensed heavy X: first one that still needs helpers,
                           the one with most agents attached, then the lowest id (so agents
                           arriving together team up); else any, the least attached first.
    CompositeDropPartial X detaches from the heavy X; it stays where it is.
    CompositeDropCue X     leaves a cue carrying the remembered X in the agent's cell, unless
                           a cue is sensed (or X not remembered, or a cue already claimed this
                           tick): fails then. One cue per cell; contested cells go to the
                           lowest claim priority.
    CompositePickCue       the nearest sensed cue: its object into memory, heading toward it.
    CompositeSendSignal X  starts broadcasting the remembered X (for good); fails when X is not
                           remembered or a signal is active.
    CompositeReceiveSignal the signal of the lowest-id other agent sensed: its object into
                           memory; fails when none is sensed.

A move advances the agent by force / (own weight + carried weight) along its heading; an agent
that would leave the world is put back 2 units inside and turned by pi. An attached agent does
not move by itself: its heading steers the heavy item, which it then follows. With
``world.solid_obstacles`` a move that would end in another cell covered by an obstacle does not
happen (the agent stays); a move that ends in a cell a trap covers catches the agent there: it
never moves again (``world.traps``; heavy items are not stopped by either).

Claims (pick-ups, cues) take effect on the agent's own state at once (the item counts as
carried for the rest of the tick); the resolve kernel revokes those that lost to a lower
priority, so an action that claims returns SUCCESS when the claim is made.
"""

import statistics

import numpy as np
import taichi as ti

from gebt.kernels import bytecode as bc
from gebt.kernels import rng
from gebt.kernels.world_state import (
    BLOCK_SOLID,
    BLOCK_TRAP,
    F_CLAIM,
    F_CUE,
    F_SIGNAL,
    MEM_HUB,
    MEM_OBSTACLES,
    N_ITEM_TYPES,
    N_MEM,
    NO_ID,
    WEIGHT_SCALE,
)

EXPLORE_SIGMA = 0.1
BIG = 3.0e38
TURN_BITS = 12
TURN_LEVELS = 1 << TURN_BITS


def turn_table(levels=TURN_LEVELS, sigma=EXPLORE_SIGMA):
    """(cos, sin) of sigma * z_i, z_i = the (i + 1/2) / levels quantile of N(0, 1), float32."""
    nd = statistics.NormalDist()
    z = np.array([nd.inv_cdf((i + 0.5) / levels) for i in range(levels)])
    return np.cos(sigma * z).astype(np.float32), np.sin(sigma * z).astype(np.float32)


@ti.data_oriented
class Behaviours:
    """The leaf functions of one world (state, field, fitness); see module doc."""

    def __init__(self, state, field, fitness):
        self.s = state
        self.f = field
        self.fit = fitness
        self.R = field.R
        self.n_around = (2 * self.R + 1) ** 2  # cells sensed
        # Explore's turn, as a table: entry i holds (cos, sin) of 0.1 * z_i, z_i the
        # (i + 1/2) / TURN_LEVELS quantile of the standard normal. A uniform 12-bit draw then
        # samples the normal(0, 0.1) turn by inversion (a 4096-level discretisation, |z| <= 3.5)
        # with two table loads instead of a log, a square root and three polynomials.
        self.turn_cos = ti.field(ti.f32, TURN_LEVELS)
        self.turn_sin = ti.field(ti.f32, TURN_LEVELS)
        c, sn = turn_table()
        self.turn_cos.from_numpy(c)
        self.turn_sin.from_numpy(sn)

    @ti.func
    def around(self, c0, j):
        return self.f.around(c0, j, self.R)

    # ---- dispatch ----------------------------------------------------------------------------

    @ti.func
    def leaf(self, agent, behaviour, obj, ordinal, step):
        st = bc.FAILURE
        if behaviour == bc.B_NEIGHBOUR_OBJECTS:
            st = self.neighbour_objects(agent, obj, step)
        elif behaviour == bc.B_IS_DROPABLE:
            st = self.is_dropable(agent, obj)
        elif behaviour == bc.B_IS_VISITED_BEFORE:
            st = self.is_visited_before(agent, obj)
        elif behaviour == bc.B_IS_CARRYING:
            st = self.is_carrying(agent, obj)
        elif behaviour == bc.B_IS_IN_PARTIAL_ATTACHED:
            st = self.is_in_partial_attached(agent, obj)
        elif behaviour == bc.B_CAN_MOVE:
            st = self.status(self.caught(agent) == 0)
        elif behaviour == bc.B_DUMMY_NODE:
            st = bc.SUCCESS
        elif behaviour == bc.B_MOVE_TOWARDS:
            st = self.ppa_move(agent, obj, 1.0, step)
        elif behaviour == bc.B_EXPLORE:
            st = self.explore(agent, ordinal, step)
        elif behaviour == bc.B_COMPOSITE_SINGLE_CARRY or behaviour == bc.B_IS_CARRYABLE:
            # One inlined search for both (IsCarryable only looks: no claim).
            st = self.single_carry(agent, obj, step, ti.cast(behaviour == bc.B_COMPOSITE_SINGLE_CARRY, ti.i32))
        elif behaviour == bc.B_COMPOSITE_DROP:
            st = self.drop(agent, obj)
        elif behaviour == bc.B_MOVE_AWAY:
            st = self.ppa_move(agent, obj, -1.0, step)
        elif behaviour == bc.B_COMPOSITE_MULTIPLE_CARRY:
            st = self.multiple_carry(agent, obj)
        elif behaviour == bc.B_COMPOSITE_DROP_PARTIAL:
            st = self.drop_partial(agent, obj)
        elif behaviour == bc.B_COMPOSITE_DROP_CUE:
            st = self.drop_cue(agent, obj, step)
        elif behaviour == bc.B_COMPOSITE_PICK_CUE:
            st = self.pick_cue(agent)
        elif behaviour == bc.B_COMPOSITE_SEND_SIGNAL:
            st = self.send_signal(agent, obj)
        elif behaviour == bc.B_COMPOSITE_RECEIVE_SIGNAL:
            st = self.receive_signal(agent)
        return st

    @ti.kernel
    def probe(self, mask: ti.types.ndarray(dtype=ti.i32, ndim=1), status: ti.types.ndarray(dtype=ti.i32, ndim=1),
              behaviour: ti.i32, obj: ti.i32, ordinal: ti.i32, step: ti.i32):
        """Run one leaf, in parallel, for every agent whose ``mask`` entry is set, into
        ``status`` (tests, debugging). Both are host arrays of one entry an agent, so a world
        that is never probed holds no memory for it."""
        self.s.prepare_loop(step)
        for a in range(self.s.N):
            if mask[a] != 0:
                status[a] = self.leaf(a, behaviour, obj, ordinal, step)

    @ti.func
    def ppa_move(self, a, obj, sign, step):
        """MoveTowards (sign 1) / MoveAway (sign -1). With ``ppa_moves`` (BeTr-GEESE's
        scbehaviors.py MoveTowards / MoveAway), a small PPA tree: its postcondition
        NeighbourObjects X first (sensing as that leaf does), success without a move when X is
        sensed, the move otherwise. As released, MoveAway has the same postcondition."""
        st = bc.FAILURE
        if ti.static(self.s.dims.ppa_moves):
            st = self.neighbour_objects(a, obj, step)
        if st != bc.SUCCESS:
            st = self.move_relative(a, obj, sign)
        return st

    # ---- helpers -----------------------------------------------------------------------------

    @ti.func
    def here(self, a):
        """The agent's current cell (it may have moved since the cells were binned)."""
        return self.f.cell_of(self.s.arena_of(a), self.s.agent_x[a], self.s.agent_y[a])

    @ti.func
    def here_local(self, a):
        """(cell, local cell) of the agent's current position."""
        cx, cy = self.f.cell_xy(self.s.agent_x[a], self.s.agent_y[a])
        local = cy * self.f.nx + cx
        return self.s.arena_of(a) * self.f.CPA + local, local

    @ti.func
    def status(self, ok):
        st = bc.FAILURE
        if ok:
            st = bc.SUCCESS
        return st

    @ti.func
    def step_len(self, a):
        s = self.s
        return s.force / (s.weight + ti.cast(s.agent_carried_fx[a], ti.f32) * (1.0 / WEIGHT_SCALE))

    @ti.func
    def caught(self, a):
        """1 when the agent stands in a cell a trap covers (caught for good), else 0."""
        c = 0
        if ti.static(self.f.BLOCKING):
            c = ti.cast((self.f.block_at(self.s.agent_x[a], self.s.agent_y[a]) & BLOCK_TRAP) != 0, ti.i32)
        return c

    @ti.func
    def move(self, a):
        s = self.s
        free = s.agent_attached[a] < 0
        if ti.static(self.f.BLOCKING):
            free = free & (self.caught(a) == 0)
        if free:
            step_len = self.step_len(a)
            hx = s.agent_hx[a]
            hy = s.agent_hy[a]
            x, y = s.moved(s.agent_x[a] + step_len * hx, s.agent_y[a] + step_len * hy)
            x, y, bounced = s.keep_inside(x, y)
            enter = 1
            if ti.static(self.f.BLOCKING):
                # Another cell that a solid obstacle covers is not entered: the agent stays.
                if (self.f.block_at(x, y) & BLOCK_SOLID) != 0:
                    if self.f.cell_of(s.arena_of(a), x, y) != self.here(a):
                        enter = 0
            if enter:
                s.agent_x[a] = x
                s.agent_y[a] = y
                if bounced:  # turned by pi
                    s.agent_hx[a] = -hx
                    s.agent_hy[a] = -hy

    @ti.func
    def ppa_step(self, a, go):
        """What BeTr-GEESE's PPA moves do once their heading is set (``go``: their target is
        known; see the module doc); returns the leaf's status."""
        s = self.s
        st = bc.FAILURE
        if self.caught(a) == 0:
            step_len = self.step_len(a)
            x = s.agent_x[a] + step_len * s.agent_hx[a]
            y = s.agent_y[a] + step_len * s.agent_hy[a]
            cx0, cy0 = self.f.cell_xy(s.agent_x[a], s.agent_y[a])
            cx1, cy1 = self.f.cell_xy(x, y)
            ahead = 0
            if cx1 != cx0 or cy1 != cy0:
                ahead = self.f.block_at(x, y) & (BLOCK_SOLID | BLOCK_TRAP)
            if ahead != 0:
                # Turn parallel to the edge the move would cross, keeping the sign of the
                # heading's component along it.
                if cx1 != cx0:
                    s.agent_hx[a] = 0.0
                    s.agent_hy[a] = ti.select(s.agent_hy[a] < 0.0, -1.0, 1.0)
                else:
                    s.agent_hx[a] = ti.select(s.agent_hx[a] < 0.0, -1.0, 1.0)
                    s.agent_hy[a] = 0.0
                self.move(a)
                st = bc.SUCCESS
            elif go:
                self.move(a)
                st = bc.SUCCESS
        return st

    @ti.func
    def head_to(self, a, tx, ty, sign):
        """Heading := the unit vector toward (sign 1) or away from (sign -1) (tx, ty)."""
        dx = (tx - self.s.agent_x[a]) * sign
        dy = (ty - self.s.agent_y[a]) * sign
        n2 = dx * dx + dy * dy
        if n2 > 0.0:
            inv = 1.0 / ti.sqrt(n2)
            self.s.agent_hx[a] = dx * inv
            self.s.agent_hy[a] = dy * inv

    @ti.func
    def remembered(self, a, obj):
        """Remembered static object of type ``obj``, or -1."""
        slot = self.s.memory_slot(obj)
        sid = NO_ID
        if slot >= 0:
            sid = self.s.agent_memory[a, slot]
        return sid

    @ti.func
    def remember(self, a, sid):
        slot = self.s.memory_slot(self.s.static_type[ti.cast(sid, ti.i32)])
        if slot >= 0:
            self.s.agent_memory[a, slot] = ti.cast(sid, self.s.SID)

    @ti.func
    def holds(self, a, it):
        """Whether item ``it`` is in the agent's carry slots."""
        found = 0
        for k in range(self.s.MAXC):
            if k < self.s.agent_ncarry[a] and self.s.agent_carry[a, k] == it:
                found = 1
        return found

    @ti.func
    def anchor_dist2(self, a, sid):
        dx = self.s.static_anchor_x[sid] - self.s.agent_x[a]
        dy = self.s.static_anchor_y[sid] - self.s.agent_y[a]
        return dx * dx + dy * dy

    # ---- conditions --------------------------------------------------------------------------

    @ti.func
    def neighbour_objects(self, a, obj, step):
        found = 0
        if ti.static(self.R == 0):
            found = self.neighbour_objects_own_cell(a, obj)
        else:
            found = self.neighbour_objects_range(a, obj)
        if ti.static(self.s.ALWAYS_TRUE):
            # The 2019 sense lists the agent itself among what is in its cell
            # (swarms/lib/space.py get_objects): a bare NeighbourObjects always succeeds.
            if obj == bc.OBJ_NONE:
                found = 1
        if ti.static(self.s.SENSE_FIRST):
            # The 2019 blackboard: every NeighbourObjects replaces it with the movable items it
            # sensed (sbehaviors.py NeighbourObjects.update); a pick-up reads it.
            mask = 0
            col = self.s.type_column(obj)
            if col >= 0 and found:
                mask = 1 << col
            elif obj == bc.OBJ_NONE:
                mask = self.sensed_item_types(a)
            self.s.agent_sense_step[a] = step
            self.s.agent_sense_mask[a] = mask
        return self.status(found)

    @ti.func
    def sensed_item_types(self, a):
        """Bit per item type column lying in a sensed cell."""
        c0 = self.here(a)
        mask = 0
        for j in range(self.n_around):
            c = self.around(c0, j)
            if c >= 0:
                for t in ti.static(range(N_ITEM_TYPES)):
                    if self.f.cell_type_count[c, t] > 0:
                        mask |= 1 << t
        return mask

    @ti.func
    def sense_dynamic(self, a, obj, c):
        """Whether cell ``c`` holds a dynamic X (item type, another agent's signal, a cue)."""
        s, f = self.s, self.f
        found = 0
        col = s.type_column(obj)
        if col >= 0:
            if f.cell_type_count[c, col] > 0:
                found = 1
        elif obj == bc.OBJ_SIGNAL:
            n = f.cell_signal_count[c]
            if c == f.agent_cell[a] and s.agent_signal[a] >= 0:
                n -= 1
            if n > 0:
                found = 1
        elif obj == bc.OBJ_CUE:
            if f.cell_cue[c] >= 0:
                found = 1
        return found

    @ti.func
    def sense_anything(self, a, c):
        """Whether cell ``c`` holds anything but the agent itself (besides static objects)."""
        f = self.f
        others = f.cell_agent_count[c]
        if c == f.agent_cell[a]:
            others -= 1
        found = 0
        if others > 0 or f.item_count(c) > 0 or f.cell_cue[c] >= 0:
            found = 1
        return found

    @ti.func
    def neighbour_objects_own_cell(self, a, obj):
        """Sensing radius 0: one cell, at most one static object per type, no distances."""
        s, f = self.s, self.f
        c, local = self.here_local(a)
        slot = s.memory_slot(obj)
        found = 0
        if slot >= 0:
            sid = f.cover_at(local, slot)
            if sid >= 0:
                found = 1
                if s.agent_memory[a, slot] != sid:  # no store (and no dirty line) when known
                    s.agent_memory[a, slot] = ti.cast(sid, s.SID)
        elif obj == bc.OBJ_NONE:
            found = self.sense_anything(a, c)
            for k in ti.static(range(N_MEM)):
                sid = f.cover_at(local, k)
                if sid >= 0:
                    found = 1
                    if s.agent_memory[a, k] != sid:
                        s.agent_memory[a, k] = ti.cast(sid, s.SID)
        else:
            found = self.sense_dynamic(a, obj, c)
        return found

    @ti.func
    def neighbour_objects_range(self, a, obj):
        """Sensing radius R > 0: every cell within R; the nearest static object (by anchor)."""
        s, f = self.s, self.f
        c0 = self.here(a)
        slot = s.memory_slot(obj)
        found = 0
        best = ti.Vector([NO_ID, NO_ID, NO_ID])
        best_d = ti.Vector([BIG, BIG, BIG])
        for j in range(self.n_around):
            c = self.around(c0, j)
            if c >= 0:
                if obj == bc.OBJ_NONE or slot >= 0:
                    for k in ti.static(range(N_MEM)):
                        if obj == bc.OBJ_NONE or slot == k:
                            sid = f.covers(c, k)
                            if sid >= 0:
                                found = 1
                                d2 = self.anchor_dist2(a, sid)
                                if d2 < best_d[k]:
                                    best_d[k] = d2
                                    best[k] = sid
                if obj == bc.OBJ_NONE:
                    if self.sense_anything(a, c):
                        found = 1
                elif slot < 0:
                    if self.sense_dynamic(a, obj, c):
                        found = 1
        for k in ti.static(range(N_MEM)):
            if best[k] >= 0:
                if s.agent_memory[a, k] != best[k]:
                    s.agent_memory[a, k] = ti.cast(best[k], s.SID)
        return found

    @ti.func
    def is_dropable(self, a, obj):
        ok = 0
        if ti.static(self.s.ALWAYS_TRUE):
            # 2019: the remembered object of that type has `dropable` (Hub, Obstacles), wherever
            # the agent stands (sbehaviors.py IsDropable.update; objects.py); the hub is always
            # remembered, so IsDropable Hub always succeeds.
            if obj == bc.OBJ_HUB or obj == bc.OBJ_OBSTACLES:
                if self.remembered(a, obj) >= 0:
                    ok = 1
        else:
            _c, local = self.here_local(a)
            if obj == bc.OBJ_HUB:
                if self.f.cover_at(local, MEM_HUB) >= 0:
                    ok = 1
            elif obj == bc.OBJ_OBSTACLES:
                if self.f.cover_at(local, MEM_OBSTACLES) >= 0:
                    ok = 1
        return self.status(ok)

    @ti.func
    def is_visited_before(self, a, obj):
        return self.status(self.remembered(a, obj) >= 0)

    @ti.func
    def is_carrying(self, a, obj):
        s = self.s
        ok = 0
        for k in range(s.MAXC):
            if k < s.agent_ncarry[a]:
                if obj == bc.OBJ_NONE or s.item_type[s.agent_carry[a, k]] == obj:
                    ok = 1
        return self.status(ok)

    @ti.func
    def is_in_partial_attached(self, a, obj):
        att = self.s.agent_attached[a]
        ok = 0
        if att >= 0:
            if obj == bc.OBJ_NONE or self.s.item_type[att] == obj:
                ok = 1
        return self.status(ok)

    # ---- actions -----------------------------------------------------------------------------

    @ti.func
    def move_relative(self, a, obj, sign):
        sid = self.remembered(a, obj)
        st = bc.FAILURE
        if sid >= 0:
            self.head_to(a, self.s.static_anchor_x[sid], self.s.static_anchor_y[sid], sign)
        if ti.static(self.s.dims.ppa_moves and self.f.BLOCKING):
            st = self.ppa_step(a, sid >= 0)
        elif sid >= 0:
            self.move(a)
            st = bc.SUCCESS
        return st

    @ti.func
    def explore(self, a, ordinal, step):
        s = self.s
        level = s.draw(a, rng.PURPOSE_EXPLORE + ordinal * rng.PURPOSE_STRIDE) >> ti.u32(32 - TURN_BITS)
        cs = self.turn_cos[ti.cast(level, ti.i32)]
        sn = self.turn_sin[ti.cast(level, ti.i32)]
        hx = s.agent_hx[a]
        hy = s.agent_hy[a]
        nx = hx * cs - hy * sn
        ny = hx * sn + hy * cs
        k = 1.5 - 0.5 * (nx * nx + ny * ny)  # one Newton step keeps the heading a unit vector
        s.agent_hx[a] = nx * k
        s.agent_hy[a] = ny * k
        st = bc.SUCCESS
        if ti.static(self.s.dims.ppa_moves and self.f.BLOCKING):
            st = self.ppa_step(a, 1)
        else:
            self.move(a)
        return st

    @ti.func
    def single_carry(self, a, obj, step, claim):
        """CompositeSingleCarry (``claim`` 1), or IsCarryable (``claim`` 0: whether there is an
        item it would take, nothing claimed)."""
        s, f = self.s, self.f
        col = s.type_column(obj)
        ok = 0
        n = s.agent_ncarry[a]
        # (The claim list bounds the claims of one tick: a tree may claim, cancel by dropping,
        # and claim again.)
        sensed = 1
        if ti.static(s.SENSE_FIRST):
            # 2019: the item must be on the blackboard, put there by this tick's last sense.
            if col >= 0 and claim:
                if s.agent_sense_step[a] != step or (s.agent_sense_mask[a] >> col) & 1 == 0:
                    sensed = 0
        if col >= 0 and sensed and s.agent_attached[a] < 0 and n < s.MAXC and (s.agent_nclaims[a] < s.MAXC or not claim):
            remaining = s.capacity_fx - s.agent_carried_fx[a]
            base = s.draw(a, rng.PURPOSE_CHOICE)
            best = NO_ID
            best_key = ti.u32(0)
            c0 = self.here(a)
            for j in range(self.n_around):
                c = self.around(c0, j)
                if c >= 0:
                    if f.cell_type_count[c, col] > 0:
                        start, end = f.item_span(c)
                        for k in range(start, end):
                            it = f.cell_items[k]
                            if (
                                s.item_type[it] == obj
                                and s.item_carrier[it] < 0
                                and s.item_weight_fx[it] < remaining
                                and not self.holds(a, it)
                            ):
                                # A per-agent pseudo-random order over the items, so that
                                # agents at one pile mostly pick different ones.
                                key = rng.hash_suffix(base, s.local_item(it), 0)
                                if best < 0 or key < best_key or (key == best_key and it < best):
                                    best = it
                                    best_key = key
            if best >= 0 and not claim:
                ok = 1
            elif best >= 0:
                s.agent_carry[a, n] = best
                s.agent_pending[a] |= 1 << n
                s.agent_ncarry[a] = n + 1
                s.agent_carried_fx[a] += s.item_weight_fx[best]
                m = ti.cast(s.agent_nclaims[a], ti.i32)
                s.agent_claims[a, m] = best
                s.agent_nclaims[a] = ti.cast(m + 1, s.agent_nclaims.dtype)
                s.agent_flags[a] = s.agent_flags[a] | ti.cast(F_CLAIM, ti.i8)  # its own flags: no atomic
                ti.atomic_min(s.item_claim[best], s.claim_priority(a))
                ok = 1
        return self.status(ok)

    @ti.func
    def drop(self, a, obj):
        s = self.s
        n = s.agent_ncarry[a]
        slot = -1
        for k in range(s.MAXC):
            kk = s.MAXC - 1 - k
            if slot < 0 and kk < n:
                if obj == bc.OBJ_NONE or s.item_type[s.agent_carry[a, kk]] == obj:
                    slot = kk
        ok = 0
        if slot >= 0:
            it = s.agent_carry[a, slot]
            pend = s.agent_pending[a]
            was_pending = (pend >> slot) & 1
            for k in range(s.MAXC - 1):
                if k >= slot and k + 1 < n:
                    s.agent_carry[a, k] = s.agent_carry[a, k + 1]
            s.agent_carry[a, n - 1] = NO_ID
            s.agent_pending[a] = (pend & ((1 << slot) - 1)) | ((pend >> (slot + 1)) << slot)
            s.agent_ncarry[a] = n - 1
            s.agent_carried_fx[a] -= s.item_weight_fx[it]
            if was_pending == 0:
                # The agent owns the item, and no other agent can see it this tick (a carried
                # item is in no cell list): its fields may change at once.
                x = s.agent_x[a]
                y = s.agent_y[a]
                s.item_x[it] = x
                s.item_y[it] = y
                s.item_carrier[it] = NO_ID
                s.stamp(it, a)
                self.f.item_cell[it] = self.f.cell_of(s.arena_of(a), x, y)
                s.arena_items_dirty[s.arena_of(a)] = 1  # every writer stores the same 1
                if self.fit.enters_goal(it, x, y):
                    if self.fit.owns(it, a):
                        self.fit.add_task(a, s.item_weight[it])
            # else: a claim made and dropped in the same tick is a no-op: the item stays put.
            ok = 1
        return self.status(ok)

    @ti.func
    def multiple_carry(self, a, obj):
        s, f = self.s, self.f
        att = s.agent_attached[a]
        ok = 0
        if att >= 0:
            if obj == bc.OBJ_NONE or s.item_type[att] == obj:
                ok = 1
        elif s.agent_ncarry[a] == 0:
            if ti.static(s.HEAVY):  # without heavy items there is nothing to attach to
                best = NO_ID
                best_p = 0
                best_q = 0
                c0 = self.here(a)
                for j in range(self.n_around):
                    c = self.around(c0, j)
                    if c >= 0:
                        start, end = f.item_span(c)
                        for k in range(start, end):
                            it = f.cell_items[k]
                            if (obj == bc.OBJ_NONE or s.item_type[it] == obj) and s.is_heavy(it):
                                n_att = s.item_attached[it]
                                # Rank (p, q, id), lowest first: objects still needing helpers
                                # first, most attached first; then the least attached.
                                p = 1
                                q = n_att
                                if n_att * s.capacity_fx < s.item_weight_fx[it]:
                                    p = 0
                                    q = -n_att
                                if (
                                    best < 0
                                    or p < best_p
                                    or (p == best_p and (q < best_q or (q == best_q and it < best)))
                                ):
                                    best = it
                                    best_p = p
                                    best_q = q
                if best >= 0:
                    s.agent_attached[a] = best
                    self.fit.mark_attach(a)
                    ok = 1
        return self.status(ok)

    @ti.func
    def drop_partial(self, a, obj):
        s = self.s
        att = s.agent_attached[a]
        ok = 0
        if att >= 0:
            if obj == bc.OBJ_NONE or s.item_type[att] == obj:
                s.agent_attached[a] = NO_ID
                ok = 1
        return self.status(ok)

    @ti.func
    def cue_sensed(self, a):
        f = self.f
        c0 = self.here(a)
        found = 0
        for j in range(self.n_around):
            c = self.around(c0, j)
            if c >= 0:
                if f.cell_cue[c] >= 0:
                    found = 1
        return found

    @ti.func
    def drop_cue(self, a, obj, step):
        s, f = self.s, self.f
        sid = self.remembered(a, obj)
        ok = 0
        if sid >= 0 and (s.agent_flags[a] & F_CUE) == 0:
            if not self.cue_sensed(a):
                c = self.here(a)
                ti.atomic_min(f.cell_cue_claim[c], s.claim_priority(a))
                s.agent_flags[a] = s.agent_flags[a] | ti.cast(F_CUE, ti.i8)  # its own flags: no atomic
                s.agent_cue_cell[a] = c
                s.agent_cue_object[a] = ti.cast(sid, s.SID)
                s.agent_cue_x[a] = s.agent_x[a]
                s.agent_cue_y[a] = s.agent_y[a]
                ok = 1
        return self.status(ok)

    @ti.func
    def pick_cue(self, a):
        s, f = self.s, self.f
        c0 = self.here(a)
        best = -1
        best_d = BIG
        for j in range(self.n_around):
            c = self.around(c0, j)
            if c >= 0:
                if f.cell_cue[c] >= 0:
                    ddx = f.cell_cue_x[c] - s.agent_x[a]
                    ddy = f.cell_cue_y[c] - s.agent_y[a]
                    d2 = ddx * ddx + ddy * ddy
                    if best < 0 or d2 < best_d:
                        best = c
                        best_d = d2
        ok = 0
        if best >= 0:
            self.remember(a, f.cell_cue[best])
            self.head_to(a, f.cell_cue_x[best], f.cell_cue_y[best], 1.0)
            ok = 1
        return self.status(ok)

    @ti.func
    def send_signal(self, a, obj):
        s = self.s
        sid = self.remembered(a, obj)
        ok = 0
        if sid >= 0 and s.agent_signal[a] < 0 and s.agent_signal_next[a] < 0:
            s.agent_signal_next[a] = ti.cast(sid, s.SID)
            s.agent_flags[a] = s.agent_flags[a] | ti.cast(F_SIGNAL, ti.i8)  # its own flags: no atomic
            ok = 1
        return self.status(ok)

    @ti.func
    def receive_signal(self, a):
        s, f = self.s, self.f
        c0 = self.here(a)
        best = NO_ID
        for j in range(self.n_around):
            c = self.around(c0, j)
            if c >= 0:
                if f.cell_signal_count[c] > 0:
                    start, end = f.agent_span(c)
                    for k in range(start, end):
                        b = f.cell_agents[k]
                        if b != a and s.agent_signal[b] >= 0:
                            if best < 0 or b < best:
                                best = b
        ok = 0
        if best >= 0:
            self.remember(a, s.agent_signal[best])
            ok = 1
        return self.status(ok)
