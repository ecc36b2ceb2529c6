"""The behaviour-tree interpreter: every agent ticks its own bytecode program, one launch for all.

Device state (:class:`ProgramBuffer`), struct of arrays, one entry per agent except ``code``:

    code[w]          int32   all agents' programs back to back (format: gebt.kernels.bytecode)
    offset[a]        int32   index in ``code`` of agent a's first word
    length[a]        int16   agent a's node count; 0 = no program (the agent is not ticked)
    running_leaf[a]  int16   the leaf at which a's previous tick ended RUNNING, else NO_LEAF
    visited[a]       int32   nodes visited (control nodes entered + leaves ticked), cumulative
                             (a stub that no tick writes in a buffer built with keep_visits=False)
    status[a]        int8    root status of a's last tick (INVALID before the first one)
    selectors[a]     int32   BT feedback B of a's last tick, kept by an Interpreter built with
                             ``count_selectors``: the Selectors that returned SUCCESS; with
                             ``count_roles`` also + 1 per postcondition leaf whose own status
                             was SUCCESS and - 2 per constraint leaf whose own status was
                             FAILURE (BeTr-GEESE's intended terms)
    child_leaf[a, i], child_status[a, i]
                     int32   a root Parallel's child i: its running leaf and last status
                             (``parallel_slots`` children per agent; a 1 x 1 stub without)

A tick is the flat loop the format allows: a control node is *entered* (go to its first child,
or for a Sequence holding the running leaf, to the child that holds it: Sequence memory), a
leaf is ticked through ``leaves.leaf`` and execution follows the leaf's link for the status
it returned; RUNNING ends the tick at once (every ancestor of a RUNNING child returns
RUNNING) and remembers the leaf. Selectors always restart at their first child, so an agent
needs no other memory than that one leaf index, and this reproduces py_trees 2.x
(``Sequence(memory=True)``, ``Selector(memory=False)``, ``Inverter``) exactly: a Selector that
diverges before the old running branch ends the tick elsewhere, which is where py_trees
invalidates that branch.

Two modes of one loop: a tick with no RUNNING behind it (always, with the GEESE behaviours)
hops from leaf to leaf, since links name leaves and each leaf's ``chain`` counts the control
nodes entered on the way (gebt.kernels.bytecode); a tick after a RUNNING one walks control nodes
one by one from each link's real target, to apply Sequence memory. The leaf function is
inlined once.

The ``leaves`` object is any ``@ti.data_oriented`` object with a method::

    @ti.func
    def leaf(self, agent, behaviour, obj, ordinal, step) -> ti.i32   # SUCCESS/FAILURE/RUNNING

``behaviour`` is a BEHAVIOURS index (conditions are ``behaviour < len(CONDITIONS)``), ``obj``
an OBJECTS index, ``ordinal`` the leaf's preorder number in the agent's tree. The interpreter
applies inversion itself (through the links). Within one agent's tick the leaves run in tick
order on one thread, so a leaf may change the agent's own state directly.

``code`` is passed to the kernels as a template argument rather than read through ``self``:
when the program store grows the buffer, the new field gets its own compiled kernel instead
of a stale pointer. Replacing programs never recompiles anything.
"""

import numpy as np
import taichi as ti
from taichi.lang.util import to_numpy_type

from gebt.kernels import bytecode as bc

_KIND_MASK = bc.KIND_MASK
_LINK_MASK = bc.LINK_MASK
_END = bc.TARGET_FAILURE  # pc values >= this end the tick (TARGET_FAILURE, TARGET_SUCCESS)
_BLOCK_DIM = 256  # agents per scheduling unit of the CPU parallel loop
# Below this many agents a standalone CPU tick (Interpreter.tick, one launch per tick; the
# world's step has its own threshold, world_state.SERIAL_STEP_BELOW) runs serially (see
# Interpreter._tick_serial). Measured on
# the project's 2-core machine (random 30-node trees, cheap leaves): serial 1.7e7 / 3.3e7
# agent-ticks/s at 1e3 / 1e4 agents against 0.7e7 / 2.8e7 in parallel, about even at 3e4,
# parallel 2x ahead at 1e5. Pass serial_below to the Interpreter to override.
SERIAL_TICK_BELOW = 16384


def _on_cpu():
    try:
        return ti.lang.impl.current_cfg().arch in (ti.x64, ti.arm64)
    except Exception:  # noqa: BLE001 - an unknown Taichi layout: assume a parallel device
        return False


@ti.data_oriented
class ProgramBuffer:
    """All agents' programs in one flat ``int32`` field, plus the per-agent tick state.

    Args:
        capacity_words: size of ``code`` in words (2 per node)
        n_agents: number of agent slots; an agent with ``length == 0`` has no program
        parallel_slots: the most children a program's root Parallel may have (0: programs
            hold no Parallel; the per-child state is then a stub of one entry)
        keep_visits: keep ``visited`` (False: a stub of one entry that the ticks leave alone;
            a world that never reads it saves 4 bytes an agent)
        keep_selectors: keep ``selectors`` (False: a stub; no Interpreter with
            ``count_selectors`` may then tick this buffer)
    """

    def __init__(self, capacity_words, n_agents, parallel_slots=0, keep_visits=True, keep_selectors=True):
        self.n_agents = int(n_agents)
        self.parallel_slots = int(parallel_slots)
        self.keep_visits = bool(keep_visits)
        self.keep_selectors = bool(keep_selectors)
        self.capacity_words = 0
        self.code = None
        self._code_tree = None
        self._retired = []
        self._allocate_code(max(1, int(capacity_words)))
        self.offset = ti.field(ti.i32, shape=self.n_agents)
        # Node counts and indices stay below bytecode.MAX_NODES (int16), statuses are 0..3.
        self.length = ti.field(ti.i16, shape=self.n_agents)
        self.running_leaf = ti.field(ti.i16, shape=self.n_agents)
        self.visited = ti.field(ti.i32, shape=self.n_agents if self.keep_visits else 1)
        self.status = ti.field(ti.i8, shape=self.n_agents)
        self.selectors = ti.field(ti.i32, shape=self.n_agents if self.keep_selectors else 1)
        self.running_leaf.fill(bc.NO_LEAF)
        self.status.fill(bc.INVALID)
        shape = (self.n_agents, self.parallel_slots) if self.parallel_slots else (1, 1)
        self.child_leaf = ti.field(ti.i32, shape=shape)
        self.child_status = ti.field(ti.i32, shape=shape)
        self.child_leaf.fill(bc.NO_LEAF)

    def nbytes(self):
        """Device bytes held: the code buffer and the per-agent state. (The retired fields
        hold none, and must never be touched: their SNode tree is destroyed.)"""
        per_agent = (self.offset, self.length, self.running_leaf, self.visited, self.status, self.selectors)
        children = 2 * 4 * (self.n_agents * self.parallel_slots if self.parallel_slots else 1)
        return (4 * self.capacity_words + children
                + sum(f.shape[0] * np.dtype(to_numpy_type(f.dtype)).itemsize for f in per_agent))

    def _allocate_code(self, capacity_words):
        # Its own SNode tree, so that growing can free the old one.
        builder = ti.FieldsBuilder()
        code = ti.field(ti.i32)
        builder.dense(ti.i, capacity_words).place(code)
        self._code_tree, self.code, self.capacity_words = builder.finalize(), code, capacity_words

    def grow(self, capacity_words, keep_words=None):
        """Reallocate ``code`` with room for ``capacity_words`` words, keeping its first
        ``keep_words`` words (all of them by default). Compiles the tick and upload kernels
        once more for the new field; meant to be rare (the store grows geometrically)."""
        if capacity_words <= self.capacity_words:
            return
        keep = self.capacity_words if keep_words is None else int(keep_words)
        old_tree, old_code = self._code_tree, self.code
        self._allocate_code(int(capacity_words))
        if keep:
            self._copy(old_code, self.code, keep)
        old_tree.destroy()
        # Kernels are cached by the address of a template field's expression: keeping the old
        # (now memory-less) field object alive stops a new field from reusing that address
        # and being handed a kernel compiled for the old one.
        self._retired.append(old_code)

    @ti.kernel
    def _copy(self, src: ti.template(), dst: ti.template(), n: ti.i32):
        for i in range(n):
            dst[i] = src[i]

    def upload(self, agents, dst, src_off, lengths, words, reset=True):
        """Install programs: agent ``agents[j]`` gets the ``2 * lengths[j]`` words of ``words``
        from ``src_off[j]``, written to ``code[dst[j]:]``. One kernel launch for all ``k``
        agents, work in proportion to the words written. With ``reset`` (the default) the
        agents' tick state (running leaf, status) starts afresh; a program that only moved
        (compaction) keeps it. All arguments are contiguous numpy ``int32`` arrays."""
        k = len(agents)
        if k:
            self._upload(self.code, agents, dst, src_off, lengths, words, k, int(bool(reset)))

    @ti.kernel
    def _upload(
        self,
        code: ti.template(),
        agents: ti.types.ndarray(dtype=ti.i32, ndim=1),
        dst: ti.types.ndarray(dtype=ti.i32, ndim=1),
        src_off: ti.types.ndarray(dtype=ti.i32, ndim=1),
        lengths: ti.types.ndarray(dtype=ti.i32, ndim=1),
        words: ti.types.ndarray(dtype=ti.i32, ndim=1),
        k: ti.i32,
        reset: ti.i32,
    ):
        for j in range(k):
            a, d, s, n = agents[j], dst[j], src_off[j], lengths[j]
            for w in range(bc.WORDS_PER_NODE * n):
                code[d + w] = words[s + w]
            self.offset[a] = d
            self.length[a] = ti.cast(n, ti.i16)
            if reset:
                self.running_leaf[a] = ti.cast(bc.NO_LEAF, ti.i16)
                self.status[a] = ti.cast(bc.INVALID, ti.i8)

    def download(self, src, dst, lengths, out):
        """The reverse copy: ``out[dst[j]:]`` gets the ``2 * lengths[j]`` words at
        ``code[src[j]:]``. One launch; ``out`` is a numpy ``int32`` array, filled in place."""
        k = len(src)
        if k:
            self._download(self.code, src, dst, lengths, out, k)

    @ti.kernel
    def _download(
        self,
        code: ti.template(),
        src: ti.types.ndarray(dtype=ti.i32, ndim=1),
        dst: ti.types.ndarray(dtype=ti.i32, ndim=1),
        lengths: ti.types.ndarray(dtype=ti.i32, ndim=1),
        out: ti.types.ndarray(dtype=ti.i32, ndim=1),
        k: ti.i32,
    ):
        for j in range(k):
            s, d, n = src[j], dst[j], lengths[j]
            for w in range(bc.WORDS_PER_NODE * n):
                out[d + w] = code[s + w]

    def reset_state(self):
        """Forget every agent's running leaf and last status (programs stay)."""
        self.running_leaf.fill(bc.NO_LEAF)
        self.status.fill(bc.INVALID)

    def reset_visited(self):
        self.visited.fill(0)


@ti.data_oriented
class Interpreter:
    """Ticks every agent's own program, one kernel launch per tick.

    Args:
        programs: the :class:`ProgramBuffer`
        leaves: a ``@ti.data_oriented`` object with ``@ti.func leaf(agent, behaviour, obj,
            ordinal, step) -> ti.i32`` (see the module docstring)
        serial_below: tick fewer agents than this in a serial kernel (default
            :data:`SERIAL_TICK_BELOW` on the CPU, 0 elsewhere); both kernels compile on first use
        count_selectors: keep ``programs.selectors``, the number of Selectors that returned
            SUCCESS in each agent's last tick (BeTr-GEESE's BT feedback; compiled in only then)
        count_roles: with ``count_selectors``, add the leaves' role terms to it (a
            postcondition that succeeded +1, a constraint that failed -2: the feedback
            BeTr-GEESE intended, which its released code never counted)
    """

    def __init__(self, programs, leaves, serial_below=None, count_selectors=False, count_roles=False):
        self.programs = programs
        self.leaves = leaves
        self.count_selectors = bool(count_selectors)
        self.count_roles = bool(count_roles) and self.count_selectors
        if self.count_selectors and not programs.keep_selectors:
            raise ValueError("count_selectors needs a ProgramBuffer built with keep_selectors=True")
        if serial_below is None:
            serial_below = SERIAL_TICK_BELOW if _on_cpu() else 0
        self.serial_below = int(serial_below)

    def tick(self, step, n_active=None):
        """Tick agents ``0 .. n_active-1`` (all of the buffer's agents by default) once.

        ``step`` is passed to every leaf call. Agents with no program (length 0) are skipped,
        so a buffer may be larger than the live swarm.
        """
        n = self.programs.n_agents if n_active is None else int(n_active)
        if not 0 <= n <= self.programs.n_agents:
            raise ValueError(f"n_active={n} outside 0..{self.programs.n_agents}")
        if n < self.serial_below:
            self._tick_serial(self.programs.code, int(step), n)
        else:
            self._tick(self.programs.code, int(step), n)

    @ti.kernel
    def _tick(self, code: ti.template(), step: ti.i32, n_active: ti.i32):
        ti.loop_config(block_dim=_BLOCK_DIM)
        for a in range(n_active):
            self.tick_agent(code, a, step)

    @ti.kernel
    def _tick_serial(self, code: ti.template(), step: ti.i32, n_active: ti.i32):
        # On the CPU a parallel loop costs ~100 us of thread-pool hand-off per launch, a serial
        # kernel ~20 us: small swarms tick faster on one thread. Results are identical.
        ti.loop_config(serialize=True)
        for a in range(n_active):
            self.tick_agent(code, a, step)

    @ti.func
    def _leaf(self, a, w0, step):
        return self.leaves.leaf(
            a,
            (w0 >> bc.BEHAVIOUR_SHIFT) & bc.BEHAVIOUR_MASK,
            (w0 >> bc.OBJECT_SHIFT) & bc.OBJECT_MASK,
            (w0 >> bc.ORDINAL_SHIFT) & bc.ORDINAL_MASK,
            step,
        )

    @ti.func
    def tick_agent(self, code: ti.template(), a, step):
        """Tick agent ``a`` once (a ``ti.func``, so a world kernel may fuse it into its own
        parallel loop: call it as ``interp.tick_agent(interp.programs.code, a, step)``)."""
        p = self.programs
        n = ti.cast(p.length[a], ti.i32)
        if n > 0:
            base = p.offset[a]
            w_root = code[base]
            # A root Parallel (gebt.kernels.bytecode): its children are ticked as trees of
            # their own, each with its own running leaf and status; any other program is
            # one such tree, from node 0. One loop for both, so the leaf is inlined once.
            # A buffer without parallel_slots holds no Parallel (the store checks): its
            # kernels leave the per-child bookkeeping out (compile time).
            PAR = ti.static(p.parallel_slots > 0)
            par = False
            n_trees = 1
            root = 0
            visits = 0
            if ti.static(PAR):
                par = (w_root & (_KIND_MASK | bc.PARALLEL_FLAG)) == (bc.KIND_SEQUENCE | bc.PARALLEL_FLAG)
                if par:
                    n_trees = (w_root >> bc.ORDINAL_SHIFT) & bc.ORDINAL_MASK
                    root = 1
                    visits = 1
            was_running = False
            if ti.static(PAR):  # the one read of last tick's status, for the Parallel only
                was_running = p.status[a] == bc.RUNNING
            sels = 0
            any_failed = 0
            all_succeeded = 1
            result = bc.FAILURE
            for i in range(n_trees):
                zone_end = n
                resume = ti.cast(p.running_leaf[a], ti.i32)
                skip = False
                if ti.static(PAR):
                    if par:
                        zone_end = root + 1
                        if (code[base + 2 * root] & _KIND_MASK) < bc.KIND_CONDITION:
                            zone_end = code[base + 2 * root + 1] & _LINK_MASK
                        resume = bc.NO_LEAF
                        if was_running:  # synchronised: a child that succeeded is done
                            resume = p.child_leaf[a, i]
                            skip = p.child_status[a, i] == bc.SUCCESS
                st = bc.SUCCESS
                if not skip:
                    pc = 0
                    st = bc.FAILURE
                    # Two modes, one loop (so that the leaf function is inlined once). With no
                    # RUNNING behind (always, with the GEESE behaviours) execution hops from
                    # leaf to leaf: links name leaves and a leaf's chain counts the control
                    # nodes entered on the way, so the control-node branch below is never
                    # taken (never mispredicted). After a RUNNING tick, execution walks node
                    # by node from each link's real target (leaf - chain), so that a Sequence
                    # holding `resume` can skip the children before the one holding it (they
                    # succeeded when it last ran); Selectors restart as always.
                    walk = resume != bc.NO_LEAF
                    node = root
                    if not walk and (code[base + 2 * root] & _KIND_MASK) < bc.KIND_CONDITION:
                        node = (code[base + 2 * root + 1] >> bc.FIRST_LEAF_SHIFT) & _LINK_MASK
                    while True:
                        w0 = code[base + 2 * node]
                        w1 = code[base + 2 * node + 1]
                        kind = w0 & _KIND_MASK
                        if kind < bc.KIND_CONDITION:  # walking mode only
                            visits += 1
                            nxt = node + 1
                            if kind == bc.KIND_SEQUENCE and resume > node and resume < (w1 & _LINK_MASK):
                                c = node + 1
                                while True:
                                    cw0 = code[base + 2 * c]
                                    c_end = c + 1
                                    if (cw0 & _KIND_MASK) < bc.KIND_CONDITION:
                                        c_end = code[base + 2 * c + 1] & _LINK_MASK
                                    if c_end > resume:
                                        break
                                    c = c_end
                                nxt = c
                            node = nxt
                        else:
                            # a walk counted the chain's control nodes one by one already
                            visits += 1 + ti.select(walk, 0, (w0 >> bc.CHAIN_SHIFT) & bc.CHAIN_MASK)
                            leaf_st = self._leaf(a, w0, step)
                            if leaf_st == bc.RUNNING:
                                st = bc.RUNNING
                                resume = node
                                break
                            if ti.static(self.count_selectors):
                                # The leaf's success (its own status, inverted or not) completes
                                # the Selectors its selectors field counts.
                                won = (leaf_st == bc.SUCCESS) != (((w0 >> bc.INVERT_SHIFT) & 1) == 1)
                                sels += ti.select(won, (w0 >> bc.SELECTORS_SHIFT) & bc.SELECTORS_MASK, 0)
                                if ti.static(self.count_roles):
                                    # The leaf's own status (before an Inverter); the
                                    # constraint flag is word1's sign bit.
                                    sels += ti.select((leaf_st == bc.SUCCESS) & ((w1 & bc.POSTCONDITION_FLAG) != 0), 1, 0)
                                    sels -= ti.select((leaf_st == bc.FAILURE) & (w1 < 0), 2, 0)
                            # A select, not a branch: leaf statuses are unpredictable.
                            pc = ti.select(leaf_st == bc.SUCCESS, w1, w1 >> bc.FAILURE_SHIFT) & _LINK_MASK
                            if pc >= _END:
                                break
                            node = pc
                            if walk:
                                node = pc - ((code[base + 2 * pc] >> bc.CHAIN_SHIFT) & bc.CHAIN_MASK)
                    if st != bc.RUNNING:
                        st = bc.SUCCESS if pc == bc.TARGET_SUCCESS else bc.FAILURE
                        resume = bc.NO_LEAF
                    if ti.static(PAR):
                        if par:
                            p.child_leaf[a, i] = resume
                        else:
                            p.running_leaf[a] = ti.cast(resume, ti.i16)
                    else:
                        p.running_leaf[a] = ti.cast(resume, ti.i16)
                if ti.static(PAR):
                    if par:
                        p.child_status[a, i] = st
                    any_failed |= ti.cast(st == bc.FAILURE, ti.i32)
                    all_succeeded &= ti.cast(st == bc.SUCCESS, ti.i32)
                result = st
                root = zone_end
            if ti.static(PAR):
                if par:
                    result = bc.RUNNING
                    if any_failed:
                        result = bc.FAILURE
                    elif all_succeeded:
                        result = bc.SUCCESS
            p.status[a] = ti.cast(result, ti.i8)
            if ti.static(p.keep_visits):
                p.visited[a] += visits
            if ti.static(self.count_selectors):
                p.selectors[a] = sels
