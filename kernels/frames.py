"""Frames for replays: one arena's agents and items copied into a device buffer of frames.

A replay records the world every K steps. Reading Taichi fields back one by one costs about
100 us per field (a kernel launch and an allocation each), several times a whole step of a
100-agent world (~30 us), and even one extra kernel launch per frame costs about a step, so
recording that way would slow a small world down by tens of percent. Instead the recording is
fused into the world's step kernel (``World.set_extra(buffer)``: :meth:`FrameBuffer.loops`
runs at the end of every step's launch): after every K-th step it packs the frame into slot
``(steps // K) % capacity`` of a buffer of many frames on the device; on other steps it is a
test and a branch. The host copies the whole buffer back when it is full (three ``to_numpy``
calls per ``capacity`` frames). :meth:`FrameBuffer.record` packs a frame in a launch of its
own (the first frame of a replay, the last when it is no multiple of K).

Per frame and arena-local agent ``j``: position and a state code (``AGENT_*``: what it
carries). Per arena-local item ``k``: position (a single-carried item is where its carrier
stands: the stored item position is synchronised lazily, see ``WorldState.sync_carried``) and
state bits (``ITEM_*``). Per frame: the step count and the arena's task score as fixed-point
item weight in goal, an integer sum, so exactly the sum of ``Fitness.compute_scores``.
K and the arena are data (0-d fields), so one compiled step serves every frame interval.

The loops only read the world's fields: recording never changes a run.
"""

import taichi as ti

from gebt.kernels import bytecode as bc

# Agent state codes.
AGENT_IDLE = 0  # carries nothing
AGENT_FOOD = 1  # carries food (its first slot holds a food item)
AGENT_DEBRIS = 2  # carries debris
AGENT_ATTACHED = 3  # attached to a heavy item

# Item state bits.
ITEM_CARRIED = 1  # single-carried (drawn with its carrier)
ITEM_IN_GOAL = 2  # in its goal state (counts for the task score)
ITEM_HELD = 4  # a heavy item with agents attached

# What the codes mean, by name, for readers without the kernels (gebt.analysis draws frames).
AGENT_STATES = ("idle", "food", "debris", "attached")  # AGENT_STATES[code]
ITEM_BITS = {"carried": ITEM_CARRIED, "in_goal": ITEM_IN_GOAL, "held": ITEM_HELD}

# Column of FrameBuffer.codes after the agents' and items' codes.
COL_STEP = 0


@ti.data_oriented
class FrameBuffer:
    """A device buffer of ``capacity`` frames of one arena of a world.

    Args:
        state: the world's :class:`gebt.kernels.world_state.WorldState`
        fitness: its :class:`gebt.kernels.fitness.Fitness` (for the goal test)
        capacity: frames held before the host must copy them back (a compile-time size;
            the frame interval and the arena are data, :meth:`configure`, so one compiled
            step serves every interval)

    Fields (``A`` agents and ``I`` items per arena):
        ``pos[slot, j, 0:2]``     agent ``j`` (``j < A``) or item ``j - A`` position
        ``codes[slot, j]``        agent codes, then item bits, then the frame's step count
        ``score[slot]``           the arena's item weight in goal (fixed point, 64-bit)
    """

    def __init__(self, state, fitness, capacity):
        d = state.dims
        self.s = state
        self.fit = fitness
        self.A = d.agents_per_arena
        self.I = d.items_per_arena
        self.capacity = int(capacity)
        self.extra_cols = 1
        self.pos = ti.field(ti.f32, (self.capacity, max(self.A + self.I, 1), 2))
        self.codes = ti.field(ti.i32, (self.capacity, self.A + self.I + self.extra_cols))
        self.score = ti.field(ti.i64, self.capacity)  # an arena's weight sum: 64-bit, as arena_score_fx
        self.every = ti.field(ti.i32, ())  # 0: the fused recording is off
        self.arena = ti.field(ti.i32, ())

    def configure(self, every, arena=0):
        """Record arena ``arena`` every ``every`` steps from the fused loops (0: off)."""
        self.every[None] = int(every)
        self.arena[None] = int(arena)

    @ti.func
    def pack(self, slot, arena, step):
        """Pack arena ``arena``'s agents and items into frame ``slot``, stamped ``step``.
        Call it only where its loops run serially (inside a branch): the score is a plain sum."""
        s = self.s
        A, I = ti.static(self.A, self.I)
        for j in range(A):
            a = arena * A + j
            self.pos[slot, j, 0] = s.agent_x[a]
            self.pos[slot, j, 1] = s.agent_y[a]
            code = AGENT_IDLE
            if s.agent_attached[a] >= 0:
                code = AGENT_ATTACHED
            elif s.agent_ncarry[a] > 0:
                code = AGENT_DEBRIS
                if s.item_type[s.agent_carry[a, 0]] == bc.OBJ_FOOD:
                    code = AGENT_FOOD
            self.codes[slot, j] = code
        self.codes[slot, A + I + COL_STEP] = step
        score = ti.i64(0)
        for k in range(I):
            i = arena * I + k
            x = s.item_x[i]
            y = s.item_y[i]
            bits = 0
            c = s.item_carrier[i]
            if c >= 0:
                x = s.agent_x[c]
                y = s.agent_y[c]
                bits |= ITEM_CARRIED
            if self.fit.in_goal(i, x, y):
                bits |= ITEM_IN_GOAL
                score += ti.cast(s.item_weight_fx[i], ti.i64)
            if ti.static(s.HEAVY):
                if s.item_attached[i] > 0:
                    bits |= ITEM_HELD
            self.pos[slot, A + k, 0] = x
            self.pos[slot, A + k, 1] = y
            self.codes[slot, A + k] = bits
        self.score[slot] = score

    @ti.kernel
    def record(self, slot: ti.i32, arena: ti.i32, step: ti.i32):
        """Pack a frame now (one launch; the first frame of a replay, or a live view)."""
        if slot >= 0:  # one serial task: a frame is one arena, too small to share out
            self.pack(slot, arena, step)

    @ti.func
    def loops(self, step):
        """Fused into the world's step kernel (``World.set_extra``): after step ``step`` the
        world has made ``step + 1`` steps; every ``every``-th, pack a frame into slot
        ``(step + 1) // every % capacity``. Costs one serial task per step that is not a
        frame step (a test and a branch) and no launch at all."""
        n = step + 1
        every = self.every[None]
        if every > 0:
            if n % every == 0:
                self.pack((n // every) % self.capacity, self.arena[None], n)
