"""The GEESE loop's host side: its clock, its byte count, the shape of its arenas, its
per-arena sampling and the 2019 exchange's stamps (gaps the mutation run found)."""

import numpy as np
import pytest
from _worlds import lone_row, place_agents

from gebt.config import config_from_dict
from gebt.evolution import geese
from gebt.evolution.geese import Evolution, memory_bytes


def _evo(*overrides, task="foraging"):
    return Evolution(config_from_dict({"task": task}, ["evolution.agents=6", *overrides]))


def test_the_clock_times_a_phase_less_what_a_nested_phase_took(monkeypatch):
    now = iter([10.0, 12.0, 13.5, 17.0])  # outer start, inner start, inner end, outer end
    monkeypatch.setattr(geese.time, "perf_counter", lambda: next(now))
    clock = geese._Clock()
    with clock.net("step", less="mapping"):
        with clock("mapping"):
            pass
    assert clock.seconds["mapping"] == 1.5
    assert clock.seconds["step"] == 7.0 - 1.5
    # Once more, the nested phase already holding time: only what it gains inside counts.
    now = iter([20.0, 21.0, 23.0, 24.0])
    with clock.net("step", less="mapping"):
        with clock("mapping"):
            pass
    assert clock.seconds["mapping"] == 1.5 + 2.0
    assert clock.seconds["step"] == 7.0 - 1.5 + 4.0 - 2.0


@pytest.mark.parametrize("agents, trigger", [(6, 1), (19, 1), (20, 2), (100, 10)])
def test_the_default_trigger_is_a_tenth_of_an_arena_s_agents_and_at_least_one(ti_cpu, agents, trigger):
    # SPEC §4: genomes collected that trigger the genetic step, agents / 10 when not set.
    e = Evolution(config_from_dict({"task": "foraging"}, [f"evolution.agents={agents}", "ge.trigger=null",
                                                          "arenas=2"]))
    assert e.agents_per_arena == agents and e.trigger == trigger


@pytest.mark.parametrize("codon_max, dtype", [(32766, np.int16), (32767, np.int16), (32768, np.int32)])
def test_codons_are_int16_while_every_value_fits(ti_cpu, codon_max, dtype):
    e = _evo(f"ge.codon_max={codon_max}")
    codons, lengths, used, mask = e.pool.get(e.genomes())  # the first genomes, read back
    assert e.pool.flat.dtype == dtype  # get() hands them out widened
    assert 0 <= codons.min() and codons.max() <= codon_max and codons.max() > 0.9 * codon_max


def test_the_progress_bar_counts_each_step_once(ti_cpu):
    class Bar:
        n = 0

        def update(self, k):
            self.n += k

    bar = Bar()
    _evo().run(7, progress=bar)
    assert bar.n == 7


def test_a_log_file_gets_a_line_each_tenth_of_the_steps():
    import io

    from gebt.experiments.protocol import StepLines

    log = io.StringIO()
    lines = StepLines(25, "evolve foraging", stream=log)
    for k in (1, 1, 3, 7, 13):  # steps come one by one or in blocks
        lines.update(k)
    said = [line.split(" after ")[0] for line in log.getvalue().splitlines()]
    assert said == ["gebt: evolve foraging: step 5/25 (20 %)", "gebt: evolve foraging: step 12/25 (48 %)",
                    "gebt: evolve foraging: step 25/25 (100 %)"]


def test_memory_bytes_counts_every_field_by_its_dtype_shape_and_components(ti_cpu):
    ti = ti_cpu
    fields = [ti.field(ti.i8, (3, 5)), ti.field(ti.u8, 7), ti.field(ti.i16, 11), ti.field(ti.u16, 13),
              ti.field(ti.i32, 17), ti.field(ti.u32, 19), ti.field(ti.f32, 23), ti.field(ti.i64, 29),
              ti.field(ti.u64, 31), ti.field(ti.f64, 37), ti.field(ti.i32, ()),
              ti.Vector.field(3, ti.f64, 4), ti.Matrix.field(2, 3, ti.i16, (2, 5))]
    host = np.zeros(41, np.int8)

    class Fake:
        world, geese, store, pool = fields[:6], fields[6:], [host], []

    # Independent: what each field holds, as numpy counts it.
    expected = sum(f.to_numpy().nbytes for f in fields) + host.nbytes
    assert memory_bytes(Fake()) == expected
    for dtype, size in ((ti.i8, 1), (ti.u8, 1), (ti.i16, 2), (ti.u16, 2), (ti.i32, 4), (ti.u32, 4),
                        (ti.f32, 4), (ti.i64, 8), (ti.u64, 8), (ti.f64, 8)):
        assert geese._dtype_bytes(dtype) == size


def test_memory_bytes_walks_gebt_objects_three_levels_deep(ti_cpu):
    ti = ti_cpu
    # Objects of gebt's own classes are walked, attribute by attribute, three levels below
    # each part; other objects are not (a SimpleNamespace here).
    import types

    Obj = type("Obj", (), {"__module__": "gebt.fake", "__init__": lambda self, **kw: self.__dict__.update(kw)})
    f1, f2, f3, f4 = ti.field(ti.i32, 5), ti.field(ti.f64, 7), ti.field(ti.i16, 11), ti.field(ti.i32, 13)
    hidden = ti.field(ti.i32, 17)
    world = Obj(a=f1, inner=Obj(b=f2, inner=Obj(c=f3, inner=Obj(d=f4))))

    f5, f6 = ti.field(ti.i32, 19), ti.field(ti.i32, 23)

    class Fake:
        geese, store, pool = [types.SimpleNamespace(x=hidden)], [[[f5]]], [[[[f6]]]]

    Fake.world = world
    # f4 and f6 lie four levels down: past the limit (lists count as levels too).
    assert memory_bytes(Fake()) == 5 * 4 + 7 * 8 + 11 * 2 + 19 * 4


def test_bytes_per_agent_shares_the_evolution_s_bytes_among_its_agents(ti_cpu):
    e = _evo("arenas=3")
    assert e.n_agents == 18
    assert e.bytes_per_agent() * 18 == pytest.approx(memory_bytes(e))
    assert 100 < e.bytes_per_agent() < memory_bytes(e)


def test_an_arena_of_non_square_tiles_has_every_tile_s_agents(ti_cpu):
    e = _evo("arenas=2", "world.tiles=[3, 1]")
    assert e.agents_per_arena == 6 * 3
    assert e.n_agents == 2 * 18 == e.world.n_agents


def _fitness(e, values):
    values = np.asarray(values, np.float32)
    e.fitness = lambda: values.copy()


def test_each_arena_samples_its_own_best_agents(ti_cpu):
    e = _evo("arenas=3")
    ids = e.genomes()
    assert len(set(e.pool.pheno[ids].tolist())) == 18  # 18 distinct random genomes
    # The fittest agent of all is in arena 1; arena 0 and 2 each have their own best.
    f = np.linspace(0.1, 0.9, 18)[::-1].copy()  # agent 0 has the most, agent 17 the least
    f[[2, 9, 14]] = [5.0, 7.0, 6.0]
    f[[3, 10, 16]] = [4.0, 6.5, 5.5]
    _fitness(e, f)
    got = e.sample("top", fraction=2 / 6)
    assert [g["fitness"] for g in got] == [pytest.approx([5.0, 4.0]), pytest.approx([7.0, 6.5]),
                                           pytest.approx([6.0, 5.5])]
    for arena, agents in enumerate(([2, 3], [9, 10], [14, 16])):
        assert got[arena]["genomes"] == [e.pool.genome(int(ids[a])) for a in agents]
    best = e.sample("best")
    assert [b["fitness"] for b in best] == [pytest.approx([5.0]), pytest.approx([7.0]), pytest.approx([6.0])]
    # A fraction below one agent still samples one tree, ceil(0.1 x 6) = 1, the arena's best
    # (the same as `best`); a fraction of the whole arena samples every agent.
    tiny = e.sample("top", fraction=0.1)
    assert [t["fitness"] for t in tiny] == [b["fitness"] for b in best]
    assert [len(t["trees"]) for t in e.sample("top", fraction=1.0)] == [6, 6, 6]


def test_stamped_sampling_reads_each_arena_s_own_items_and_agents(ti_cpu):
    e = _evo("arenas=2", "compat.sample_food_stamps=true", "sampling.fraction=0.2")
    s, I, A = e.world.state, e.world.dims.items_per_arena, e.agents_per_arena
    ids = e.genomes()
    _fitness(e, np.r_[np.full(A, 1.0), np.full(A, 2.0)])
    # A stamp on an item of arena 1 at fitness 9, one on an item of arena 0 at fitness 4.
    g = s.item_stamp_genome.to_numpy()
    f = s.item_stamp_fit.to_numpy()
    g[:], f[:] = -1, 50.0  # unstamped items (-1): whatever fitness they hold is not read
    g[I + 1], f[I + 1] = int(ids[A + 2]), 9.0
    g[0], f[0] = int(ids[4]), 4.0
    s.item_stamp_genome.from_numpy(g)
    s.item_stamp_fit.from_numpy(f)
    a0, a1 = e.sample("top")  # ceil(0.2 x 6) = 2 best
    assert a0["fitness"] == [4.0, 1.0] and a0["genomes"][0] == e.pool.genome(int(ids[4]))
    assert a1["fitness"] == [9.0, 2.0] and a1["genomes"][0] == e.pool.genome(int(ids[A + 2]))
    # The runner-up is the arena's own last agent: 2019 merges each newer entry in front
    # ({**new, **old}), and the stable sort keeps that order among equal fitness.
    assert a0["genomes"][1] == e.pool.genome(int(ids[A - 1]))
    assert a1["genomes"][1] == e.pool.genome(int(ids[2 * A - 1]))
    # Pool id 0 is a genome like any other.
    zero = int(np.flatnonzero(ids == 0)[0]) if (ids == 0).any() else None
    assert zero is not None and zero < A  # the first genomes stored are arena 0's
    g[1], f[1] = 0, 6.0
    s.item_stamp_genome.from_numpy(g)
    s.item_stamp_fit.from_numpy(f)
    a0, _ = e.sample("top")
    assert a0["fitness"] == [6.0, 4.0] and a0["genomes"][0] == e.pool.genome(0)
    # The pool keeps what the stamps reference: every stamped item's genome is a live id, once
    # for each stamp, after the agents' own genomes and their repositories' entries.
    repo_n = e.geese.repo_n.to_numpy()[: e.n_agents]
    repo = e.geese.repo_id.to_numpy()[: e.n_agents]
    stamps = sorted(int(x) for x in g if x >= 0)
    want = sorted(ids.tolist() + [int(repo[a, r]) for a in range(e.n_agents) for r in range(repo_n[a])] + stamps)
    assert len(stamps) == 3 and sorted(e._live_ids().tolist()) == want


def test_an_adoption_under_the_2019_exchange_passes_the_writer_to_the_stamps(ti_cpu):
    # 2019 stamps show the fitness of whoever writes into the stamper's individual: when agents
    # adopt a genome others run, the highest-index runner becomes every runner's writer.
    e = Evolution(config_from_dict({"task": "foraging"}, ["preset=geese2019", "arenas=1", "evolution.agents=10",
                                                           "compat.sample_food_stamps=true",
                                                           "compat.exchange_2019=true"]))
    assert e.storage_slots and e.world.state.STAMPS
    ids = e.genomes()
    e._share_writers()
    assert e.world.state.agent_writer.to_numpy()[:10].tolist() == list(range(10))
    e._adopt(np.array([1, 7], np.int32), np.array([ids[4], ids[4]]))
    writers = e.world.state.agent_writer.to_numpy()[:10].tolist()
    assert writers == [0, 7, 2, 3, 7, 5, 6, 7, 8, 9]


def test_a_phenotype_hash_does_not_depend_on_the_array_width():
    # A genetic step's derivations are as wide as its longest child: the same tree stored in
    # two steps must get the same hash (distinct_phenotypes, 2019 stamps and sampling).
    from gebt.evolution.pool import row_hash

    rng = np.random.default_rng(5)
    rows = rng.integers(0, 40, size=(20, 30))
    lengths = rng.integers(1, 31, size=20)
    narrow = np.where(np.arange(30)[None, :] < lengths[:, None], rows, -1)
    wide = np.pad(narrow, ((0, 0), (0, 5000)), constant_values=-1)
    assert np.array_equal(row_hash(narrow, lengths), row_hash(wide, lengths))
    assert np.array_equal(row_hash(narrow, lengths), row_hash(narrow[:, :30], lengths))
    # and different rows (or lengths) still differ
    assert np.unique(row_hash(narrow, lengths)).size == 20
    assert row_hash(rows[:1], [5])[0] != row_hash(rows[:1], [6])[0]


def test_small_evolutions_start_with_room_and_large_ones_fit_their_programs(ti_cpu, monkeypatch):
    # Below TIGHT_PROGRAMS agents the program buffer is 32 words an agent whatever the seed
    # (one kernel size per config, rarely outgrown); from there it is sized to the first
    # programs, filled to 0.9 (memory at 1e6 agents).
    from gebt.bt.store import bucket_words
    from gebt.evolution import geese

    small = [Evolution(config_from_dict({"task": "foraging"}, ["arenas=2", f"seed={s}"])).store for s in (1, 2)]
    assert {st.capacity_words for st in small} == {bucket_words(32 * 200)}
    # room after every compaction: the store grows once live programs pass 0.8 of it
    assert {st.max_fill for st in small} == {0.8}
    monkeypatch.setattr(geese, "TIGHT_PROGRAMS", 201)  # one agent short: still room
    assert Evolution(config_from_dict({"task": "foraging"}, ["arenas=2", "seed=1"])).store.max_fill == 0.8
    monkeypatch.setattr(geese, "TIGHT_PROGRAMS", 200)  # from exactly that many agents: tight
    e = Evolution(config_from_dict({"task": "foraging"}, ["arenas=2", "seed=1"]))
    st = e.store
    assert e.n_agents == 200 and st.max_fill == 0.9 and st.slot_words == 2
    # The smallest recurring size (tests/test_store.py) for programs at 0.9 fill, not 32 words an agent.
    assert st.capacity_words == bucket_words(int(st.live_words / 0.9)) < bucket_words(32 * 200)
    assert st.live_words <= 0.9 * st.capacity_words + 1


def test_sampling_by_task_takes_the_agents_that_delivered_most(ti_cpu):
    # sampling.rank: task ranks an arena's agents by O (ties by A, then by agent); the
    # default ranks by A alone. Arena 0: agents 1 and 4 delivered 3; 4 is fitter. Arena 1:
    # nobody delivered, so A decides, as by default.
    from gebt.errors import GebtError

    e = _evo("arenas=2", "sampling.rank=task")
    ids = e.genomes()
    A = np.array([9.0, 1.0, 8.0, 7.0, 2.0, 6.0, 1.0, 5.0, 4.0, 3.0, 2.0, 6.5])
    _fitness(e, A)
    O = np.zeros(12, np.float32)
    O[[1, 4, 5]] = [3.0, 3.0, 1.0]
    e.world.fitness.task.from_numpy(O)
    a0, a1 = e.sample("top", fraction=0.5)  # 3 of 6 an arena
    assert a0["genomes"] == [e.pool.genome(int(ids[a])) for a in (4, 1, 5)]
    assert a0["fitness"] == pytest.approx([2.0, 1.0, 6.0])  # what is reported is still A
    assert a1["genomes"] == [e.pool.genome(int(ids[a])) for a in (11, 7, 8)]
    by_fitness = _evo("arenas=2")
    _fitness(by_fitness, A)
    by_fitness.world.fitness.task.from_numpy(O)
    assert by_fitness.sample("top", fraction=0.5)[0]["fitness"] == pytest.approx([9.0, 8.0, 7.0])
    with pytest.raises(GebtError, match="sampling.rank 'task'"):
        config_from_dict({"task": "foraging"}, ["sampling.rank=task", "compat.sample_food_stamps=true"])



def test_the_host_s_sender_key_is_the_device_s_in_a_second_arena(ti_cpu):
    # Arenas of at most 32767 agents hold senders by their index in the arena, int16; the host's
    # twin must give the same key for senders of arena 1 (one arena alone could not tell it
    # from the agent number: a kernels.geese survivor returned agent numbers).
    e = Evolution(config_from_dict({"task": "foraging"}, ["arenas=2", "evolution.agents=10",
                                                          "ge.min_generation_steps=1000"]))
    g = e.geese
    g.start(e.genomes(), 0)
    place_agents(e, np.vstack([lone_row(), lone_row(together=[0, 1, 2])]))  # 10, 11 and 12 meet
    g.exchange(1)
    held = g.repo_sender.to_numpy()[10, :2]
    key = g.sender_code([11, 12])
    assert g.SENDER_LOCAL and key.dtype == held.dtype == np.int16
    assert sorted(held.tolist()) == sorted(key.tolist()) == [1, 2]

def test_a_gathered_repository_marks_its_filled_slots_and_the_own_genome(ti_cpu):
    # Agents 0, 1 and 2 share a cell, the rest are alone; one exchange fills two of agent 0's
    # ten repository slots and none of agent 3's. The gather marks exactly those, and the last
    # column (the agent's own genome) always.
    e = Evolution(config_from_dict({"task": "foraging"}, ["arenas=1", "evolution.agents=10",
                                                          "ge.min_generation_steps=1000"]))
    g = e.geese
    genome = e.genomes().copy()
    g.start(genome, 0)
    place_agents(e, lone_row(together=[0, 1, 2]))
    g.exchange(1)
    ids, fit, valid, mask = e._gather(np.array([0, 3], np.int32))
    assert e.trigger == 10 and ids.shape == (2, 11)
    assert valid.tolist() == [[1, 1] + [0] * 8 + [1], [0] * 10 + [1]]
    assert (ids[valid == 0] < 0).all()  # an unfilled slot names no pool id (ids are >= 0)
    # The host's twin of the device's sender key names the senders the exchange wrote.
    assert sorted(g.repo_sender.to_numpy()[0, :2].tolist()) == sorted(g.sender_code([1, 2]).tolist())
    assert sorted(ids[0, :2]) == sorted(genome[[1, 2]]) and ids[:, 10].tolist() == genome[[0, 3]].tolist()
    # The live ids the pool's sweep keeps: every agent's genome and every repository entry.
    held = [*genome, *genome[[1, 2]], *genome[[0, 2]], *genome[[0, 1]]]
    assert sorted(e._live_ids().tolist()) == sorted(int(x) for x in held)


@pytest.mark.parametrize("row", [-1, 1])
def test_a_neighbour_replaced_within_the_exchange_range_is_received(ti_cpu, row):
    # exchange_range 1: agent 0's neighbour one row below (or above) is agent 1 in the first
    # exchange and agent 2 in the second (same count around agent 0, another agent): agent 0
    # receives both, the cached neighbourhood notwithstanding.
    e = Evolution(config_from_dict({"task": "foraging"}, ["arenas=1", "evolution.agents=10",
                                                          "ge.min_generation_steps=1000",
                                                          "world.exchange_range=1"]))
    g = e.geese
    genome = e.genomes().copy()
    g.start(genome, 0)

    def place(near):
        xy = lone_row()
        xy[0] = (5.0, 5.0)
        xy[near] = (5.0, 5.0 + 10.0 * row)
        place_agents(e, xy)

    place(1)
    g.exchange(0)
    place(2)
    g.exchange(1)
    ids, fit, valid, mask = e._gather(np.array([0], np.int32))
    assert sorted(ids[0][valid[0].astype(bool)][:-1].tolist()) == sorted(genome[[1, 2]].tolist())
