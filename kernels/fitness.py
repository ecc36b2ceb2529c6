"""Per-agent fitness accounting (docs/MODEL.md §5) and per-arena task scores (docs/MODEL.md §3).

Per agent, for the current generation (the GEESE loop resets them with :meth:`reset` when an
agent adopts a new genome):

``task[a]``         O, task fitness: weight this agent brought to a goal. Foraging: food weight
                    it dropped inside a hub. Transport: the full weight of every heavy object
                    that reached a hub while the agent was attached to it. Maintenance: debris
                    weight it dropped beyond the boundary. Each item is credited once, the first
                    time it reaches its goal, so carrying an item out and back in earns nothing.
                    With fitness.delivery net, O is the agent's net change to the weight in
                    goal: each entry credits the item's weight, and each pick-up of an item
                    lying in its goal (a heavy item pushed out of it) debits it: O can be negative.
``explore[a]``      E, exploration: distinct cells of its arena visited (bitset ``visited``; in
                    arenas of more cells than ``Dims.explore_bits``, the bits set in a hashed
                    set, which fitness reads through ``explore_of(a)``: the count, or its
                    linear-counting estimate with ``Dims.explore_estimate`` linear).
P, prospective      weight carried now (its share, weight / attached agents, of a heavy object
                    it is attached to; with fitness.prospective undelivered, only of items that
                    never reached their goal): not stored, computed where it is read (kernels
                    call ``prospective_of(a)``, the host :meth:`prospective_into`).
``progress_fx[a]``  G, progress along the delivery chain (``Dims.progress`` only), in fixed
                    point: per item, its weight x the share of its way to its goal that it
                    covered for the first time while this agent carried it (a heavy item's
                    gain split among the agents attached to it). An item's way is its distance
                    to its goal where it was placed; its best distance so far only shrinks,
                    so carrying an item back and forth earns nothing twice, and all of an
                    item's G together is at most its weight (what O pays for delivering it).

A world built without per-agent fitness (``Dims.agent_fitness`` false: the test phase, which
only scores arenas) keeps one-entry stubs of these fields and leaves the accounting out of
its kernels; goals and arena scores are the same either way.

Goals: a Food item's goal is to be inside a hub's footprint; a Debris item's goal is to be
farther than ``boundary`` from its home hub's centre. An arena's task score is the percentage
of its item weight in goal (carried items count where their carrier stands).
All sums that several threads add to are integers (fixed-point weights), so they do not depend
on thread order.
"""

import numpy as np
import taichi as ti

from gebt.kernels import bytecode as bc
from gebt.kernels import rng
from gebt.kernels.world_state import MEM_HUB, WEIGHT_SCALE


@ti.data_oriented
class Fitness:
    def __init__(self, state, field):
        self.s = state
        self.f = field
        d = state.dims
        self.enabled = d.agent_fitness
        N = state.agent_x.shape[0] if self.enabled else 1  # as allocated (at least 1)
        self.W = d.explore_words if self.enabled else 1
        self.exact = d.explore_exact
        self.bits = d.explore_bits
        self.LINEAR = d.explore_linear
        self.task = ti.field(ti.f32, N)
        self.explore = ti.field(ti.i16, N)  # at most explore_bits (2048): 16 bits hold it
        self.visited = ti.field(ti.u32, (N, self.W))
        # task_credit_state: O as a state, summed in fixed point each step.
        self.task_fx = ti.field(ti.i32, N if state.CREDIT_STATE else 1)
        # Progress (G): per agent in fixed point (summed by several items' carriers at once);
        # per item its way to the goal where placed, its best distance so far and this step's
        # gain (read by the agents attached to a heavy item).
        self.PROGRESS = d.progress
        NP, MP = (N, state.item_x.shape[0]) if self.PROGRESS else (1, 1)
        self.progress_fx = ti.field(ti.i32, NP)
        self.item_way = ti.field(ti.f32, MP)
        self.item_best = ti.field(ti.f32, MP)
        self.item_gain = ti.field(ti.i32, MP if state.HEAVY else 1)
        # fitness.credit: own. Each agent counts its generations; an item picked up keeps its
        # carrier's count, and an agent keeps its count when it attached to a heavy item: a load
        # whose count is not the agent's own now came from an earlier genome of the agent.
        self.OWN = d.own_credit
        NO, MO = (N, state.item_x.shape[0]) if self.OWN else (1, 1)
        self.agent_gen = ti.field(ti.i32, NO)
        self.item_gen = ti.field(ti.i32, MO)
        self.attach_gen = ti.field(ti.i32, NO if state.HEAVY else 1)
        # fitness.prospective: undelivered. P leaves out loads that reached their goal once.
        self.UNDELIVERED = d.prospective_undelivered
        # fitness.delivery: net. O credits every entry into a goal and debits every exit.
        self.NET = d.net_delivery

    @ti.func
    def mark_pick(self, i, a):
        """Agent ``a`` has picked item ``i`` up (its claim won)."""
        if ti.static(self.OWN):
            self.item_gen[i] = self.agent_gen[a]

    @ti.func
    def mark_attach(self, a):
        """Agent ``a`` has attached to a heavy item."""
        if ti.static(self.OWN and self.s.HEAVY):
            self.attach_gen[a] = self.agent_gen[a]

    @ti.func
    def owns(self, i, a):
        """Whether agent ``a``'s current genome picked up item ``i``, which it carries (always
        true unless fitness.credit is own)."""
        ok = True
        if ti.static(self.OWN):
            ok = self.item_gen[i] == self.agent_gen[a]
        return ok

    @ti.func
    def owns_attachment(self, a):
        """Whether agent ``a``'s current genome attached it to the heavy item it is attached to."""
        ok = True
        if ti.static(self.OWN):
            ok = self.attach_gen[a] == self.agent_gen[a]
        return ok

    @ti.func
    def add_task(self, a, weight):
        """O of agent ``a`` += ``weight`` (a credited delivery)."""
        if ti.static(self.enabled):
            self.task[a] += weight

    @ti.func
    def enters_goal(self, i, x, y):
        """Item ``i``, put down (or pushed, without fitness.delivery net) at (x, y), enters its
        goal: marks it delivered and returns whether that earns O (its first entry; with
        fitness.delivery net, every entry: a heavy item's entries are then told apart from its
        steps inside the goal by the resolver itself)."""
        s = self.s
        earns = False
        if ti.static(self.NET):
            if self.in_goal(i, x, y):
                s.item_credited[i] = 1
                earns = True
        elif s.item_credited[i] != 1 and self.in_goal(i, x, y):
            s.item_credited[i] = 1  # once, even when nobody earns it (fitness.credit: own)
            earns = True
        return earns

    @ti.func
    def take_out(self, i, a):
        """Agent ``a`` has picked item ``i`` up where it lay: with fitness.delivery net, an item
        taken out of its goal costs the taker its weight (whichever genome brought it there)."""
        if ti.static(self.NET):
            if self.in_goal(i, self.s.item_x[i], self.s.item_y[i]):
                self.add_task(a, -self.s.item_weight[i])

    @ti.func
    def in_goal(self, i, x, y):
        """Whether item ``i`` standing at (x, y) is in its goal state (1 or 0)."""
        s = self.s
        ok = False  # pragma: no mutate (both branches set it; Taichi wants it defined first)
        if s.item_type[i] == bc.OBJ_DEBRIS:
            if ti.static(s.DEBRIS):  # a world without debris stores no homes
                ok = self.home_dist2(i, x, y) > s.boundary * s.boundary
        else:
            ok = self.f.covers(self.f.cell_of(s.item_arena_of(i), x, y), MEM_HUB) >= 0
        return ti.cast(ok, ti.i32)

    @ti.func
    def home_dist2(self, i, x, y):
        """Squared distance of (x, y) from debris item ``i``'s home hub."""
        s = self.s
        h = s.item_home[i]
        dx = x - s.static_x[h]
        dy = y - s.static_y[h]
        return dx * dx + dy * dy

    @ti.func
    def to_goal(self, i, x, y):
        """How far item ``i`` standing at (x, y) is from its goal: debris, from beyond the
        boundary around its home hub; food, from the edge of the nearest hub (0 inside it)."""
        s = self.s
        out = 0.0
        if s.item_type[i] == bc.OBJ_DEBRIS:
            if ti.static(s.DEBRIS):
                out = ti.max(s.boundary - ti.sqrt(self.home_dist2(i, x, y)), 0.0)
        else:
            out = 3.0e38
            for h in range(s.S):
                if s.static_type[h] == bc.OBJ_HUB:
                    dx = x - s.static_x[h]
                    dy = y - s.static_y[h]
                    out = ti.min(out, ti.max(ti.sqrt(dx * dx + dy * dy) - s.static_radius[h], 0.0))
        return out

    @ti.func
    def progress_loops(self):
        """G: credit every carried or pushed item's new best distance to its goal to the
        agents moving it (after the step's moves; a carried item stands where its carrier
        does)."""
        s = self.s
        if ti.static(self.PROGRESS):
            for i in range(s.M):
                c = s.item_carrier[i]
                moving = c >= 0
                x, y = s.item_x[i], s.item_y[i]
                if c >= 0:
                    x, y = s.agent_x[c], s.agent_y[c]
                if ti.static(s.HEAVY):
                    moving = moving or s.item_attached[i] > 0
                gain = 0
                if moving and self.item_way[i] > 0.0:
                    d = self.to_goal(i, x, y)
                    if d < self.item_best[i]:
                        share = (self.item_best[i] - d) / self.item_way[i]
                        gain = ti.cast(ti.round(share * s.item_weight[i] * WEIGHT_SCALE), ti.i32)
                        self.item_best[i] = d
                if c >= 0 and gain > 0:
                    if self.owns(i, c):
                        ti.atomic_add(self.progress_fx[c], gain)
                if ti.static(s.HEAVY):
                    self.item_gain[i] = gain if c < 0 else 0
            if ti.static(s.HEAVY):
                for a in range(s.N):
                    h = s.agent_attached[a]
                    if h >= 0 and self.owns_attachment(a):
                        self.progress_fx[a] += self.item_gain[h] // ti.max(s.item_attached[h], 1)

    @ti.func
    def progress_of(self, a):
        return ti.cast(self.progress_fx[a], ti.f32) * (1.0 / WEIGHT_SCALE)

    @ti.func
    def explore_of(self, a):
        """E of agent ``a`` as fitness reads it: the cells counted, or with a hashed set and
        ``Dims.explore_estimate`` linear, the linear-counting estimate ``-m ln(z / m)`` of the
        distinct cells behind its ``m - z`` set bits (``z`` held at 1 or more: a full set reads
        as ``m ln m``)."""
        e = ti.cast(self.explore[a], ti.f32)
        if ti.static(self.LINEAR):
            m = ti.cast(self.bits, ti.f32)
            z = ti.max(m - e, 1.0)
            e = -m * ti.log(z / m)
        return e

    def explore_numpy(self, counts):
        """The host's copy of :meth:`explore_of` for an array of ``explore`` counts (returned as
        they are unless the estimate is linear)."""
        if not self.LINEAR:
            return counts
        m = np.float32(self.bits)
        return -m * np.log(np.maximum(m - np.asarray(counts, np.float32), np.float32(1.0)) / m)

    @ti.func
    def account(self, a, cell):
        """Mark ``cell`` visited by agent ``a`` (E counts newly visited cells)."""
        if ti.static(self.enabled):
            bit = self.f.local_cell(cell)
            if ti.static(not self.exact):
                bit = ti.cast(rng.mix32(bit) % ti.u32(self.bits), ti.i32)
            w = bit >> 5
            m = ti.u32(1) << ti.cast(bit & 31, ti.u32)
            old = self.visited[a, w]
            if (old & m) == ti.u32(0):
                self.visited[a, w] = old | m
                self.explore[a] = self.explore[a] + ti.cast(1, ti.i16)  # its own count: no atomic

    @ti.func
    def credit_state_loops(self):
        """task_credit_state: O := the weight of the items lying in their goal whose last toucher
        is the agent, stamped with the phenotype it runs now (the 2019 get_food_in_hub,
        sf/agent.py; another agent who picks the item up takes the credit away). Heavy items
        carry no stamp (several agents detach at once), so they earn nobody anything, as in the
        2019 transport code."""
        s = self.s
        if ti.static(self.enabled):
            for a in range(s.N):
                self.task_fx[a] = 0
            for i in range(s.M):
                t = s.item_toucher[i]
                if t >= 0 and s.item_carrier[i] < 0 and not s.is_heavy(i):
                    if s.item_stamp_pheno[i] == s.agent_pheno[t] and self.in_goal(i, s.item_x[i], s.item_y[i]):
                        ti.atomic_add(self.task_fx[t], s.item_weight_fx[i])
            for a in range(s.N):
                self.task[a] = ti.cast(self.task_fx[a], ti.f32) * (1.0 / WEIGHT_SCALE)

    @ti.func
    def account_loop(self):
        if ti.static(self.enabled):
            for a in range(self.s.N):
                self.account(a, self.f.agent_cell[a])

    @ti.func
    def undelivered(self, i):
        """Whether item ``i`` has never reached its goal (always true unless
        fitness.prospective is undelivered, where only such loads count for P)."""
        ok = True
        if ti.static(self.UNDELIVERED):
            ok = self.s.item_credited[i] != 1
        return ok

    @ti.func
    def prospective_of(self, a):
        s = self.s
        fx = s.agent_carried_fx[a]
        if ti.static(self.OWN or self.UNDELIVERED):  # read after the claims resolved
            fx = 0
            for k in range(s.MAXC):
                if k < s.agent_ncarry[a]:
                    it = s.agent_carry[a, k]
                    if self.owns(it, a) and self.undelivered(it):
                        fx += s.item_weight_fx[it]
        p = ti.cast(fx, ti.f32) * (1.0 / WEIGHT_SCALE)
        if ti.static(s.HEAVY):  # only heavy items are attached to
            att = s.agent_attached[a]
            if att >= 0 and self.owns_attachment(a) and self.undelivered(att):
                p += s.item_weight[att] / ti.cast(ti.max(s.item_attached[att], 1), ti.f32)
        return p

    @ti.func
    def reset_agent(self, a):
        if ti.static(self.enabled):
            if ti.static(self.OWN):
                self.agent_gen[a] += 1  # what it carries now is an earlier genome's
            self.task[a] = 0.0
            self.explore[a] = ti.cast(0, ti.i16)
            if ti.static(self.PROGRESS):
                self.progress_fx[a] = 0
            for w in range(self.W):
                self.visited[a, w] = ti.u32(0)
            self.account(a, self.f.agent_cell[a])  # the cell it stands in is visited: E = 1

    @ti.kernel
    def _reset(self, ids: ti.types.ndarray(dtype=ti.i32, ndim=1), n: ti.i32):
        for k in range(n):
            self.reset_agent(ids[k])

    def reset(self, agent_ids):
        """Start a new generation for ``agent_ids`` (int array): O := 0, and the visited set
        and E restart from the cell the agent stands in (E = 1). Cells are counted when an
        agent enters them (at the end of a step)."""
        ids = np.ascontiguousarray(agent_ids, dtype=np.int32).ravel()
        if ids.size:
            self._reset(ids, ids.size)

    @ti.kernel
    def reset_all(self):
        for a in range(self.s.N):
            self.reset_agent(a)

    @ti.kernel
    def prospective_into(self, out: ti.types.ndarray(dtype=ti.f32, ndim=1)):
        """P of every agent into ``out`` (length N)."""
        for a in range(self.s.N):
            out[a] = self.prospective_of(a)

    @ti.kernel
    def mark_initial_credit(self):
        """Items placed in their goal are credited already: reaching it earns nobody anything."""
        s = self.s
        for i in range(s.M):
            s.item_credited[i] = self.in_goal(i, s.item_x[i], s.item_y[i])
            if ti.static(self.PROGRESS):  # an item's way to its goal starts where it is placed
                d = self.to_goal(i, s.item_x[i], s.item_y[i])
                self.item_way[i] = d
                self.item_best[i] = d

    @ti.kernel
    def compute_scores(self):
        """arena_score_fx[k] := fixed-point item weight in goal in arena k."""
        s = self.s
        s.sync_carried_loop()
        for k in range(s.K):
            s.arena_score_fx[k] = 0
        for i in range(s.M):
            if self.in_goal(i, s.item_x[i], s.item_y[i]):
                ti.atomic_add(s.arena_score_fx[s.item_arena_of(i)], ti.cast(s.item_weight_fx[i], ti.i64))

    def scores(self):
        """Task score of every arena, in percent (numpy float64 array of length K)."""
        self.compute_scores()
        got = self.s.arena_score_fx.to_numpy().astype(np.float64)
        total = self.s.arena_total_fx.to_numpy().astype(np.float64)
        return 100.0 * got / np.maximum(total, 1)  # an arena without items scores 0
