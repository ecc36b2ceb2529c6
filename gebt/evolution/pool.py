"""The genome pool: immutable genomes shared by reference, with ids, reclaimed when unreferenced.

Agents and repositories hold genome ids, never codons: a genome sent to a hundred receivers
is stored once. Ids index fixed-size metadata arrays (27 bytes an id); the codons of all
genomes lie end to end in one flat array (int16 by default), each genome only as long as it
is, so a 28-codon genome costs 56 bytes whatever ``max_length`` allows.

When a request finds too few free ids the pool sweeps: every id not in the caller's set of
live references is freed; only if that is still not enough does it grow. When the flat array
has no room left at its end, the pool packs the codons of the genomes it holds (the swept
ones leave gaps) and grows the array only if they would then fill more than ``max_fill`` of
it. Which ids a genome gets depends on the sweeps alone, never on the packing.
"""

import numpy as np

from gebt.ge import loops


class GenomePool:
    """Genomes by id.

    Args:
        capacity: ids to start with (the pool grows by half when a sweep frees too few)
        max_length: the longest genome it stores (``get`` pads rows to this width)
        codon_dtype: numpy dtype of the stored codons
        words: codons the flat array holds to start with (default ``capacity * max_length``)
        max_fill: after packing, grow the flat array if the genomes fill more than this
    """

    def __init__(self, capacity, max_length, codon_dtype=np.int16, words=None, max_fill=0.8):
        self.max_length = int(max_length)
        self.codon_dtype = codon_dtype
        self.max_fill = float(max_fill)
        self.sweeps = 0
        self.packs = 0
        self._start_dtype = np.int32  # int64 once the flat array passes 2**31 codons
        self._alloc(int(capacity))
        self._new_flat(max(1, int(capacity) * self.max_length if words is None else int(words)))
        self.top = 0  # first codon of the flat array never written since the last packing

    def _alloc(self, capacity):
        self.start = np.zeros(capacity, self._start_dtype)
        self.lengths = np.zeros(capacity, np.int32 if self.max_length > np.iinfo(np.int16).max else np.int16)
        self.used = np.zeros(capacity, self.lengths.dtype)
        self.mask = np.zeros(capacity, np.int32)  # behaviour-name bits of the genome's tree
        self.pheno = np.zeros(capacity, np.uint64)  # hash of the derivation (same tree, same hash)
        self.tree_size = np.zeros(capacity, np.int16)  # nodes of the genome's behaviour tree
        self.alive = np.zeros(capacity, bool)
        # New genomes take the lowest free ids: every id below _scan is in use.
        self._scan = 0
        self._n_free = capacity

    def _new_flat(self, words):
        # max_length zeros past the end, so that every start has a full window of codons.
        self.words = int(words)
        self.flat = np.zeros(self.words + self.max_length, self.codon_dtype)
        self._windows = np.lib.stride_tricks.sliding_window_view(self.flat, self.max_length)

    def __getstate__(self):
        # The codon windows are a strided view of the flat array: pickled, numpy would copy
        # every window (max_length times the array). They are made again on unpickling.
        state = dict(self.__dict__)
        del state["_windows"]
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._windows = np.lib.stride_tricks.sliding_window_view(self.flat, self.max_length)

    @property
    def capacity(self):
        return len(self.alive)

    @property
    def size(self):
        return self.capacity - self._n_free

    def nbytes(self):
        return sum(a.nbytes for a in self._arrays() + (self.flat,))

    def _arrays(self):
        return (self.start, self.lengths, self.used, self.mask, self.pheno, self.tree_size, self.alive)

    def add(self, codons, lengths, used, mask, live_ids=None, pheno=0, size=0):
        """Store genomes (rows of ``codons`` up to ``lengths``; codons past a row's width are
        0); returns their new ids.

        ``live_ids`` is a callable returning every id still referenced (agents' current
        genomes and repository entries); it is called only when the pool must sweep.
        """
        lengths = np.asarray(lengths, np.int64)
        n = len(lengths)
        if int(np.max(lengths, initial=0)) > self.max_length:
            raise ValueError(f"genome longer than the pool's max_length {self.max_length}")
        codons = np.asarray(codons)
        if codons.size and int(codons.max()) > np.iinfo(self.codon_dtype).max:
            raise ValueError(f"codon {int(codons.max())} does not fit the pool's {np.dtype(self.codon_dtype).name}")
        if n > self._n_free and live_ids is not None:
            self.sweep(live_ids())
        if n > self._n_free:
            self._grow(max(self.capacity + n, self.capacity * 3 // 2))
        need = int(lengths.sum())
        if self.top + need > self.words:
            self._pack(need)
        ids = self._take_free(n)
        starts = self.top + np.cumsum(lengths) - lengths
        L = int(np.max(lengths, initial=0))
        rows = np.zeros((n, L), self.codon_dtype)
        width = min(codons.shape[1], L) if codons.ndim == 2 else 0
        rows[:, :width] = codons[:, :width]
        cols = np.arange(L)
        keep = cols[None, :] < lengths[:, None]
        self.flat[(starts[:, None] + cols[None, :])[keep]] = rows[keep]
        self.top += need
        self.start[ids] = starts
        self.lengths[ids] = lengths
        self.used[ids] = used
        self.mask[ids] = mask
        self.pheno[ids] = pheno
        self.tree_size[ids] = size
        return ids

    def sweep(self, live_ids):
        """Free every stored genome whose id is not in ``live_ids``."""
        keep = np.zeros(self.capacity, bool)
        live = np.asarray(live_ids, np.int64)
        keep[live[(live >= 0) & (live < self.capacity)]] = True
        dead = np.flatnonzero(self.alive & ~keep)
        self.alive[dead] = False
        self.sweeps += 1
        self._scan = 0
        self._n_free = self.capacity - int(np.count_nonzero(self.alive))
        return dead.size

    def _take_free(self, n):
        """The ``n`` lowest free ids (there are at least ``n``), marked taken."""
        parts, pos, want = [], self._scan, n
        step = max(4 * n, 4096)
        while want:
            seg = np.flatnonzero(~self.alive[pos : pos + step])[:want] + pos
            parts.append(seg)
            want -= seg.size
            pos = int(seg[-1]) + 1 if not want and seg.size else pos + step
            if want and pos >= self.capacity:
                raise RuntimeError("the pool's free count is wrong")  # never: add checks it first
        ids = np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, np.int64)
        self.alive[ids] = True
        self._scan = pos
        self._n_free -= n
        return ids

    def _grow(self, capacity):
        old = self._arrays()
        n = len(self.alive)
        self._alloc(capacity)
        for new, prev in zip(self._arrays(), old):
            new[:n] = prev
        self._n_free = self.capacity - int(np.count_nonzero(self.alive))

    def _pack(self, need):
        """Codons of the stored genomes end to end from 0, in the order they lay; room for
        ``need`` more after them (the flat array grows if they would fill too much of it)."""
        held = np.flatnonzero(self.alive)
        held = held[np.argsort(self.start[held], kind="stable")]
        lens = self.lengths[held].astype(np.int64)
        new_start = np.cumsum(lens) - lens
        total = int(lens.sum())
        src = np.repeat(self.start[held].astype(np.int64) - new_start, lens) + np.arange(total)
        packed = self.flat[src]
        size = self.words
        if total + need > self.max_fill * size:
            size = max(int(size * 1.5), int((total + need) / self.max_fill) + 1)
        if size != self.words:
            self._new_flat(size)
            if size >= 2**31 and self._start_dtype != np.int64:
                self._start_dtype = np.int64
                self.start = self.start.astype(np.int64)
        self.flat[:total] = packed
        self.start[held] = new_start
        self.top = total
        self.packs += 1

    def get(self, ids):
        """(codons [.., max_length] int64, lengths, used, mask) of the given ids (any shape);
        codons past a genome's length are 0."""
        ids = np.asarray(ids, np.int64)
        lengths = self.lengths[ids]
        if loops.compiled(ids.size * self.max_length // 8):
            # A dense step gathers ~10 candidates of ~1,000 agents: one pass, no int64 temporaries.
            rows = np.empty((ids.size, self.max_length), np.int64)
            loops.run("gather_rows", 0, self.flat, self.start, self.lengths, ids.reshape(-1), rows)
            rows = rows.reshape(ids.shape + (self.max_length,))
        else:
            rows = self._windows[self.start[ids]]  # max_length codons from each start: a row gather
            rows = np.where(np.arange(self.max_length) < lengths[..., None], rows, 0).astype(np.int64)
        return rows, lengths.astype(np.int64), self.used[ids].astype(np.int64), self.mask[ids].astype(np.int64)

    def genome(self, gid):
        """One genome as a list of codons."""
        s = int(self.start[gid])
        return self.flat[s : s + int(self.lengths[gid])].astype(np.int64).tolist()


def _column_weights(w):
    # A Generator's draws of one range are a stream: the first w weights are the same for any
    # size drawn, so every width sees the same prefix.
    return np.random.default_rng(0x5EED).integers(1, 2**63, size=w, dtype=np.uint64) | np.uint64(1)


_WEIGHTS = _column_weights(4096)
_LENGTH_WEIGHT = np.uint64(0x9E3779B97F4A7C15)


def row_hash(rows, lengths):
    """64-bit hashes of integer rows up to their lengths: equal rows, equal hashes, however
    wide the arrays that hold them (a genetic step's derivations are as wide as its longest
    child)."""
    rows = np.asarray(rows)
    w = rows.shape[1]
    weights = _WEIGHTS[:w] if w <= _WEIGHTS.size else _column_weights(w)
    keep = np.arange(w)[None, :] < np.asarray(lengths)[:, None]
    vals = np.where(keep, rows.astype(np.int64) + 2, 0).astype(np.uint64)
    with np.errstate(over="ignore"):
        h = vals @ weights + np.asarray(lengths, np.uint64) * _LENGTH_WEIGHT
        h ^= h >> np.uint64(29)
        h *= np.uint64(0xBF58476D1CE4E5B9)
        h ^= h >> np.uint64(32)
    return h
