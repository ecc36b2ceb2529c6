"""The program store: allocation, batched replacement, compaction, growth."""

import numpy as np
import pytest

from gebt.bt.compiler import compile_many, compile_tree
from gebt.bt.store import SLOT_WORDS, ProgramStore, bucket_words
from gebt.bt.tree import random_forest
from gebt.errors import InternalError
from gebt.kernels import bytecode as bc


def forest(seed, n, **kw):
    return random_forest(np.random.default_rng(seed), n, **kw)


def check_contents(store, expected):
    """Every agent's program on the device is the expected one (None: no program)."""
    agents = [a for a, p in expected.items() if p is not None]
    got = store.read(agents)
    for a, g in zip(agents, got):
        np.testing.assert_array_equal(g, expected[a])
    p = store.programs
    length = p.length.to_numpy()
    offset = p.offset.to_numpy()
    for a, prog in expected.items():
        assert length[a] == (0 if prog is None else len(prog) // 2)
        if prog is not None:
            assert offset[a] == store.offset[a] and offset[a] % store.slot_words == 0
    # live slots never overlap
    live = np.flatnonzero(store.length > 0)
    order = live[np.argsort(store.offset[live])]
    ends = store.offset[order] + store.slot[order]
    assert (store.offset[order][1:] >= ends[:-1]).all() and (ends <= store.top).all()
    assert (store.slot[live] >= 2 * store.length[live]).all()


def test_initial_upload_and_readback(ti_cpu):
    f = forest(1, 300)
    code, offsets, lengths = compile_many(f)
    store = ProgramStore(300)
    store.set_programs(np.arange(300), (code, offsets, lengths))
    expected = {a: code[offsets[a]:offsets[a] + 2 * lengths[a]] for a in range(300)}
    check_contents(store, expected)
    assert store.stats["uploads"] == 1 and store.stats["uploaded_words"] == 2 * lengths.sum()
    assert (store.programs.status.to_numpy() == bc.INVALID).all()
    assert (store.programs.running_leaf.to_numpy() == bc.NO_LEAF).all()


def test_replacing_k_agents_is_one_upload_of_their_words(ti_cpu):
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import HashLeaves

    n = 400
    f = forest(2, n)
    store = ProgramStore(n, capacity_words=40 * n * 2)
    store.set_programs(np.arange(n), f)
    programs = compile_many(f)
    expected = {a: programs[0][programs[1][a]:programs[1][a] + 2 * programs[2][a]] for a in range(n)}
    interp = Interpreter(store.programs, HashLeaves(seed=1, p_success=0.4, p_running=0.3))
    interp.tick(0)
    status_before = store.programs.status.to_numpy()
    running_before = store.programs.running_leaf.to_numpy()
    assert (running_before >= 0).any()

    rng = np.random.default_rng(3)
    agents = rng.choice(n, 37, replace=False)
    new = [compile_tree(t) for t in forest(4, 37).trees()]
    offset_before = store.offset.copy()
    slot_before = store.slot.copy()
    top_before = store.top
    stats = dict(store.stats)
    store.set_programs(agents, new)
    for a, prog in zip(agents, new):
        expected[a] = prog
    check_contents(store, expected)
    # one launch, exactly the new words
    assert store.stats["uploads"] == stats["uploads"] + 1
    assert store.stats["uploaded_words"] - stats["uploaded_words"] == sum(len(p) for p in new)
    assert store.stats["compactions"] == stats["compactions"]
    # programs that fit their slot stayed in place, the others moved to fresh slots
    fits = np.array([len(p) for p in new]) <= slot_before[agents]
    assert (store.offset[agents[fits]] == offset_before[agents[fits]]).all()
    assert (store.offset[agents[~fits]] >= top_before).all()
    assert fits.any() and (~fits).any()
    # replaced agents start afresh, the others keep their tick state
    others = np.setdiff1d(np.arange(n), agents)
    st = store.programs.status.to_numpy()
    rl = store.programs.running_leaf.to_numpy()
    assert (st[agents] == bc.INVALID).all() and (rl[agents] == bc.NO_LEAF).all()
    np.testing.assert_array_equal(st[others], status_before[others])
    np.testing.assert_array_equal(rl[others], running_before[others])


def _bucket_sizes(limit):
    """Every size m x 2^k (m in 8..15) up to ``limit``, and 1..7."""
    out = set(range(1, 8))
    for k in range(40):
        out |= {m << k for m in range(8, 16)}
    return sorted(x for x in out if x <= limit)


def test_capacities_are_the_next_size_of_the_form_m_times_a_power_of_two():
    sizes = _bucket_sizes(1 << 22)
    import bisect

    for w in [*range(8, 3000), 12345, 65537, 1_000_003, (1 << 21) + 1]:
        want = sizes[bisect.bisect_left(sizes, w)]  # the smallest such size >= w
        assert bucket_words(w) == want, w
        assert want <= w * 9 // 8 + 1  # at most an eighth more
    assert bucket_words(3) == 8  # never below 8 words


@pytest.mark.parametrize("slot_words", [SLOT_WORDS, bc.WORDS_PER_NODE])
def test_compaction_and_growth_keep_programs_and_state(ti_cpu, slot_words):
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import HashLeaves

    n = 200
    store = ProgramStore(n, capacity_words=200 * 48, slot_words=slot_words)
    assert store.capacity_words in _bucket_sizes(1 << 20)
    f = forest(5, n, node_range=(1, 20))
    store.set_programs(np.arange(n), f)
    progs = compile_many(f)
    expected = {a: progs[0][progs[1][a]:progs[1][a] + 2 * progs[2][a]] for a in range(n)}
    interp = Interpreter(store.programs, HashLeaves(seed=2, p_success=0.4, p_running=0.3))
    rng = np.random.default_rng(6)
    compactions = growths = 0
    for round_ in range(12):
        agents = rng.choice(n, 40, replace=False)
        big = forest(100 + round_, 40, node_range=(20, 40))  # larger programs: they move
        interp.tick(round_)
        state = (store.programs.status.to_numpy(), store.programs.running_leaf.to_numpy())
        before = dict(store.stats)
        store.set_programs(agents, big)
        new = compile_many(big)
        for j, a in enumerate(agents):
            expected[a] = new[0][new[1][j]:new[1][j] + 2 * new[2][j]]
        check_contents(store, expected)
        others = np.setdiff1d(np.arange(n), agents)
        np.testing.assert_array_equal(store.programs.status.to_numpy()[others], state[0][others])
        np.testing.assert_array_equal(store.programs.running_leaf.to_numpy()[others], state[1][others])
        compactions += store.stats["compactions"] - before["compactions"]
        growths += store.stats["growths"] - before["growths"]
        assert store.top <= store.capacity_words and store.capacity_words in _bucket_sizes(1 << 20)
    assert compactions >= 2 and growths >= 1
    store.compact()
    assert store.fragmentation < 0.25  # only slot rounding is left
    assert store.garbage_words == int((store.slot - 2 * store.length).sum())
    if slot_words == bc.WORDS_PER_NODE:  # packed a node apart: no rounding at all
        assert store.garbage_words == 0 and (store.slot == 2 * store.length).all()
    check_contents(store, expected)
    # ticking after growth (a new code field) gives the same as a fresh store
    fresh = ProgramStore(n)
    agents = np.arange(n)
    fresh.set_programs(agents, [expected[a] for a in agents])
    store.programs.reset_state()
    i1 = Interpreter(store.programs, HashLeaves(seed=7, p_success=0.4, p_running=0.3))
    i2 = Interpreter(fresh.programs, HashLeaves(seed=7, p_success=0.4, p_running=0.3))
    for t in range(4):
        i1.tick(t)
        i2.tick(t)
    np.testing.assert_array_equal(store.programs.status.to_numpy(), fresh.programs.status.to_numpy())
    np.testing.assert_array_equal(store.programs.running_leaf.to_numpy(),
                                  fresh.programs.running_leaf.to_numpy())


def test_amortised_cost(ti_cpu):
    """Many small replacements: compaction work stays within a constant factor of the
    words written by set_programs."""
    n = 500
    store = ProgramStore(n, capacity_words=n * 48)
    store.set_programs(np.arange(n), forest(7, n, node_range=(5, 20)))
    rng = np.random.default_rng(8)
    for r in range(60):
        agents = rng.choice(n, 10, replace=False)
        store.set_programs(agents, forest(200 + r, 10, node_range=(5, 40)))
    s = store.stats
    assert s["uploads"] == 61 and s["compactions"] >= 1
    assert s["compacted_words"] <= 6 * s["uploaded_words"]


def test_clear_and_errors(ti_cpu):
    store = ProgramStore(10)
    f = forest(9, 10)
    store.set_programs(np.arange(10), f)
    store.clear([2, 5])
    assert store.programs.length.to_numpy()[[2, 5]].tolist() == [0, 0]
    assert store.length[[2, 5]].tolist() == [0, 0]
    with pytest.raises(InternalError, match="twice"):
        store.set_programs([1, 1], f.take([0, 1]))
    with pytest.raises(InternalError, match="0..9"):
        store.set_programs([10], f.take([0]))
    with pytest.raises(InternalError, match="2 programs for 1 agents"):
        store.set_programs([3], f.take([0, 1]))
    with pytest.raises(InternalError, match="odd"):
        store.set_programs([3], [np.zeros(3, np.int32)])
    with pytest.raises(InternalError, match="multiple of 2"):
        ProgramStore(10, slot_words=3)


def test_replacing_programs_compiles_nothing(ti_cpu):
    """Programs are data: after the first round, set_programs and ticks compile no kernel."""
    from gebt.kernels.interpreter import Interpreter, ProgramBuffer
    from gebt.kernels.scripted import HashLeaves

    def compiled():
        try:
            kernels = (ProgramBuffer._upload, ProgramBuffer._download, Interpreter._tick)
            return sum(len(k._primal.compiled_kernels) for k in kernels)
        except AttributeError:  # pragma: no cover - Taichi internals moved
            pytest.skip("Taichi's kernel cache is not where this test looks")

    n = 3000
    store = ProgramStore(n, capacity_words=n * 200)
    interp = Interpreter(store.programs, HashLeaves(seed=4), serial_below=0)
    store.set_programs(np.arange(n), forest(20, n))
    interp.tick(0)
    before = compiled()
    assert before >= 2  # the upload and tick kernels are in the cache looked at
    rng = np.random.default_rng(21)
    for r in range(5):
        store.set_programs(rng.choice(n, 100 + 50 * r, replace=False), forest(30 + r, 100 + 50 * r))
        interp.tick(r + 1)
    assert store.stats["growths"] == 0
    assert compiled() == before


def test_memory_is_counted_without_touching_retired_fields(ti_cpu):
    # A grown program buffer keeps its old fields alive (kernel-cache safety) but their SNode
    # trees are destroyed: reading one's shape crashed `gebt run` (memory_bytes) with a
    # segmentation fault. The count must come from the buffer itself.
    import taichi as ti

    from gebt.config import config_from_dict
    from gebt.evolution.geese import Evolution, memory_bytes

    class Dead(ti.Field):
        def __init__(self):
            pass

        @property
        def shape(self):
            raise AssertionError("a retired field was read")

    e = Evolution(config_from_dict({"task": "foraging"}, ["evolution.agents=8"]))
    buf = e.store.programs
    buf._retired.append(Dead())
    # An evolution without BT feedback keeps no visit or Selector counts: an agent's offset
    # (int32), length and running leaf (int16), status (int8), the counts' two 1-entry int32
    # stubs, the 1 x 1 Parallel stubs.
    assert not buf.keep_visits and not buf.keep_selectors
    assert buf.nbytes() == 4 * buf.capacity_words + (4 + 2 + 2 + 1) * e.n_agents + 2 * 4 + 2 * 4
    assert (buf.length.dtype, buf.running_leaf.dtype, buf.status.dtype) == (ti.i16, ti.i16, ti.i8)
    assert memory_bytes(e) > buf.nbytes()
