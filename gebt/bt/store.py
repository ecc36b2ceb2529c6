"""The program store: where each agent's bytecode lives in the one flat device buffer.

The host keeps the allocation (numpy arrays, one entry per agent): each agent owns a *slot*
of ``code`` words at an offset; its program fills the start of the slot. Replacing the
programs of ``k`` agents (:meth:`ProgramStore.set_programs`) costs in proportion to ``k``
times the program length:

- a program that fits its agent's slot is written in place; one that does not gets a new
  slot at the end of the used region (a bump allocator), and its old slot becomes garbage;
- all the writes of one call are one upload kernel launch (no Python loop over agents, no
  kernel compiled per program: programs are data);
- when the bump pointer reaches the end, the store *compacts*: every live program is copied
  to the host in agent order (one download launch) and written back packed (one upload
  launch), keeping each agent's tick state. If the live programs would then fill more than
  ``max_fill`` of the buffer it also *grows* (geometrically), so a compaction is always
  followed by at least ``(1 - max_fill)`` of the buffer's worth of new allocations before
  the next: the amortised cost stays proportional to the words written.

Slots are whole multiples of ``slot_words`` (by default :data:`SLOT_WORDS`, 64 bytes), so
every program starts on a cache line and a program that grows by a node or two usually still
fits. An evolution packs tighter (one node, 8 bytes): most of its random trees are far
shorter than a cache line's 8 nodes, and the tail of each slot would be a third of the buffer.

Capacities are rounded up to a size of the form m x 2^k (m in 8..15): the code field's size
is compiled into the tick kernels, and a size seen before loads them from Taichi's offline
cache instead of compiling them again, at most 1/8 more words than asked for.

Growing reallocates the device field, which compiles the tick kernel once more for the new
field (see :mod:`gebt.kernels.interpreter`); nothing else ever recompiles.
"""

import numpy as np

from gebt.errors import GebtError, InternalError
from gebt.kernels import bytecode as bc

SLOT_WORDS = 16  # slot granularity: 16 int32 words = 64 bytes = one cache line
DEFAULT_WORDS_PER_AGENT = 64  # 32 nodes, when the capacity is not given


def _round_slot(words, slot=SLOT_WORDS):
    return (words + slot - 1) // slot * slot


def bucket_words(words):
    """``words`` rounded up to m x 2^k with m in 8..15 (sizes that recur between runs)."""
    words = max(int(words), 8)
    shift = max(words.bit_length() - 4, 0)
    return -(-words >> shift) << shift


def _as_programs(programs, k):
    """``(words, src_offsets, lengths)`` from the accepted program forms (see set_programs)."""
    if isinstance(programs, tuple) and len(programs) == 3:
        code, offsets, lengths = programs
        code = np.ascontiguousarray(code, bc.WORD_DTYPE)
        offsets = np.asarray(offsets, np.int64)
        lengths = np.asarray(lengths, np.int64)
    else:
        from gebt.bt.compiler import compile_many
        from gebt.bt.tree import Forest

        if isinstance(programs, Forest):
            code, offsets, lengths = compile_many(programs)
        else:
            programs = list(programs)
            if programs and all(isinstance(p, np.ndarray) for p in programs):
                lengths = np.array([len(p) for p in programs], np.int64)
                if np.any(lengths % bc.WORDS_PER_NODE):
                    raise InternalError("a compiled program has an odd number of words")
                offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
                code = np.concatenate(programs).astype(bc.WORD_DTYPE, copy=False)
                lengths //= bc.WORDS_PER_NODE
            else:
                code, offsets, lengths = compile_many(programs)
    if len(offsets) != k or len(lengths) != k:
        raise InternalError(f"{len(lengths)} programs for {k} agents")
    if k and (np.any(lengths < 0) or np.any(offsets < 0)
              or np.any(offsets + bc.WORDS_PER_NODE * lengths > len(code))):
        raise InternalError("program offsets/lengths fall outside the code array")
    return code, offsets, lengths


def check_parallel(buffer, code, offsets):
    """Raise GebtError if a program (first words ``offsets`` of ``code``) has a root Parallel
    with more children than the ProgramBuffer ``buffer`` keeps the state of."""
    kids = int(bc.parallel_children(code, offsets).max(initial=0))
    if kids > buffer.parallel_slots:
        raise GebtError(f"a program's root parallel has {kids} children; this program buffer keeps the "
                        f"state of {buffer.parallel_slots} per agent (parallel_slots)")


class ProgramStore:
    """All agents' programs in one :class:`gebt.kernels.interpreter.ProgramBuffer`.

    Args:
        n_agents: number of agent slots
        capacity_words: initial size of the device buffer in words (default
            ``n_agents * DEFAULT_WORDS_PER_AGENT``); it grows when needed
        max_fill: after a compaction, grow when live programs fill more than this fraction
        growth: factor by which the capacity grows (at least)
        parallel_slots: the most children a program's root Parallel may have (0: no program
            holds a Parallel)
        keep_visits, keep_selectors: passed to the ProgramBuffer (False: no per-agent visit
            counts / Selector counts on the device)
        slot_words: slot granularity in words (a multiple of the node's words)

    Attributes:
        programs: the device :class:`~gebt.kernels.interpreter.ProgramBuffer` (give it to the
            :class:`~gebt.kernels.interpreter.Interpreter`)
        offset, slot, length: host copies, per agent: first word, words reserved, nodes
        stats: counters: ``uploads`` and ``uploaded_words`` (launches and words written by
            set_programs / clear), ``compactions``, ``compacted_words``, ``growths``
    """

    def __init__(self, n_agents, capacity_words=None, max_fill=0.8, growth=1.5, parallel_slots=0,
                 keep_visits=True, keep_selectors=True, slot_words=SLOT_WORDS):
        from gebt.kernels.interpreter import ProgramBuffer

        self.n_agents = int(n_agents)
        self.slot_words = int(slot_words)
        if self.slot_words < 1 or self.slot_words % bc.WORDS_PER_NODE:
            raise InternalError(f"slot_words {slot_words} must be a positive multiple of {bc.WORDS_PER_NODE}")
        if capacity_words is None:
            capacity_words = self.n_agents * DEFAULT_WORDS_PER_AGENT
        capacity_words = self._round(bucket_words(max(self.slot_words, int(capacity_words))))
        self.max_fill = float(max_fill)
        self.growth = float(growth)
        self.programs = ProgramBuffer(capacity_words, self.n_agents, parallel_slots, keep_visits, keep_selectors)
        # int32 like the device's offsets (the buffer is indexed by int32 words): 12 bytes an
        # agent less than int64.
        self.offset = np.zeros(self.n_agents, np.int32)
        self.slot = np.zeros(self.n_agents, np.int32)
        self.length = np.zeros(self.n_agents, np.int32)
        self.top = 0  # first word never allocated
        self.stats = dict(uploads=0, uploaded_words=0, compactions=0, compacted_words=0, growths=0)

    def _round(self, words):
        return _round_slot(words, self.slot_words)

    # -- figures ----------------------------------------------------------------------------

    @property
    def capacity_words(self):
        return self.programs.capacity_words

    @property
    def live_words(self):
        """Words holding programs."""
        return int(bc.WORDS_PER_NODE * self.length.sum())

    @property
    def garbage_words(self):
        """Words below the bump pointer that hold no live program (old slots, slot tails)."""
        return self.top - self.live_words

    @property
    def fragmentation(self):
        """Fraction of the used region that is garbage."""
        return self.garbage_words / self.top if self.top else 0.0

    # -- updates ----------------------------------------------------------------------------

    def set_programs(self, agent_ids, programs):
        """Give agents ``agent_ids`` new programs (and a fresh tick state).

        Args:
            agent_ids: distinct agent numbers (array-like of ints)
            programs: one per agent, as ``(code, offsets, lengths)`` from
                :func:`gebt.bt.compiler.compile_many`, a list of compiled programs (int32
                arrays), a :class:`~gebt.bt.tree.Forest`, or a list of trees / canonical dicts
        """
        agents = np.asarray(agent_ids, np.int64).ravel()
        k = len(agents)
        code, src_off, lengths = _as_programs(programs, k)
        if not k:
            return
        if agents.min() < 0 or agents.max() >= self.n_agents:
            raise InternalError(f"agent ids must be in 0..{self.n_agents - 1}")
        if len(np.unique(agents)) != k:
            raise InternalError("an agent appears twice in one set_programs call")
        if lengths.max() > bc.MAX_NODES:
            raise InternalError(f"a program has more than {bc.MAX_NODES} nodes")
        check_parallel(self.programs, code, src_off[lengths > 0])
        need = bc.WORDS_PER_NODE * lengths
        moves = need > self.slot[agents]
        new_words = int(self._round(need[moves]).sum())
        if self.top + new_words > self.capacity_words:
            # Compact first. The agents being replaced drop out of the packing (their old
            # programs are garbage) and all get fresh slots after it: packing shrinks slots
            # to their programs, so a new program that fitted an old slot may not fit now.
            self.length[agents] = 0
            self.slot[agents] = 0
            moves = np.ones(k, bool)
            new_words = int(self._round(need).sum())
            self._compact(extra_words=new_words)
        dst = self.offset[agents].astype(np.int64)
        if new_words:
            sizes = self._round(need[moves])
            dst[moves] = self.top + np.cumsum(sizes) - sizes
            if self.top + new_words >= 2**31:
                raise GebtError("the program buffer is limited to 2**31 words")
            self.slot[agents[moves]] = sizes
            self.top += new_words
        self.offset[agents] = dst
        self.length[agents] = lengths
        self._upload(agents, dst, src_off, lengths, code, reset=True)

    def clear(self, agent_ids):
        """Remove the programs of ``agent_ids`` (they are no longer ticked)."""
        agents = np.asarray(agent_ids, np.int64).ravel()
        self.length[agents] = 0
        self.slot[agents] = 0
        self._upload(agents, self.offset[agents], np.zeros(len(agents), np.int64),
                     np.zeros(len(agents), np.int64), np.zeros(1, bc.WORD_DTYPE), reset=True)

    def compact(self):
        """Pack all live programs at the start of the buffer, in agent order."""
        self._compact(extra_words=0)

    # -- reading back -----------------------------------------------------------------------

    def program(self, agent):
        """Agent ``agent``'s program as read back from the device (int32 words)."""
        return self.read(np.array([agent]))[0]

    def read(self, agent_ids):
        """The programs of ``agent_ids`` as read back from the device (a list of arrays)."""
        agents = np.asarray(agent_ids, np.int64).ravel()
        words = bc.WORDS_PER_NODE * self.length[agents]
        dst = np.concatenate([[0], np.cumsum(words)])
        out = np.zeros(max(1, int(dst[-1])), bc.WORD_DTYPE)
        self.programs.download(self.offset[agents], dst[:-1].astype(np.int32), self.length[agents], out)
        return [out[dst[j]:dst[j + 1]] for j in range(len(agents))]

    # -- internals --------------------------------------------------------------------------

    def _upload(self, agents, dst, src_off, lengths, code, reset):
        i32 = np.int32
        if len(code) >= 2**31 or (len(dst) and dst.max() >= 2**31):
            raise GebtError("the program buffer is limited to 2**31 words")
        self.programs.upload(agents.astype(i32), dst.astype(i32), np.asarray(src_off).astype(i32),
                             np.asarray(lengths).astype(i32), np.ascontiguousarray(code, i32), reset=reset)
        if reset:
            self.stats["uploads"] += 1
            self.stats["uploaded_words"] += int(bc.WORDS_PER_NODE * np.sum(lengths))
        else:
            self.stats["compacted_words"] += int(bc.WORDS_PER_NODE * np.sum(lengths))

    def _compact(self, extra_words):
        live = np.flatnonzero(self.length > 0)  # agent order
        lengths = self.length[live]
        sizes = self._round(bc.WORDS_PER_NODE * lengths)
        new_off = np.cumsum(sizes) - sizes
        packed_top = int(sizes.sum())
        # Fetch the live programs (one launch), packed as they will be written back.
        words = np.zeros(max(1, packed_top), bc.WORD_DTYPE)
        self.programs.download(self.offset[live], new_off.astype(np.int32), lengths, words)
        required = packed_top + extra_words
        if required > self.max_fill * self.capacity_words:
            capacity = max(int(self.growth * self.capacity_words), int(required / self.max_fill))
            self.programs.grow(self._round(bucket_words(capacity)), keep_words=0)
            self.stats["growths"] += 1
        self.offset[:] = 0
        self.slot[:] = 0
        self.offset[live] = new_off
        self.slot[live] = sizes
        self.top = packed_top
        self._upload(live, new_off, new_off, lengths, words, reset=False)
        self.stats["compactions"] += 1
