"""World invariants, checked by tests and, with ``debug: true``, after every step.

After a step has been resolved:

``agent_outside`` / ``item_outside``  every position lies inside its arena's world.
``carrier``        an item with a carrier is listed exactly once in that agent's carry slots,
                   of the same arena; an item listed in some agent's slots names that agent
                   as its carrier (no item is carried by two agents, none is lost); the slots
                   beyond the agent's count are empty.
``carried_weight`` an agent's carried weight is the sum of its slots' item weights, and
                   below its capacity (strict pick-up rule).
``attachment``     an agent is attached only to a heavy item of its arena that no single
                   agent carries, and carries nothing itself; an item's attached count is the
                   number of agents attached to it.
``position``       attached agents stand at their item (carried items are brought to their
                   carrier before the checks: their stored position is synced lazily).
``pending``        no pick-up claim is left unresolved: no pending slot, no claim an agent still
                   lists, no tick flag left set, and no item with a standing claim.
``weight_total``   each arena's item weight equals what it was when the world was built
                   (conservation: items are never created, destroyed or changed).
"""

import numpy as np
import taichi as ti

from gebt.kernels.world_state import CLAIM_NONE, NO_ID

CHECKS = (
    "agent_outside",
    "item_outside",
    "carrier",
    "carried_weight",
    "attachment",
    "position",
    "pending",
    "weight_total",
)
N_CHECKS = len(CHECKS)
_AGENT_OUTSIDE, _ITEM_OUTSIDE, _CARRIER, _WEIGHT, _ATTACH, _POSITION, _PENDING, _TOTAL = range(len(CHECKS))


@ti.data_oriented
class Invariants:
    def __init__(self, state):
        self.s = state
        # Allocated by the first check: a world that is never checked (a study's) does not
        # carry the per-item scratch counts (8 bytes an item).
        self.errors = self.first = self.refs = self.attach_count = self.arena_sum = None

    def _allocate(self):
        d = self.s.dims
        self.errors = ti.field(ti.i32, len(CHECKS))
        self.first = ti.field(ti.i32, len(CHECKS))  # an offending agent / item / arena index
        self.refs = ti.field(ti.i32, max(d.n_items, 1))
        self.attach_count = ti.field(ti.i32, max(d.n_items, 1))
        self.arena_sum = ti.field(ti.i64, d.n_arenas)

    @ti.func
    def flag(self, check, index):
        ti.atomic_add(self.errors[check], 1)
        ti.atomic_min(self.first[check], index)

    @ti.kernel
    def _check(self):
        s = self.s
        for k in range(N_CHECKS):
            self.errors[k] = 0
            self.first[k] = 0x7FFFFFFF
        for i in range(s.M):
            self.refs[i] = 0
            self.attach_count[i] = 0
        for k in range(s.K):
            self.arena_sum[k] = 0
        for a in range(s.N):
            x = s.agent_x[a]
            y = s.agent_y[a]
            if not (x >= s.x_min and x < s.x_max and y >= s.y_min and y < s.y_max):
                self.flag(_AGENT_OUTSIDE, a)
            if s.agent_pending[a] != 0 or s.agent_nclaims[a] != 0 or s.agent_flags[a] != 0:
                self.flag(_PENDING, a)
            n = s.agent_ncarry[a]
            total = 0
            if n < 0 or n > s.MAXC:
                self.flag(_CARRIER, a)
            else:
                for k in range(s.MAXC):
                    if k >= n and s.agent_carry[a, k] != NO_ID:
                        self.flag(_CARRIER, a)
                    if k < n:
                        it = s.agent_carry[a, k]
                        if it < 0 or it >= s.M:
                            self.flag(_CARRIER, a)
                        else:
                            ti.atomic_add(self.refs[it], 1)
                            total += s.item_weight_fx[it]
                            if s.item_carrier[it] != a or s.item_arena_of(it) != s.arena_of(a):
                                self.flag(_CARRIER, a)
            if total != s.agent_carried_fx[a] or (n > 0 and total >= s.capacity_fx):
                self.flag(_WEIGHT, a)
            att = s.agent_attached[a]
            if att >= 0:
                if att >= s.M:
                    self.flag(_ATTACH, a)
                else:
                    ti.atomic_add(self.attach_count[att], 1)
                    if (
                        not s.is_heavy(att)
                        or s.item_carrier[att] >= 0
                        or s.item_arena_of(att) != s.arena_of(a)
                        or n > 0
                    ):
                        self.flag(_ATTACH, a)
                    if s.item_x[att] != x or s.item_y[att] != y:
                        self.flag(_POSITION, a)
        for i in range(s.M):
            if s.item_claim[i] != CLAIM_NONE:
                self.flag(_PENDING, i)
            x = s.item_x[i]
            y = s.item_y[i]
            if not (x >= s.x_min and x < s.x_max and y >= s.y_min and y < s.y_max):
                self.flag(_ITEM_OUTSIDE, i)
            c = s.item_carrier[i]
            if c >= 0:
                if self.refs[i] != 1:
                    self.flag(_CARRIER, i)
            elif self.refs[i] != 0:
                self.flag(_CARRIER, i)
            attached = 0
            if ti.static(s.HEAVY):
                attached = s.item_attached[i]
            if self.attach_count[i] != attached:
                self.flag(_ATTACH, i)
            ti.atomic_add(self.arena_sum[s.item_arena_of(i)], ti.cast(s.item_weight_fx[i], ti.i64))
        for k in range(s.K):
            if self.arena_sum[k] != s.arena_total_fx[k]:
                self.flag(_TOTAL, k)

    def check(self):
        """Violations as a list of ``(check name, count, first index)``; empty when all hold."""
        if self.errors is None:
            self._allocate()
        self.s.sync_carried()
        self._check()
        errors = self.errors.to_numpy()
        first = self.first.to_numpy()
        return [(CHECKS[k], int(errors[k]), int(first[k])) for k in np.flatnonzero(errors)]

