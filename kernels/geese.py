"""GEESE on the device: genomes by reference, repositories, and the genome exchange kernel.

Per agent (struct of arrays):

``genome[a]``            id of the agent's current genome in the host's genome pool
``fit_prev[a]``          A_prev: the agent's fitness at the end of its previous generation
``generation[a]``        genetic steps the agent has run
``gen_start[a]``         the step its current generation began
``repo_id[a, r]``        repository: genome ids received this generation ...
``repo_fit[a, r]``       ... with the fitness their senders had when they sent them ...
``repo_sender[a, r]``    ... and the senders (a sender enters once per receiver generation), by
                         their index in the arena: int16 where an arena holds at most 32767
                         agents (:meth:`GenomeExchange.senders` gives agent numbers), else
                         int32, or with ``low_senders`` (world.exact_senders false) int16
                         holding the index's low 16 bits
``repo_n[a]``            entries in use

Fitness (docs/MODEL.md §5, paper Eq. 1) is computed where it is needed, from the accounting of
:mod:`gebt.kernels.fitness`: ``A = beta * A_prev + wO * O + wE * E + wP * P``, plus ``wB * B`` with BT
feedback (``B``: the Selectors that returned SUCCESS in the agent's last tick, BeTr-GEESE) and
``wG * G`` with progress along the delivery chain (``fitness.progress_weight``).

Exchange (one launch a step, after the world's step has binned the agents): every agent whose
repository has room receives from the agents sharing its cell (or within ``exchange_range``
cells, same arena), each sender at most once per generation. When more senders are at hand
than free slots, the receiver takes those with the lowest priority hash of (seed, step,
receiver, sender): the result never depends on the order of ids within a cell, which the
binning does not fix. Each agent writes only its own repository, so the kernel has no races.
Agents whose repository reached ``trigger`` are listed for the host's genetic step; the list
is sorted on the host, so its order does not matter either.

The 2019 exchange (``storage_2019``, compat switch exchange_2019; sf/agent.py ``store_genome``
and ``step``): every step an agent that shares its cell appends every agent there, itself
included, to its storage, duplicates kept, without bound. Duplicates of one (sender, genome)
are one *entry* with a count (``st_count``): the entries of an agent are its distinct
(sender, genome) pairs, at most ``storage_slots`` (a new pair beyond that is counted in
``st_total`` but not kept: ``st_dropped``). An entry's fitness is the sender's as last seen;
the host's gather reads what 2019 would see of the genome instead (``Evolution._shared_fitness``).
The 2019 triggers then read the total count. The same storage is BeTr-GEESE's exchange (its
agent.py ``store_genome``), a clean option (``ge.exchange: storage``), with the trigger rules
``RULE_*``: a full repository or storage, once the generation has lasted more than
``lifetime`` steps (``RULE_REPOSITORY``; ge.lifetime, 0 in the paper), the 2019 triggers
(``RULE_2019``), or BeTr-GEESE's (``RULE_BETR``: breed once ``trigger`` genomes are stored;
stalled after more than ``stall_steps`` with fewer than 3 cells visited, its E < 2).
"""

import numpy as np
import taichi as ti

from gebt.kernels import rng

RULE_REPOSITORY, RULE_2019, RULE_BETR = 0, 1, 2

PURPOSE_EXCHANGE = 40
NO_GENOME = -1


@ti.data_oriented
class GenomeExchange:
    """The device half of GEESE: every agent's genome id, A_prev and repository, the exchange
    fused into the step's launch (:meth:`loops`), fitness (Eq. 1) and the list of agents due to
    breed; the host half is :class:`gebt.evolution.geese.Evolution`."""

    def __init__(self, state, field, fitness, repo_size, exchange_range, storage_slots=0, programs=None,
                 local_senders=None, low_senders=False):
        N = max(state.dims.n_agents, 1)
        # Compile-time: the 2019 storage (storage_slots > 0), E counted minus one (details_2019),
        # the fitness kept in the world's stamps.
        self.S2019 = int(storage_slots)
        self.E_MINUS_ONE = "details_2019" in state.dims.compat
        self.STAMPS = state.STAMPS
        self.s, self.f, self.fit = state, field, fitness
        # BT feedback: the program buffer whose ``selectors`` the interpreter keeps (or None).
        self.FEEDBACK = programs is not None
        self.programs = programs
        self.N = state.dims.n_agents
        self.R = int(repo_size)
        self.range = int(exchange_range)
        self.genome = ti.field(ti.i32, N)
        self.fit_prev = ti.field(ti.f32, N)
        self.generation = ti.field(ti.i32, N)
        self.gen_start = ti.field(ti.i32, N)
        self.repo_id = ti.field(ti.i32, (N, self.R))
        self.repo_fit = ti.field(ti.f32, (N, self.R))
        # Senders share the receiver's arena: their arena index fits 16 bits in all but huge arenas.
        self.A = state.dims.agents_per_arena
        fits = self.A <= np.iinfo(np.int16).max
        self.SENDER_LOCAL = fits if local_senders is None else bool(local_senders) and fits
        # Arenas too large for that (world.exact_senders false): the low 16 bits of the index,
        # 2 bytes a slot less. Two senders whose indices differ by a multiple of 65,536 then
        # look alike, and the second to meet a receiver in one generation is taken as known.
        self.SENDER_LOW = bool(low_senders) and not fits
        self.repo_sender = ti.field(ti.i16 if self.SENDER_LOCAL or self.SENDER_LOW else ti.i32, (N, self.R))
        # Counts of at most R entries in 8 bits where R allows: same values.
        count = ti.i8 if self.R <= 127 else ti.i32
        self.repo_n = ti.field(count, N)
        # What the agent saw at its last exchange: a hash of the set of agents around it and
        # its repository count. Both unchanged: nobody new to receive from (a skip).
        self.seen_hash = ti.field(ti.u64, N)
        self.seen_n = ti.field(count, N)
        self.flagged = ti.field(ti.i32, N)
        self.flag_kind = ti.field(ti.i8, N)  # 1: repository full, 2: stalled (geese2019)
        S, NS = (self.S2019, N) if self.S2019 else (1, 1)
        self.st_sender = ti.field(ti.i32, (NS, S))
        self.st_genome = ti.field(ti.i32, (NS, S))
        self.st_fit = ti.field(ti.f32, (NS, S))
        self.st_count = ti.field(ti.i32, (NS, S))
        self.st_first = ti.field(ti.i32, (NS, S))  # step the entry was first stored (its order)
        self.st_n = ti.field(ti.i32, NS)  # entries in use
        self.st_total = ti.field(ti.i32, NS)  # genomes stored, duplicates counted
        self.st_dropped = ti.field(ti.i64, ())
        self.n_flagged = ti.field(ti.i32, ())
        self.exchanges = ti.field(ti.i64, ())
        self.n_live = ti.field(ti.i32, ())
        # Fitness weights and the exchange's parameters, set per run (no recompiles).
        self.beta = ti.field(ti.f32, ())
        self.w = ti.field(ti.f32, 5)  # O, E, P, B, G
        self.trigger = ti.field(ti.i32, ())
        self.seed = ti.field(ti.u32, ())
        self.rule = ti.field(ti.i32, ())  # RULE_*
        self.stall_steps = ti.field(ti.i32, ())
        self.min_generation = ti.field(ti.i32, ())
        self.lifetime = ti.field(ti.i32, ())

    def configure(self, beta, w_task, w_explore, w_prospective, trigger, seed, *, rule, stall_steps,
                  min_generation_steps, lifetime, w_feedback, w_progress):
        """Eq. 1's beta and weights, the trigger and its rule, and the exchange's seed. Every
        argument is required: the caller (:class:`gebt.evolution.geese.Evolution`) takes them all
        from the config, which alone holds the defaults."""
        self.beta[None] = beta
        self.w.from_numpy(np.array([w_task, w_explore, w_prospective, w_feedback, w_progress], np.float32))
        if not 1 <= trigger <= self.R:
            raise ValueError(f"trigger {trigger} must be within 1..{self.R} (the repository size)")
        self.trigger[None] = trigger
        self.seed[None] = np.uint32(seed & 0xFFFFFFFF)
        if rule not in (RULE_REPOSITORY, RULE_2019, RULE_BETR):
            raise ValueError(f"unknown trigger rule {rule!r}")
        self.rule[None] = int(rule)
        self.stall_steps[None] = int(stall_steps)
        self.min_generation[None] = int(min_generation_steps)
        if lifetime < 0 or (lifetime > 0 and rule != RULE_REPOSITORY):
            raise ValueError(f"lifetime {lifetime}: a minimum lifetime >= 0, for the repository rule only")
        self.lifetime[None] = int(lifetime)

    def start(self, genomes, step):
        """Every agent begins its first generation with ``genomes[a]``."""
        self.genome.from_numpy(np.ascontiguousarray(genomes, np.int32))
        self.fit_prev.fill(0.0)
        self.generation.fill(0)
        self.gen_start.fill(step)
        self.repo_n.fill(0)
        self.st_n.fill(0)
        self.st_total.fill(0)
        self.st_dropped[None] = 0
        self.seen_n.fill(-1)
        self.exchanges[None] = 0

    # -- fitness ---------------------------------------------------------------------------------

    @ti.func
    def fitness_of(self, a):
        e = self.fit.explore_of(a)
        if ti.static(self.E_MINUS_ONE):
            e = ti.max(e - 1.0, 0.0)  # 2019: distinct cells visited minus one (sf/agent.py exploration_fitness)
        out = (self.beta[None] * self.fit_prev[a] + self.w[0] * self.fit.task[a]
               + self.w[1] * e + self.w[2] * self.fit.prospective_of(a))
        if ti.static(self.FEEDBACK):
            out += self.w[3] * ti.cast(self.programs.selectors[a], ti.f32)
        if ti.static(self.fit.PROGRESS):
            out += self.w[4] * self.fit.progress_of(a)
        return out

    @ti.func
    def idle(self, a):
        return self.fit.task[a] <= 0.0 and self.fit.explore[a] <= 1 and self.fit.prospective_of(a) <= 0.0

    @ti.kernel
    def fitness_all(self, out: ti.types.ndarray(dtype=ti.f32, ndim=1)):
        for a in range(self.N):
            out[a] = self.fitness_of(a)

    # -- exchange --------------------------------------------------------------------------------

    def sender_code(self, agents):
        """What ``repo_sender`` holds for these agent numbers (host side)."""
        agents = np.asarray(agents)
        if self.SENDER_LOW:
            return (agents % self.A).astype(np.uint16).view(np.int16)
        return (agents % self.A).astype(np.int16) if self.SENDER_LOCAL else agents.astype(np.int32)

    def senders(self):
        """``repo_sender`` as agent numbers, [N, R] (entries past ``repo_n`` are stale); with
        low senders, the low 16 bits of their arena index (all that is kept)."""
        got = self.repo_sender.to_numpy()
        if self.SENDER_LOW:
            return got.view(np.uint16).astype(np.int64)
        got = got.astype(np.int64)
        if self.SENDER_LOCAL:
            got += (np.arange(self.N, dtype=np.int64) // self.A * self.A)[:, None]
        return got

    @ti.func
    def _sender_key(self, b):
        """What ``repo_sender`` holds for sender ``b``, in its dtype: the arena index (its low 16
        bits with low senders: the cast to int16 drops the rest) or the agent number."""
        key = b
        if ti.static(self.SENDER_LOCAL or self.SENDER_LOW):
            key = self.s.local_agent(b)
        return ti.cast(key, self.repo_sender.dtype)

    @ti.func
    def _known(self, a, b, n):
        key = self._sender_key(b)
        known = 0
        for r in range(n):
            if self.repo_sender[a, r] == key:
                known = 1
        return known

    @ti.func
    def _priority(self, a, b, step):
        # Keyed by (seed, receiver, step, sender). Two senders never tie: for one (seed,
        # receiver, step) the hash is a bijection of the sender (each mix32 round, and each XOR
        # of a key word, is invertible), so the scan below needs no tie-break.
        return rng.hash5(self.seed[None], ti.u32(a), ti.u32(step), ti.u32(b), ti.u32(PURPOSE_EXCHANGE))

    @ti.kernel
    def exchange(self, step: ti.i32) -> ti.i32:
        """Fill repositories from the agents around each agent; list the agents due for a
        genetic step. Returns how many are listed (``flagged[:n]``)."""
        self.loops(step)
        return self.n_flagged[None]

    @ti.func
    def loops(self, step):
        """The exchange as top-level loops, for fusing into the world's step kernel
        (``World.set_extra``); ``step`` is the step just simulated."""
        self.n_flagged[None] = 0
        if ti.static(self.S2019):
            self.loops_2019(step)
        else:
            self.loops_repository(step)
        if ti.static(self.STAMPS):
            for a in range(self.N):
                self.s.agent_fit[a] = self.fitness_of(self.s.agent_writer[a])

    @ti.func
    def loops_repository(self, step):
        for a in range(self.N):
            n = ti.cast(self.repo_n[a], ti.i32)
            trig = self.trigger[None]
            added = 0
            if n < trig:
                added = self._receive(a, n, trig, step)
                self.repo_n[a] = ti.cast(n + added, self.repo_n.dtype)
                if added > 0:  # spares the shared counter an atomic add of 0
                    ti.atomic_add(self.exchanges[None], ti.cast(added, ti.i64))
            kind = 0
            rule = self.rule[None]
            age = step + 1 - self.gen_start[a]
            if rule == RULE_REPOSITORY:
                # age >= 1 here, so a lifetime of 0 (the paper) breeds as soon as it is full.
                if n + added >= trig and age > self.lifetime[None]:
                    kind = 1
            elif rule == RULE_2019:
                # "Fitness <= 0" of the 2019 code: the agent gained nothing this generation.
                # E counts the cell it started in, so an idle agent has E = 1, not 0. Its
                # `timestamp > 100` is age > stall_steps: timestamp is 1 in a generation's first step.
                if age > self.stall_steps[None] and self.idle(a):
                    kind = 2
                elif n + added >= trig and age > self.min_generation[None] and self.fit.task[a] <= 0.0:
                    kind = 1
            else:
                kind = self._betr_kind(a, n + added >= trig, age)
            if kind != 0:
                k = ti.atomic_add(self.n_flagged[None], 1)
                self.flagged[k] = a
                self.flag_kind[k] = ti.cast(kind, ti.i8)

    @ti.func
    def _betr_kind(self, a, full, age):
        """BeTr-GEESE's triggers (agent.py ``overall_fitness``): breed when enough genomes are
        stored; otherwise stalled after more than ``stall_steps`` steps with E < 2 (E is the
        cells visited minus one there: fewer than 3 cells here, the starting one counted)."""
        kind = 0
        if full:
            kind = 1
        elif age > self.stall_steps[None] and self.fit.explore[a] < 3:
            kind = 2
        return kind

    @ti.func
    def loops_2019(self, step):
        """The 2019 exchange and triggers (sf/agent.py step): store every cellmate, breed when
        stalled (nothing gained after ``stall_steps``) or when the storage holds ``trigger``
        genomes, more than ``min_generation_steps`` have passed and nothing was delivered."""
        for a in range(self.N):
            c = self.f.agent_cell[a]
            cnt = self.f.cell_agent_count[c]
            if cnt > 1:
                lo, hi = self.f.agent_span(c)
                for k in range(lo, hi):
                    self._store_2019(a, self.f.cell_agents[k], step)
                ti.atomic_add(self.exchanges[None], ti.cast(cnt, ti.i64))
            age = step + 1 - self.gen_start[a]
            kind = 0
            rule = self.rule[None]
            full = self.st_total[a] >= self.trigger[None]
            if rule == RULE_2019:
                if age > self.stall_steps[None] and self.idle(a):
                    kind = 2
                elif full and age > self.min_generation[None] and self.fit.task[a] <= 0.0:
                    kind = 1
            elif rule == RULE_BETR:
                kind = self._betr_kind(a, full, age)
            elif full and age > self.lifetime[None]:
                kind = 1
            if kind != 0:
                j = ti.atomic_add(self.n_flagged[None], 1)
                self.flagged[j] = a
                self.flag_kind[j] = ti.cast(kind, ti.i8)

    @ti.func
    def _store_2019(self, a, b, step):
        g = self.genome[b]
        n = self.st_n[a]
        slot = n  # not stored yet, unless an entry matches
        for j in range(n):
            if self.st_sender[a, j] == b and self.st_genome[a, j] == g:
                slot = j
        if slot < self.S2019:
            if slot == n:  # a new (sender, genome) entry
                self.st_n[a] = n + 1
                self.st_sender[a, slot] = b
                self.st_genome[a, slot] = g
                self.st_count[a, slot] = 0
                self.st_first[a, slot] = step
            self.st_count[a, slot] += 1
            self.st_fit[a, slot] = self.fitness_of(b)
        else:
            ti.atomic_add(self.st_dropped[None], ti.i64(1))
        self.st_total[a] += 1

    @ti.kernel
    def gather_2019(self, ids: ti.types.ndarray(dtype=ti.i32, ndim=1), n: ti.i32,
                    out_id: ti.types.ndarray(dtype=ti.i32, ndim=2), out_fit: ti.types.ndarray(dtype=ti.f32, ndim=2),
                    out_count: ti.types.ndarray(dtype=ti.i32, ndim=2), out_first: ti.types.ndarray(dtype=ti.i32, ndim=2),
                    out_sender: ti.types.ndarray(dtype=ti.i32, ndim=2), out_n: ti.types.ndarray(dtype=ti.i32, ndim=1)):
        """The storage of agents ``ids[:n]``: genome, fitness (the sender's live fitness while
        it still runs that genome: 2019 stores references to the live individuals), count,
        first step and sender of every entry; entries in use."""
        for k in range(n):
            a = ids[k]
            m = self.st_n[a]
            out_n[k] = m
            for j in range(self.S2019):
                if j < m:
                    b = self.st_sender[a, j]
                    g = self.st_genome[a, j]
                    out_id[k, j] = g
                    out_fit[k, j] = self.fitness_of(b) if self.genome[b] == g else self.st_fit[a, j]
                    out_count[k, j] = self.st_count[a, j]
                    out_first[k, j] = self.st_first[a, j]
                    out_sender[k, j] = b
                else:
                    out_id[k, j] = NO_GENOME
                    # Padding, masked by out_n; written so that the arrays hold no stale values.
                    out_fit[k, j] = 0.0  # pragma: no mutate
                    out_count[k, j] = 0  # pragma: no mutate
                    out_first[k, j] = 0  # pragma: no mutate
                    out_sender[k, j] = -1  # pragma: no mutate

    @ti.func
    def _around(self, a, c):
        """Order-independent hash of the set of agents around ``a`` (XOR of mixed ids)."""
        # XOR of mixed ids: equal sets give equal hashes whatever the start value and the mixing
        # steps' constants and shifts; those only keep a collision (which would skip one scan of
        # a changed neighbourhood) unlikely, about 2^-64.
        h = ti.u64(0)  # pragma: no mutate
        for dy in range(-self.range, self.range + 1):
            for dx in range(-self.range, self.range + 1):
                nc = self.f.neighbour_cell_rt(c, dx, dy)
                if nc >= 0:
                    lo, hi = self.f.agent_span(nc)
                    for k in range(lo, hi):
                        b = self.f.cell_agents[k]
                        if b != a:
                            x = ti.cast(b + 1, ti.u64) * ti.u64(0x9E3779B97F4A7C15)
                            x ^= x >> ti.u64(31)  # pragma: no mutate
                            x *= ti.u64(0xBF58476D1CE4E5B9)  # pragma: no mutate
                            h ^= x ^ (x >> ti.u64(29))  # pragma: no mutate
        return h

    @ti.func
    def _receive(self, a, n, trig, step):
        """Take up to ``trig - n`` genomes from the agents around ``a`` it has not stored yet,
        lowest priority hash first (distinct senders never tie: :meth:`_priority`): one scan
        that keeps the lowest keys met in a small sorted buffer (an insertion sort of at most
        ``R`` entries)."""
        c = self.f.agent_cell[a]
        added = 0
        passes = ti.min(trig, self.R) - n
        # Two shortcuts that skip a scan which would find nothing new: alone in its cell (the
        # common case), and the same neighbours as last time, all already considered. (Any other
        # value of `passes` there only scans again and finds nothing.)
        if self.range == 0 and self.f.cell_agent_count[c] <= 1:
            passes = 0  # pragma: no mutate
        if passes > 0:
            around = self._around(a, c)
            if around == self.seen_hash[a] and n == self.seen_n[a]:
                passes = 0  # pragma: no mutate
            self.seen_hash[a] = around
        if passes > 0:
            # Start values never read: entries below m are written before they are read.
            key_h = ti.Vector([ti.u32(0)] * self.R)  # pragma: no mutate
            key_b = ti.Vector([-1] * self.R)  # pragma: no mutate
            m = 0
            for dy in range(-self.range, self.range + 1):
                for dx in range(-self.range, self.range + 1):
                    nc = self.f.neighbour_cell_rt(c, dx, dy)
                    if nc >= 0:
                        lo, hi = self.f.agent_span(nc)
                        for k in range(lo, hi):
                            b = self.f.cell_agents[k]
                            if b != a and self._known(a, b, n) == 0:
                                h = self._priority(a, b, step)
                                # No agent is met twice: it is in one cell, and distinct
                                # offsets name distinct cells (no wrap-around).
                                keep = m < passes
                                if not keep:  # full: only a key below the largest kept
                                    keep = h < key_h[m - 1]
                                if keep:
                                    if m < passes:
                                        m += 1
                                    j = m - 1  # a new slot, or the largest key's, which drops out
                                    while j > 0 and key_h[j - 1] > h:
                                        key_h[j] = key_h[j - 1]
                                        key_b[j] = key_b[j - 1]
                                        j -= 1
                                    key_h[j] = h
                                    key_b[j] = b
            for j in range(m):
                b = key_b[j]
                slot = n + j
                self.repo_id[a, slot] = self.genome[b]
                self.repo_fit[a, slot] = self.fitness_of(b)
                self.repo_sender[a, slot] = self._sender_key(b)
            added = m
        self.seen_n[a] = ti.cast(n + added, self.seen_n.dtype)
        return added

    @ti.kernel
    def flagged_list(self, ids: ti.types.ndarray(dtype=ti.i32, ndim=1), kinds: ti.types.ndarray(dtype=ti.i32, ndim=1),
                     n: ti.i32):
        """The first ``n`` listed agents and why (1: repository full, 2: stalled)."""
        for k in range(n):
            ids[k] = self.flagged[k]
            kinds[k] = self.flag_kind[k]

    # -- what the host's genetic step reads and writes -------------------------------------------

    @ti.kernel
    def gather(self, ids: ti.types.ndarray(dtype=ti.i32, ndim=1), n: ti.i32,
               out_id: ti.types.ndarray(dtype=ti.i32, ndim=2), out_fit: ti.types.ndarray(dtype=ti.f32, ndim=2),
               out_n: ti.types.ndarray(dtype=ti.i32, ndim=1)):
        """For agents ``ids[:n]``: repository ids and fitness in columns 0..R-1, the agent's own
        genome and current fitness in column R, entries in use (without the own genome)."""
        for k in range(n):
            a = ids[k]
            m = ti.cast(self.repo_n[a], ti.i32)
            out_n[k] = m
            for r in range(self.R):
                out_id[k, r] = self.repo_id[a, r] if r < m else NO_GENOME
                out_fit[k, r] = self.repo_fit[a, r] if r < m else 0.0  # padding masked by out_n; pragma: no mutate
            out_id[k, self.R] = self.genome[a]
            out_fit[k, self.R] = self.fitness_of(a)

    @ti.kernel
    def adopt(self, ids: ti.types.ndarray(dtype=ti.i32, ndim=1), genomes: ti.types.ndarray(dtype=ti.i32, ndim=1),
              n: ti.i32, step: ti.i32):
        """Agents ``ids[:n]`` start a new generation with the given genomes: A_prev := A,
        repository cleared. (The caller resets the O/E/P accounting of the same agents.)"""
        for k in range(n):
            a = ids[k]
            self.fit_prev[a] = self.fitness_of(a)
            self.genome[a] = genomes[k]
            self.repo_n[a] = ti.cast(0, self.repo_n.dtype)
            if ti.static(self.S2019):
                self.st_n[a] = 0
                self.st_total[a] = 0
            self.generation[a] += 1
            self.gen_start[a] = step

    @ti.kernel
    def live_ids(self, out: ti.types.ndarray(dtype=ti.i32, ndim=1)) -> ti.i32:
        """Every genome id referenced (current genomes, then repository entries); returns how
        many were written (duplicates included)."""
        self.n_live[None] = 0
        for a in range(self.N):
            m = ti.cast(self.repo_n[a], ti.i32)
            if ti.static(self.S2019):
                m = self.st_n[a]
            k = ti.atomic_add(self.n_live[None], 1 + m)
            out[k] = self.genome[a]
            for r in range(m):
                if ti.static(self.S2019):
                    out[k + 1 + r] = self.st_genome[a, r]
                else:
                    out[k + 1 + r] = self.repo_id[a, r]
        if ti.static(self.STAMPS):
            for i in range(self.s.M):
                g = self.s.item_stamp_genome[i]
                if g >= 0:
                    k = ti.atomic_add(self.n_live[None], 1)
                    out[k] = g
        return self.n_live[None]
