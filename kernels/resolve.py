"""After the tick: claims -> grants, heavy-object motion, accounting, and the next binning.

:meth:`Resolver.step` is a whole simulation step in one kernel launch, made of top-level loops
that run one after the other (each one parallel, with a barrier between them):

prepare    (arenas) this step's hash prefix per arena (``WorldState.prepare_loop``).
tick       every agent runs its program (``gebt.kernels.interpreter``, leaves in ``gebt.kernels.behaviours``).
grant      (agents, only those whose flags say they claimed something) each pick-up claim made
           this tick is granted or revoked: an item goes to the claimant with the lowest claim
           priority (``WorldState.claim_priority``: the agent's arena-local index rotated by a
           per-step hash, unique within the arena); losers take the item off their carry slots
           again. Cue claims likewise, per cell. Signals started this tick are published.
           Attached agents add their heading (fixed-point x and y) to their heavy item's
           integer accumulators.
heavy      (heavy items; left out of worlds that cannot have any) an item with n attached
           agents moves when n * capacity >= its weight: along the attached agents' mean
           heading (the direction of the summed unit vectors) at n * force / (weight + n *
           agent weight), kept inside the world; the first time it reaches its goal it is
           marked delivered this step.
agents     attached agents move to their item; agents attached to an item delivered this step
           get its weight as task credit; the claims of the step are cleared; each agent's cell
           is computed and marked visited (exploration).
bin        ``Field.bin_loops``: the cell lists for the next tick and for the genome exchange.
extra      optional loops of another module run in the same launch (see ``extra`` below).

Drops need no resolution: the dropping agent owns the item, which no other agent can see in
this tick (it is in no cell list), so the drop takes effect at once.

:meth:`post_step` is the same without the tick (tests drive leaves through
``Behaviours.probe``). Every shared quantity is settled by integer arithmetic (``atomic_min`` on
claims, ``atomic_add`` on integer accumulators) or written by its unique owner, so the result is
the same for any number of threads and any scheduling order.
"""

import taichi as ti

from gebt.kernels.world_state import CLAIM_NONE, F_CLAIM, F_CUE, F_SIGNAL, HEADING_SCALE, NO_ID


@ti.data_oriented
class Extras:
    """Several ``extra`` objects fused into one step: their ``loops`` run in the order given
    (the genome exchange of an evolving swarm, then a replay's frame buffer, say)."""

    def __init__(self, *parts):
        self.parts = tuple(parts)

    @ti.func
    def loops(self, step):
        for part in ti.static(self.parts):
            part.loops(step)


@ti.data_oriented
class Resolver:
    """The post-tick loops of one world; with an interpreter, also the fused whole step.

    Args:
        state, field, fitness: the world's :class:`WorldState`, :class:`Field`, :class:`Fitness`
        interpreter: a ``gebt.kernels.interpreter.Interpreter`` whose leaves are the world's
            behaviours; needed only by :meth:`step`
        extra: optional ``@ti.data_oriented`` object with a ``@ti.func loops(self, step)``
            made of top-level loops (the genome exchange, say): :meth:`step` runs them after
            the binning, in the same launch, with the fresh cell lists (:class:`Extras` fuses
            several)
    """

    def __init__(self, state, field, fitness, interpreter=None, extra=None):
        self.s = state
        self.f = field
        self.fit = fitness
        self.interp = interpreter
        self.extra = extra
        self.has_extra = extra is not None

    @ti.func
    def grant(self, a):
        """Resolve agent ``a``'s claims of this tick and accumulate its pull on a heavy item."""
        s, f = self.s, self.f
        flags = ti.cast(s.agent_flags[a], ti.i32)
        if flags != 0:
            pri = s.claim_priority(a)
            if flags & F_CLAIM:
                pend = s.agent_pending[a]
                n = s.agent_ncarry[a]
                n0 = n
                for k in range(n0):
                    slot = n0 - 1 - k  # descending: removals never move unvisited slots
                    if (pend >> slot) & 1 == 1:
                        it = s.agent_carry[a, slot]
                        if s.item_claim[it] == pri:
                            s.item_carrier[it] = a  # the unique winner writes the item
                            s.stamp(it, a)
                            self.fit.mark_pick(it, a)
                            self.fit.take_out(it, a)
                            f.item_cell[it] = NO_ID  # carried: off the ground
                            s.arena_items_dirty[s.arena_of(a)] = 1
                        else:
                            for j in range(slot, n - 1):
                                s.agent_carry[a, j] = s.agent_carry[a, j + 1]
                            s.agent_carry[a, n - 1] = NO_ID
                            n -= 1
                            s.agent_carried_fx[a] -= s.item_weight_fx[it]
                s.agent_ncarry[a] = n
                s.agent_pending[a] = 0
            if flags & F_CUE:
                c = s.agent_cue_cell[a]
                if f.cell_cue_claim[c] == pri:
                    f.cell_cue[c] = s.agent_cue_object[a]
                    f.cell_cue_x[c] = s.agent_cue_x[a]
                    f.cell_cue_y[c] = s.agent_cue_y[a]
            if flags & F_SIGNAL:
                s.agent_signal[a] = s.agent_signal_next[a]
                s.any_signal[None] = 1
        if ti.static(s.HEAVY):
            att = s.agent_attached[a]
            if att >= 0:
                ti.atomic_add(s.acc_n[att], 1)
                ti.atomic_add(s.acc_cos[att], ti.cast(ti.round(s.agent_hx[a] * HEADING_SCALE), ti.i32))
                ti.atomic_add(s.acc_sin[att], ti.cast(ti.round(s.agent_hy[a] * HEADING_SCALE), ti.i32))

    @ti.func
    def finish(self, a, step):
        """After the heavy items moved: follow, credit, clear claims, cell and exploration."""
        s, f = self.s, self.f
        if ti.static(s.HEAVY):
            att = s.agent_attached[a]
            if att >= 0:
                s.agent_x[a] = s.item_x[att]
                s.agent_y[a] = s.item_y[att]
                if s.item_delivered_step[att] == step and self.fit.owns_attachment(a):
                    self.fit.add_task(a, s.item_weight[att])
                if ti.static(s.NET):
                    if s.item_left_step[att] == step:  # pushed out of its goal: every pusher pays
                        self.fit.add_task(a, -s.item_weight[att])
        flags = ti.cast(s.agent_flags[a], ti.i32)
        if flags != 0:
            if flags & F_CLAIM:
                # Every claimant has compared by now (grant loop): reset the claims it made.
                for k in range(s.MAXC):
                    if k < s.agent_nclaims[a]:
                        s.item_claim[s.agent_claims[a, k]] = CLAIM_NONE
                s.agent_nclaims[a] = ti.cast(0, s.agent_nclaims.dtype)
            if flags & F_CUE:
                f.cell_cue_claim[s.agent_cue_cell[a]] = CLAIM_NONE
            s.agent_flags[a] = ti.cast(0, ti.i8)
        c = f.cell_of(s.arena_of(a), s.agent_x[a], s.agent_y[a])
        if c != f.agent_cell[a]:  # most steps an agent stays in its cell: no stores then
            f.agent_cell[a] = c
            self.fit.account(a, c)

    @ti.func
    def heavy_loop(self, step):
        s, f = self.s, self.f
        ti.loop_config(serialize=s.SERIAL)
        for j in range(s.n_heavy[None]):
            i = s.heavy_ids[j]
            n = s.acc_n[i]
            s.item_attached[i] = n
            if n > 0:
                if n * s.capacity_fx >= s.item_weight_fx[i]:
                    vx = ti.cast(s.acc_cos[i], ti.f32)
                    vy = ti.cast(s.acc_sin[i], ti.f32)
                    norm = ti.sqrt(vx * vx + vy * vy)
                    if norm > 0.0:
                        was = False
                        if ti.static(s.NET):
                            was = self.fit.in_goal(i, s.item_x[i], s.item_y[i])
                        nf = ti.cast(n, ti.f32)
                        speed = nf * s.force / (s.item_weight[i] + nf * s.weight)
                        x, y = s.moved(s.item_x[i] + speed * vx / norm, s.item_y[i] + speed * vy / norm)
                        x, y, _b = s.keep_inside(x, y)
                        s.item_x[i] = x
                        s.item_y[i] = y
                        c = f.cell_of(s.item_arena_of(i), x, y)
                        if c != f.item_cell[i]:
                            f.item_cell[i] = c
                            s.arena_items_dirty[s.item_arena_of(i)] = 1
                        if ti.static(s.NET):
                            now = self.fit.in_goal(i, x, y)
                            if now and not was:
                                s.item_credited[i] = 1
                                s.item_delivered_step[i] = step
                            elif was and not now:
                                s.item_left_step[i] = step
                        elif self.fit.enters_goal(i, x, y):
                            s.item_delivered_step[i] = step
                s.acc_n[i] = 0
                s.acc_cos[i] = 0
                s.acc_sin[i] = 0

    @ti.func
    def post_loops(self, step):
        s = self.s
        # Separate loops: a claim may be reset only after every claimant has compared.
        ti.loop_config(serialize=s.SERIAL)
        for a in range(s.N):
            self.grant(a)
        if ti.static(s.HEAVY):
            self.heavy_loop(step)
        ti.loop_config(serialize=s.SERIAL)
        for a in range(s.N):
            self.finish(a, step)
        self.fit.progress_loops()
        if ti.static(s.CREDIT_STATE):
            self.fit.credit_state_loops()
        self.f.bin_loops()

    @ti.kernel
    def step(self, code: ti.template(), step: ti.i32):
        """One whole simulation step in one launch: every agent ticks its program (the
        interpreter's ``tick_agent``), then the post-tick loops."""
        self.s.prepare_loop(step)
        # Serial or parallel, the results are the same (docs/WORLD.md): performance only.
        if ti.static(self.s.SERIAL):  # pragma: no mutate
            ti.loop_config(serialize=True)  # pragma: no mutate
        else:
            ti.loop_config(block_dim=256)  # pragma: no mutate
        for a in range(self.s.N):
            self.interp.tick_agent(code, a, step)
        self.post_loops(step)
        if ti.static(self.has_extra):
            self.extra.loops(step)

    @ti.kernel
    def post_step(self, step: ti.i32):
        """Resolve step ``step`` (its leaves having run through ``Behaviours.probe``), then
        account and bin for the next one."""
        self.s.prepare_loop(step)
        self.post_loops(step)

    @ti.kernel
    def settle(self):
        """Cells, binning and accounting without resolving (after the host placed or edited
        the world): carried items are put at their carrier first, claims cleared."""
        s = self.s
        for i in range(s.M):
            s.item_claim[i] = CLAIM_NONE
        for k in range(s.K):
            s.arena_items_dirty[k] = 1
        s.sync_carried_loop()
        self.f.cells_loops()
        self.f.bin_loops()
        self.fit.account_loop()
