"""Genotype-to-phenotype mapping, exactly PonyGE2's linear mapper, one genome or a batch.

PonyGE2's ``map_ind_from_genome`` loop, which both mappers reproduce item for item: a deque
of unexpanded symbols starts as ``[(start, depth 1)]``; each iteration, while
``wraps < max_wraps`` and symbols remain, it (1) stops if the deepest symbol popped so far is
deeper than ``max_depth``, (2) counts a wrap when ``used % len(genome) == 0``, ``used > 0``
and a non-terminal is still unexpanded, (3) pops the leftmost symbol; a non-terminal reads
codon ``genome[used % len]``, picks alternative ``codon % alternatives`` and pushes its
symbols one level deeper. The genome is invalid when symbols remain at the end. Every
non-terminal reads a codon, also one with a single alternative. ``wraps`` starts at -1, so
with ``max_wraps=0`` the genome is read once (PonyGE2 then still expands one more non-terminal
with a wrapped codon before it stops, which shows in ``used_codons`` of invalid genomes).

``map_genome`` is a direct port (the reference). ``map_batch`` runs the same loop, compiled
(:func:`gebt.ge.loops.map_rows`), over a whole 2-D array of genomes, with integer tables
in place of symbols. The batch returns the derivation (production ids in expansion order),
from which phenotype strings and trees are rendered on demand.
"""

import dataclasses
import math

import numpy as np

from gebt.ge import loops
from gebt.ge.grammar import Grammar, Symbol, load_grammar
from gebt.ge.phenotype import PhenotypeError, parse_phenotype

DEFAULT_MAX_DEPTH = 10
DEFAULT_MAX_WRAPS = 0


@dataclasses.dataclass(frozen=True)
class MapResult:
    """The mapping of one genome.

    ``invalid``: no complete derivation within the limits (then ``phenotype`` and ``tree``
    are None). ``used_codons``: codons read. ``depth``: PonyGE2's derivation depth (start
    symbol at level 1, terminals included). ``nodes``: PonyGE2's node count (informational).
    ``tree``: the canonical tree (docs/MODEL.md §1), or None when the phenotype is not a BT
    (``tree_error`` says why). ``behaviours``: the behaviour names among the tree's leaves.
    """

    invalid: bool
    used_codons: int
    depth: int
    nodes: int
    phenotype: object = None
    tree: object = None
    derivation: tuple = ()
    behaviours: frozenset = frozenset()
    tree_error: object = None

    def to_json(self):
        """The result as the JSON object ``gebt map --json`` prints."""
        return {
            "invalid": self.invalid,
            "used_codons": self.used_codons,
            "depth": self.depth,
            "nodes": self.nodes,
            "phenotype": self.phenotype,
            "tree": self.tree,
        }


def _limit(max_depth):
    return max_depth if max_depth else math.inf


def map_genome(grammar, genome, max_depth=DEFAULT_MAX_DEPTH, max_wraps=DEFAULT_MAX_WRAPS):
    """Map one genome (a sequence of integers) with PonyGE2's linear mapper."""
    grammar = load_grammar(grammar)
    genome = [int(c) for c in genome]
    n = len(genome)
    if n == 0:
        return MapResult(True, 0, 1, 1)
    limit = _limit(max_depth)
    used, deepest, nodes, wraps = 0, 1, 1, -1
    items = [(0, 1)]  # a stack, leftmost symbol last; ints are rule ids, strs terminals
    open_nts = 1
    output: list = []
    derivation: list = []
    rule_id = grammar.rule_id
    offset, n_choices = grammar.rule_offset.tolist(), grammar.n_choices.tolist()  # Python ints
    while wraps < max_wraps and items:
        if deepest > limit:
            break
        if used % n == 0 and used > 0 and open_nts > 0:
            wraps += 1
        sym, depth = items.pop()
        deepest = max(deepest, depth)
        if isinstance(sym, str):
            output.append(sym)
            continue
        open_nts -= 1
        p = offset[sym] + genome[used % n] % n_choices[sym]
        used += 1
        derivation.append(p)
        kids = 0
        for s in reversed(grammar.productions[p]):
            items.append((rule_id[s.text], depth + 1) if s.nt else (s.text, depth + 1))
            kids += s.nt
        open_nts += kids
        nodes += kids if kids else 1
    if items:
        return MapResult(True, used, deepest, nodes, derivation=tuple(derivation))
    return _complete(grammar, "".join(output), used, deepest, nodes, tuple(derivation))


def _complete(grammar, phenotype, used, depth, nodes, derivation):
    try:
        tree = parse_phenotype(phenotype)
        error = None
    except PhenotypeError as exc:
        tree, error = None, str(exc)
    mask = 0
    for p in derivation:
        mask |= int(grammar.prod_behaviours[p])
    return MapResult(False, used, depth, nodes, phenotype, tree, derivation, _names(mask), error)


def _names(mask):
    from gebt.kernels.bytecode import BEHAVIOURS

    return frozenset(name for i, name in enumerate(BEHAVIOURS) if mask >> i & 1)


def render(grammar, derivation):
    """The phenotype string of a complete derivation (production ids in expansion order)."""
    grammar = load_grammar(grammar)
    out, stack, choices = [], [Symbol(grammar.start, True)], iter(derivation)
    while stack:
        sym = stack.pop()
        if sym.nt:
            stack.extend(reversed(grammar.productions[next(choices)]))
        else:
            out.append(sym.text)
    return "".join(out)


# -- batched mapping ---------------------------------------------------------------------------


def as_batch(genomes, lengths=None, grammar=None):
    """(codons, lengths) from a 2-D integer array (+ lengths) or a list of sequences.

    Codons too large for int64 are reduced modulo the grammar's codon modulus (the lcm of
    its alternative counts), which leaves every choice unchanged.
    """
    if isinstance(genomes, np.ndarray) and genomes.ndim == 2:
        if not np.issubdtype(genomes.dtype, np.integer):
            raise TypeError(f"genomes must be an integer array, not {genomes.dtype}")
        lens = np.full(len(genomes), genomes.shape[1], np.int64) if lengths is None else np.asarray(lengths, np.int64)
        return genomes, lens
    rows = [list(g) for g in genomes]
    lens = np.array([len(r) for r in rows], np.int64)
    width = int(lens.max()) if len(rows) else 0
    codons = np.zeros((len(rows), max(width, 1)), np.int64)
    for i, r in enumerate(rows):
        try:
            codons[i, : len(r)] = r
        except OverflowError:
            modulus = load_grammar(grammar).codon_modulus if grammar is not None else None
            if modulus is None:
                raise
            codons[i, : len(r)] = [int(c) % modulus for c in r]
    return codons, lens


def _keys(codons, lengths):
    """Cache keys: the codons as int64, zero beyond each genome's length."""
    keys = np.asarray(codons, np.int64)
    short = np.asarray(lengths) < keys.shape[1]
    if short.any():
        keys = keys.copy()
        rows = np.flatnonzero(short)
        pad = np.arange(keys.shape[1])[None, :] >= np.asarray(lengths)[rows, None]
        sub = keys[rows]
        sub[pad] = 0
        keys[rows] = sub
    return keys


@dataclasses.dataclass
class BatchResult:
    """The mapping of many genomes: one array entry per genome.

    ``derivations[i, :used_codons[i]]`` are genome i's production ids in expansion order
    (-1 beyond); ``behaviour_mask`` has bit b set when BEHAVIOURS[b] is among the leaves.
    """

    grammar: Grammar
    invalid: np.ndarray
    used_codons: np.ndarray
    depth: np.ndarray
    nodes: np.ndarray
    behaviour_mask: np.ndarray
    derivations: np.ndarray

    FIELDS = ("invalid", "used_codons", "depth", "nodes", "behaviour_mask")

    @classmethod
    def empty(cls, grammar, n, width=1):
        """n invalid results (the rows nothing was mapped into), room for ``width`` production ids."""
        return cls(grammar, np.ones(n, bool), np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(n, np.int64),
                   np.zeros(n, np.int64), np.full((n, max(0, width)), -1, grammar.prod_dtype))

    def take(self, rows):
        """The results of rows ``rows`` (an index array), in that order."""
        return BatchResult(self.grammar, **{k: getattr(self, k)[rows] for k in self.FIELDS},
                           derivations=self.derivations[rows])

    def put(self, rows, other):
        """Write ``other``'s results into rows ``rows`` (widening the derivations if needed)."""
        w = other.derivations.shape[1]
        if w > self.derivations.shape[1]:
            self.derivations = np.pad(self.derivations, ((0, 0), (0, w - self.derivations.shape[1])),
                                      constant_values=-1)
        for k in self.FIELDS:
            getattr(self, k)[rows] = getattr(other, k)
        self.derivations[rows] = -1
        self.derivations[rows, :w] = other.derivations

    @classmethod
    def concat(cls, parts):
        parts = list(parts)
        out = cls.empty(parts[0].grammar, sum(len(p) for p in parts), max(p.derivations.shape[1] for p in parts))
        start = 0
        for p in parts:
            out.put(np.arange(start, start + len(p)), p)
            start += len(p)
        return out

    def __len__(self):
        return len(self.invalid)

    def derivation(self, i):
        """The production choices of genome ``i``'s derivation, one per used codon."""
        return tuple(int(p) for p in self.derivations[i, : self.used_codons[i]])

    def phenotype(self, i):
        """The phenotype string of genome ``i`` (None when it is invalid)."""
        return None if self.invalid[i] else render(self.grammar, self.derivation(i))

    def result(self, i):
        """The MapResult of genome i (renders its phenotype and tree)."""
        used, depth, nodes = int(self.used_codons[i]), int(self.depth[i]), int(self.nodes[i])
        if self.invalid[i]:
            return MapResult(True, used, depth, nodes, derivation=self.derivation(i))
        return _complete(self.grammar, self.phenotype(i), used, depth, nodes, self.derivation(i))

    def results(self):
        """Every genome's result as a :class:`MapResult`."""
        return [self.result(i) for i in range(len(self))]

    def diversity(self):
        """Distinct behaviour names among each tree's leaves / names the grammar can produce."""
        counts = popcount(self.behaviour_mask)
        return np.where(self.invalid, 0.0, counts / max(1, len(self.grammar.behaviours)))


def popcount(x):
    """The number of set bits of each value of ``x`` (as uint64), as int64."""
    return np.bitwise_count(np.asarray(x, np.uint64)).astype(np.int64)


def map_batch(grammar, genomes, lengths=None, max_depth=DEFAULT_MAX_DEPTH, max_wraps=DEFAULT_MAX_WRAPS):
    """Map many genomes at once: a 2-D integer array (with ``lengths``) or a list of sequences."""
    grammar = load_grammar(grammar)
    codons, lens = as_batch(genomes, lengths, grammar)
    return _map_codons(grammar, codons, lens, max_depth, max_wraps)


def _map_codons(grammar, codons, lens, max_depth, max_wraps, derivations=True):
    b = len(codons)
    lens = np.asarray(lens, np.int64)
    if b and int(lens.max()) > codons.shape[1]:
        raise ValueError(f"a genome length ({int(lens.max())}) exceeds the codon array's width ({codons.shape[1]})")
    cap = int(codons.shape[1]) * (max_wraps + 1) + 1
    out = BatchResult.empty(grammar, b, cap if derivations else 0)
    if b:
        g = grammar
        limit = max_depth if max_depth else np.iinfo(np.int64).max
        loops.run("map_rows", lens.sum(), np.ascontiguousarray(codons), lens, g.rule_offset, g.n_choices,
                  g.prod_push, g.prod_push_len, g.prod_behaviours, limit, max_wraps, derivations, out.derivations,
                  out.invalid, out.used_codons, out.depth, out.nodes, out.behaviour_mask)
    return out


# -- the cached mapper -------------------------------------------------------------------------


class Mapper:
    """A grammar with fixed limits and a cache from genome to mapping result.

    ``map(genome)`` maps one genome, ``map_batch(codons, lengths)`` many; both look genomes up
    in one bounded cache first (keyed by the codons modulo the grammar's codon modulus, which
    determines the result). The batch path hashes, probes and inserts with numpy only.
    """

    def __init__(self, grammar, max_depth=DEFAULT_MAX_DEPTH, max_wraps=DEFAULT_MAX_WRAPS, cache_size=1 << 16):
        self.grammar = load_grammar(grammar)
        self.max_depth, self.max_wraps = max_depth, max_wraps
        self.cache = GenomeCache(self.grammar, cache_size) if cache_size else None
        self._single = {}

    def map(self, genome):
        """Map one genome (a sequence of codons) to a :class:`MapResult`."""
        key = tuple(int(c) for c in genome)
        hit = self._single.get(key)
        if hit is None:
            hit = map_genome(self.grammar, key, self.max_depth, self.max_wraps)
            if self.cache is not None:
                if len(self._single) >= self.cache.capacity:
                    self._single.clear()
                self._single[key] = hit
        return hit

    def map_batch(self, genomes, lengths=None, derivations=True):
        """Map many genomes at once to a :class:`BatchResult`. Without ``derivations`` the
        result holds none (zero columns; nor is the cache used): for callers that need only
        validity, used codons, depth and behaviours, such as a genetic step's children."""
        codons, lens = as_batch(genomes, lengths, self.grammar)
        if not derivations:
            return _map_codons(self.grammar, codons, lens, self.max_depth, self.max_wraps, derivations=False)
        if self.cache is None or len(codons) > self.cache.capacity // 2:
            # Larger than the table could hold: hashing would cost without a chance to hit.
            return _map_codons(self.grammar, codons, lens, self.max_depth, self.max_wraps)
        return self.cache.map(codons, lens, lambda c, n: _map_codons(self.grammar, c, n, self.max_depth, self.max_wraps))


class GenomeCache:
    """Open-addressing hash table of mapping results, probed and filled with numpy.

    Keys are 64-bit hashes of (length, reduced codons); a hit is confirmed by comparing the
    stored codons, so a hash collision can only cost a miss. When the table is half full it
    is cleared (a new generation), which keeps probing short and memory bounded.
    """

    PROBES = 16

    def __init__(self, grammar, capacity):
        self.grammar = grammar
        self.capacity = 1 << max(4, int(capacity - 1).bit_length())
        self.width = 0
        self.key_dtype: type = np.int32  # widened to int64 when a batch needs it
        self.hits = self.misses = 0
        rng = np.random.default_rng(0x6EB7)
        self._weights = rng.integers(1, 2**63, size=4096, dtype=np.uint64) | np.uint64(1)
        self._clear(0, 1)

    def _clear(self, width, deriv_width):
        c = self.capacity
        self.width, self.deriv_width = width, deriv_width
        self.keys = np.zeros(c, np.uint64)
        self.codons = np.zeros((c, width), self.key_dtype)
        self.lengths = np.zeros(c, np.int64)
        self.fields = np.zeros((c, 5), np.int64)  # invalid, used, depth, nodes, mask
        self.derivs = np.full((c, deriv_width), -1, self.grammar.prod_dtype)
        self.filled = 0

    def _hash(self, red, lens):
        w = self._weights
        width = red.shape[1]
        reps = -(-(width + 1) // len(w))
        weights = np.tile(w, reps)[: width + 1]
        h = red.astype(np.uint64) @ weights[:width] if width else np.zeros(len(red), np.uint64)
        h = h + lens.astype(np.uint64) * weights[width]
        h ^= h >> np.uint64(31)
        h *= np.uint64(0x9E3779B97F4A7C15)
        h ^= h >> np.uint64(29)
        return np.where(h == 0, np.uint64(1), h)

    def map(self, codons, lens, compute):
        """Results for a batch: hits from the table, misses from ``compute(codons, lens)``."""
        red = _keys(codons, lens)
        b = len(red)
        width = red.shape[1]
        if self.key_dtype == np.int32 and b and (red.max() > 2**31 - 1 or red.min() < -(2**31)):
            self.key_dtype = np.int64
            self._clear(max(width, self.width), self.deriv_width)
        if width > self.width:
            # Wider genomes than the table holds: start a generation with room for them.
            self._clear(width, self.deriv_width)
        if width < self.width:
            red = np.pad(red, ((0, 0), (0, self.width - width)))
        h = self._hash(red, lens)
        slot, found = self._find(h)
        if found.any():
            fs = slot[found]
            same = (self.lengths[fs] == lens[found]) & np.all(self.codons[fs] == red[found], axis=1)
            found[np.flatnonzero(found)[~same]] = False
        miss = np.flatnonzero(~found)
        self.hits += int(b - miss.size)
        self.misses += int(miss.size)
        computed = compute(codons[miss], lens[miss]) if miss.size else None
        dw = max(self.deriv_width, computed.derivations.shape[1] if computed is not None else 1)
        result = BatchResult.empty(self.grammar, b, dw)
        hit = np.flatnonzero(found)
        if hit.size:
            f = self.fields[slot[hit]]
            result.invalid[hit] = f[:, 0].astype(bool)
            result.used_codons[hit], result.depth[hit], result.nodes[hit], result.behaviour_mask[hit] = f[:, 1:].T
            result.derivations[hit, : self.deriv_width] = self.derivs[slot[hit]]
        if computed is not None:
            result.put(miss, computed)
            self._insert(h[miss], red[miss], lens[miss], computed)
        return result

    def _find(self, h):
        mask = np.uint64(self.capacity - 1)
        slot = (h & mask).astype(np.int64)
        found = np.zeros(len(h), bool)
        pending = np.arange(len(h))
        for _ in range(self.PROBES):
            if not pending.size:
                break
            k = self.keys[slot[pending]]
            hit = k == h[pending]
            found[pending[hit]] = True
            go = ~hit & (k != 0)
            pending = pending[go]
            slot[pending] = (slot[pending] + 1) & (self.capacity - 1)
        return slot, found

    def _insert(self, h, red, lens, computed):
        if self.filled + len(h) > self.capacity // 2:
            self._clear(self.width, self.deriv_width)
            if len(h) > self.capacity // 2:
                return
        if computed.derivations.shape[1] > self.deriv_width:
            self._clear(self.width, computed.derivations.shape[1])
        h, first = np.unique(h, return_index=True)  # one entry per distinct genome
        red, lens = red[first], lens[first]
        slot = (h & np.uint64(self.capacity - 1)).astype(np.int64)
        todo = np.arange(len(h))
        for _ in range(self.PROBES * 4):
            if not todo.size:
                break
            free = self.keys[slot[todo]] == 0
            cand = todo[free]
            self.keys[slot[cand]] = h[cand]  # among equal slots the last write wins
            won = cand[self.keys[slot[cand]] == h[cand]]
            i = first[won]
            s = slot[won]
            self.codons[s] = red[won]
            self.lengths[s] = lens[won]
            self.fields[s] = np.stack(
                [
                    computed.invalid[i],
                    computed.used_codons[i],
                    computed.depth[i],
                    computed.nodes[i],
                    computed.behaviour_mask[i],
                ],
                axis=1,
            )
            dw = computed.derivations.shape[1]
            self.derivs[s, :dw] = computed.derivations[i]
            if dw < self.deriv_width:
                self.derivs[s, dw:] = -1
            self.filled += won.size
            placed = np.zeros(len(h), bool)
            placed[won] = True
            todo = todo[~placed[todo]]
            slot[todo] = (slot[todo] + 1) & (self.capacity - 1)
