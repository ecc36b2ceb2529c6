"""GEESE evolution: the swarm's decentralised loop of exchange and genetic steps (docs/MODEL.md §5).

One simulation step is one kernel launch on the device (tick, resolve, account, bin and the
genome exchange of :mod:`gebt.kernels.geese`, fused by ``World.set_extra``), then, only when some
agents are listed, one genetic step on the host for all of them at once, in three parts
(``Evolution._genetic_step`` only times them):

    gather  device -> arrays: their repositories (one kernel) and genomes from the pool
    plan    arrays -> arrays, pure (:func:`gebt.evolution.plan.plan_genetic_step`): truncation,
            crossover, mutation, batched mapping with its cache, selection by diversity
            (gebt.evolution.breed) -> which genome each agent adopts
    commit  arrays -> device: new genomes into the pool -> the adopted genomes' derivations ->
            one Forest -> compile -> one upload to the program store -> adopt (one kernel:
            A_prev := A, repository cleared) -> reset O/E/P (one kernel)

No Python loop runs over agents. Genomes live in a host pool and agents hold ids
(:class:`gebt.evolution.pool.GenomePool`); unreferenced genomes are reclaimed by a sweep over the ids
the device still holds. The host's random numbers come from one numpy Generator seeded by the
config seed, consumed in step order over the sorted list of breeding agents, so the same seed
repeats an evolution exactly, whatever the thread count.

Triggers: ``repository`` (paper): an agent breeds when its repository holds ``trigger``
genomes. ``geese2019`` (the 2019 code): an agent with fitness <= 0 after ``stall_steps`` (here: one that
gained nothing, no task credit, nothing carried, not left the cell it started the generation
in, since E counts that cell) adds ``stall_genomes`` random genomes and breeds; otherwise it breeds when its repository is full,
more than ``min_generation_steps`` steps have passed and it delivered nothing with its
current genome; an agent that has delivered never changes its genome.
"""

import collections
import contextlib
import math
import time

import numpy as np

from gebt.errors import GebtError
from gebt.evolution.breed import BreedParams
from gebt.evolution.breed2019 import names_2019
from gebt.evolution.plan import Gathered, PlanSettings, plan_genetic_step, random_genomes
from gebt.evolution.pool import GenomePool, row_hash
from gebt.ge.derivation import forest_from_batch
from gebt.ge.grammar import load_grammar
from gebt.ge.mapper import Mapper
from gebt.kernels import bytecode as bc

HOST_PHASES = ("exchange_bookkeeping", "ge_operators", "mapping", "compiling", "uploading")

RECORD_KEYS = ("step", "task_score", "mean_fitness", "best_fitness", "genetic_steps", "exchanges",
               "distinct_phenotypes", "mean_tree_size")


class _Clock:
    """Seconds spent per host phase, accumulated."""

    def __init__(self):
        self.seconds = collections.defaultdict(float)

    @contextlib.contextmanager
    def __call__(self, phase):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[phase] += time.perf_counter() - t0

    @contextlib.contextmanager
    def net(self, phase, less):
        """Time a block as ``phase``, less what phase ``less`` gained inside it (nested)."""
        t0, before = time.perf_counter(), self.seconds[less]
        try:
            yield
        finally:
            self.seconds[phase] += time.perf_counter() - t0 - (self.seconds[less] - before)


# Evolutions of at least this many agents size their program buffer to the programs (memory);
# smaller ones start with room to spare (no recompile of the step when trees grow).
TIGHT_PROGRAMS = 65536


class _TimedMapper:
    """A Mapper whose batch mappings count as the ``mapping`` phase."""

    def __init__(self, mapper, clock):
        self.mapper, self.clock = mapper, clock
        self.grammar = mapper.grammar

    def map_batch(self, *args, **kwargs):
        with self.clock("mapping"):
            return self.mapper.map_batch(*args, **kwargs)

    def map(self, genome):
        return self.mapper.map(genome)


class Evolution:
    """K independent evolutions (one per arena) stepped together.

    Args:
        cfg: a :class:`gebt.config.Config`
        arenas: number of arenas (default ``cfg.arenas``)
        seed: master seed (default ``cfg.seed``)
        binning: force one cell-sort implementation (tests; see :class:`gebt.sim.world.World`)
    """

    def __init__(self, cfg, arenas=None, seed=None, binning=None):
        # gebt.sim before the kernels: it sets Taichi's environment before taichi is imported.
        from gebt.bt.store import ProgramStore  # noqa: I001
        from gebt.sim.runtime import init_taichi
        from gebt.sim.world import World
        from gebt.kernels.geese import GenomeExchange

        init_taichi(cfg.arch, cfg.threads)
        self.cfg = cfg
        self.seed = cfg.seed if seed is None else int(seed)
        ge = cfg.ge
        self.grammar = load_grammar(ge.grammar)
        self.clock = _Clock()
        self.mapper = _TimedMapper(Mapper(self.grammar, ge.max_depth, ge.max_wraps), self.clock)
        # Children are almost never seen before (a few % of hits): no cache for them.
        self.child_mapper = _TimedMapper(Mapper(self.grammar, ge.max_depth, ge.max_wraps, cache_size=0), self.clock)
        self.compat = cfg.compat
        self.names_2019 = names_2019(ge.grammar, self.grammar) if cfg.compat.adoption_2019 else None
        # details_2019: PonyGE2's default mutation within the used codons (2019 code).
        self.params = BreedParams.from_config(
            cfg, mutation_within_used=ge.mutation_within_used or cfg.compat.details_2019)
        self.rng = np.random.default_rng([self.seed, 0x6E55E])
        K = int(arenas or cfg.arenas)
        per_tile = cfg.evolution_agents()
        tiles = cfg.world.tiles[0] * cfg.world.tiles[1]
        self.agents_per_arena = per_tile * tiles
        n = K * self.agents_per_arena
        # Programs packed a node apart. The code field's size is compiled into the step, and
        # a buffer that grows compiles it again (about 10 s cold). Below TIGHT_PROGRAMS agents
        # memory is cheap and that compile is not: 32 words an agent, the same size for every
        # seed of a config (its kernels come from the cache) and rarely outgrown. From there,
        # 8 words an agent to start with: the first programs' upload grows the buffer to fit
        # them (before any tick, so nothing compiles twice), and it grows again if trees grow.
        # Nothing reads an evolution's visit counts; Selector counts only BT feedback does.
        tight = n >= TIGHT_PROGRAMS
        self.store = ProgramStore(n, capacity_words=(8 if tight else 32) * n, keep_visits=False,
                                  slot_words=bc.WORDS_PER_NODE, max_fill=0.9 if tight else 0.8,
                                  keep_selectors=cfg.fitness.feedback_weight > 0)
        self.world = World(cfg, runs=range(K), phase="evolution", seed=self.seed, programs=self.store.programs,
                           binning=binning)
        self.n_agents = self.world.n_agents
        self.trigger = ge.trigger if ge.trigger is not None else max(1, self.agents_per_arena // 10)
        from gebt.kernels.geese import RULE_2019, RULE_BETR, RULE_REPOSITORY

        rule = {"repository": RULE_REPOSITORY, "geese2019": RULE_2019, "betr": RULE_BETR}[ge.trigger_rule]
        # exchange_2019: an entry per distinct (sender, genome); the agents of an arena and the
        # genomes they switch to in one generation fit (a pair beyond is counted, not kept).
        storage = cfg.compat.exchange_2019 or ge.exchange == "storage"
        self.storage_slots = self.agents_per_arena + 16 if storage else 0
        if storage and cfg.world.exchange_range > 0:
            raise GebtError("the storage exchange (ge.exchange: storage or compat.exchange_2019) stores cellmates "
                            "only: world.exchange_range must be 0")
        if ge.keep_fittest and storage:
            raise GebtError("ge.keep_fittest needs the repository exchange (ge.exchange: repository, no "
                            "compat.exchange_2019): the storage holds the own genome only when it was stored")
        if cfg.compat.exchange_2019 and rule != RULE_2019:
            raise GebtError("compat.exchange_2019 needs ge.trigger_rule: geese2019 (the 2019 triggers)")
        f = cfg.fitness
        self.geese = GenomeExchange(self.world.state, self.world.field, self.world.fitness, repo_size=self.trigger,
                                    exchange_range=cfg.world.exchange_range, storage_slots=self.storage_slots,
                                    programs=self.store.programs if f.feedback_weight > 0 else None,
                                    low_senders=not cfg.world.exact_senders)
        self.geese.configure(f.beta, f.task_weight, f.exploration_weight, f.prospective_weight, self.trigger,
                             self.seed, rule=rule, stall_steps=ge.stall_steps,
                             min_generation_steps=ge.min_generation_steps, lifetime=ge.lifetime,
                             w_feedback=f.feedback_weight,
                             w_progress=f.progress_weight)
        self.world.set_extra(self.geese)
        # Ids for the current genomes plus a quarter for repository references to older ones;
        # a sweep reclaims unreferenced genomes and the pool grows only if that is not enough.
        # Codons for 8 an id to start with: the first genomes' upload grows the flat array to
        # fit them. int16 codons halve the pool; codon values above 32767 need int32.
        dtype = np.int16 if ge.codon_max <= np.iinfo(np.int16).max else np.int32
        # details_2019 draws initial genomes with no length cap: room for them (at depth 10 the
        # shipped grammars never exceed 45 codons, so it is the cap itself that goes).
        width = max(ge.max_genome_length, 64) if cfg.compat.details_2019 else ge.max_genome_length
        room = max(1024, self.n_agents + self.n_agents // 8)  # pragma: no mutate (a starting size: it grows)
        self.pool = GenomePool(room, max_length=width, codon_dtype=dtype, words=8 * room, max_fill=0.9)
        self.plan_settings = PlanSettings(
            grammar=self.grammar, mapper=self.mapper, child_mapper=self.child_mapper, params=self.params,
            max_depth=ge.max_depth, codon_max=ge.codon_max,
            random_max_length=self.pool.max_length if cfg.compat.details_2019 else ge.max_genome_length,
            stall_genomes=ge.stall_genomes, stalls=rule != RULE_REPOSITORY,
            adoption_2019=cfg.compat.adoption_2019,
            names_2019=self.names_2019, fittest=ge.adoption == "fittest", keep_fittest=ge.keep_fittest)
        self.genetic_steps = 0
        self.history = []
        self.host_seconds = 0.0
        self.device_seconds = 0.0
        self._seed_population()

    # -- the population ----------------------------------------------------------------------

    def _random_genomes(self, n):
        return random_genomes(self.rng, self.plan_settings, n)

    def _seed_population(self):
        codons, lengths, _ = self._random_genomes(self.n_agents)
        ids, forest = self._store_genomes(codons, lengths)
        self._upload(np.arange(self.n_agents), forest, ids)
        self.geese.start(ids.astype(np.int32), self.world.step_index)

    def _store_genomes(self, codons, lengths, mapped=None):
        """Store valid genomes (``mapped``: their mapping, if the caller has it); returns their
        pool ids and their trees as a Forest."""
        if mapped is None:
            mapped = self.mapper.map_batch(codons, lengths)
        if mapped.invalid.any():
            raise AssertionError("storing an invalid genome")
        with self.clock("compiling"):
            forest, ok = forest_from_batch(mapped)
        if not ok.all():
            raise ValueError(f"grammar {self.grammar.name} derives phenotypes that are not behaviour trees")
        ids = self.pool.add(codons, lengths, mapped.used_codons, mapped.behaviour_mask, live_ids=self._live_ids,
                            pheno=row_hash(mapped.derivations, mapped.used_codons), size=forest.sizes)
        return ids, forest

    def _live_ids(self):
        """Every genome id still referenced, duplicates included (the pool's sweep marks them
        in a mask: no sort needed)."""
        per_agent = 1 + max(self.trigger, self.storage_slots)
        out = np.empty(self.n_agents * per_agent + self.world.n_items, np.int32)
        n = self.geese.live_ids(out)
        return out[:n]

    def _trees_of(self, ids):
        """The Forest of stored genomes ``ids`` (mapped again, through the cache)."""
        codons, lengths, _, _ = self.pool.get(ids)
        mapped = self.mapper.map_batch(codons, lengths)
        with self.clock("compiling"):
            forest, _ = forest_from_batch(mapped)
        return forest

    def _upload(self, agents, forest, genome_ids):
        from gebt.bt.compiler import compile_forest

        with self.clock("compiling"):
            programs = compile_forest(forest)
        with self.clock("uploading"):
            self.store.set_programs(agents, programs)
            if self.world.state.STAMPS:  # what the agents' stamps on items will name
                ids = np.asarray(genome_ids, np.int64)
                self.world.state.set_tags(np.ascontiguousarray(agents, np.int32), ids.astype(np.int32),
                                          self.pool.pheno[ids].astype(np.uint64), len(ids))

    # -- stepping ----------------------------------------------------------------------------

    def step(self):
        """One evolution step: the world's step (sensing, ticks, moves, the exchange fused in),
        then the genetic step of every agent it flagged."""
        t0 = time.perf_counter()
        self.world.step()
        n = self.geese.n_flagged[None]
        t1 = time.perf_counter()
        self.device_seconds += t1 - t0
        if n:
            self._genetic_step(n)
            self.host_seconds += time.perf_counter() - t1

    def fuse(self, extra):
        """Fuse ``extra.loops(step)`` into the world's step after the genome exchange (a
        replay's frame buffer: ``gebt.sim.replay.evolution_recorder``); it must only read the
        world, so that the evolution stays the same. Recompiles the step kernel once."""
        self.world.set_extra(self.geese, extra)

    def run(self, steps, record_every=None, progress=None):
        """Run ``steps`` evolution steps, recording every ``record_every``; returns the history rows."""
        every = int(record_every or self.cfg.record_every)
        if not self.history:
            self.record()
        for _ in range(int(steps)):
            self.step()
            if self.world.step_index % every == 0:
                self.record()
            if progress is not None:
                progress.update(1)
        return self.history

    def _genetic_step(self, n):
        """Gather (device -> arrays), plan (a pure function of the arrays and the Generator),
        commit (arrays -> device); this wrapper only times them."""
        clock = self.clock
        with clock("exchange_bookkeeping"):
            gathered = self._gather_step(n)
        with clock.net("ge_operators", less="mapping"):  # the mappers time themselves
            plan = plan_genetic_step(gathered, self.rng, self.plan_settings)
        ids, forest, adopted = self._store_plan(gathered.ids, plan)  # compiling: timed inside
        self._upload(ids, forest, adopted)  # compiling and uploading: timed inside
        with clock("exchange_bookkeeping"):
            self._adopt(ids, adopted)

    def _gather_step(self, n):
        """The listed agents, sorted, and their candidates from the device and the pool."""
        ids = np.empty(n, np.int32)
        kind = np.empty(n, np.int32)
        self.geese.flagged_list(ids, kind, n)
        order = np.argsort(ids, kind="stable")
        ids, kind = ids[order], kind[order]
        cand_id, fitness, count, valid = self._gather(ids)
        codons, lengths, used, mask = self.pool.get(np.where(valid, cand_id, 0))
        return Gathered(ids=ids, kind=kind, cand_id=cand_id, fitness=fitness, count=count, valid=valid,
                        codons=codons, lengths=lengths, used=used, mask=mask)

    def _store_plan(self, ids, plan):
        """The plan's new genomes into the pool; returns ``(ids, forest, adopted)``: the agents,
        the adopted genomes' trees (one Forest, row for row) and their pool ids."""
        adopted = plan.adopted.copy()
        forests, order = [], []
        if plan.new_rows.size:
            new_ids, forest = self._store_genomes(plan.new_codons, plan.new_lengths, plan.new_mapped)
            adopted[plan.new_rows] = new_ids
            forests.append(forest)
            order.append(plan.new_rows)
        if plan.old_rows.size:
            forests.append(self._trees_of(adopted[plan.old_rows]))
            order.append(plan.old_rows)
        from gebt.bt.tree import Forest

        forest = Forest.concat(forests).take(np.argsort(np.concatenate(order), kind="stable"))
        return ids, forest, adopted

    def _adopt(self, ids, adopted):
        """Agents ``ids`` adopt genomes ``adopted``: A_prev := A, repository cleared, O/E/P reset."""
        self.geese.adopt(ids, adopted.astype(np.int32), len(ids), self.world.step_index)
        self.world.fitness.reset(ids)
        if self.storage_slots and self.world.state.STAMPS:
            self._share_writers()
        self.genetic_steps += len(ids)

    def _gather(self, ids):
        """The breeding agents' candidates: (genome ids, fitness, multiplicity, filled) [n, M].

        Repository (docs/MODEL.md §5): the received genomes, then the agent's own genome in the
        last column, each once. 2019 storage (exchange_2019): the distinct (sender, genome)
        entries, ordered as the 2019 storage lists them (first stored first; one step's
        newcomers by sender id), with their counts; the own genome only if it was stored."""
        g, n = self.geese, len(ids)
        if self.storage_slots:
            S = self.storage_slots
            cid, cfit = np.empty((n, S), np.int32), np.empty((n, S), np.float32)
            cnt, first, sender = (np.empty((n, S), np.int32) for _ in range(3))
            cn = np.empty(n, np.int32)
            g.gather_2019(ids, n, cid, cfit, cnt, first, sender, cn)
            valid = np.arange(S)[None, :] < cn[:, None]
            cfit = np.where(valid, self._shared_fitness(cid, cfit), cfit)
            big = np.iinfo(np.int32).max
            order = np.lexsort((sender, np.where(valid, first, big)), axis=1)
            take = lambda a: np.take_along_axis(a, order, axis=1)  # noqa: E731
            return take(cid), take(cfit).astype(np.float64), take(cnt), take(valid)
        R = self.trigger
        cand_id = np.empty((n, R + 1), np.int32)
        cand_fit = np.empty((n, R + 1), np.float32)
        cand_n = np.empty(n, np.int32)
        g.gather(ids, n, cand_id, cand_fit, cand_n)
        cols = np.arange(R + 1)[None, :]
        valid = (cols < cand_n[:, None]) | (cols == R)
        return cand_id, cand_fit.astype(np.float64), valid.astype(np.int32), valid

    def _writers(self, held=None):
        """Per genome id that agents run: the highest agent index running it (sorted ids,
        writers). 2019 stores references to individuals, and an individual adopted by several
        agents is one object that each of them writes its fitness into every step, in agent
        order: the last (highest-index) agent running a genome decides what everyone sees."""
        held = self.genomes().astype(np.int64) if held is None else held
        order = np.lexsort((np.arange(len(held)), held))
        g = held[order]
        last = np.r_[g[1:] != g[:-1], True]
        return g[last], order[last]

    def _shared_fitness(self, ids, fallback):
        """The fitness 2019 shows for stored genomes ``ids`` (see :meth:`_writers`); genomes
        nobody runs keep ``fallback``."""
        gid, writer = self._writers()
        fit = self.fitness()
        pos = np.clip(np.searchsorted(gid, ids), 0, len(gid) - 1)
        found = gid[pos] == ids
        return np.where(found, fit[writer[pos]], fallback).astype(fallback.dtype)

    def _share_writers(self):
        """Stamps show the fitness of the agent that writes into the stamper's individual."""
        held = self.genomes().astype(np.int64)
        gid, writer = self._writers(held)
        self.world.state.agent_writer.from_numpy(writer[np.searchsorted(gid, held)].astype(np.int32))

    # -- records ---------------------------------------------------------------------------------

    def fitness(self):
        """Every agent's fitness A now (numpy, one value per agent)."""
        out = np.empty(self.n_agents, np.float32)
        self.geese.fitness_all(out)
        return out

    def genomes(self):
        """The pool id of the genome every agent runs now (numpy, one per agent)."""
        return self.geese.genome.to_numpy()[: self.n_agents]

    def record(self):
        """Append one history row (step, task score, weight delivered so far, mean and best
        fitness, genetic steps, exchanges, distinct phenotypes, mean tree size) and return it."""
        fit = self.fitness()
        ids = self.genomes()
        scores = self.world.scores()
        delivered = self.world.delivered()
        rec: dict = {
            "step": int(self.world.step_index),
            "task_score": float(np.mean(scores)),
            "delivered": float(np.mean(delivered)),
            "mean_fitness": float(fit.mean()),
            "best_fitness": float(fit.max()),
            "genetic_steps": int(self.genetic_steps),
            "exchanges": int(self.geese.exchanges[None]),
            "distinct_phenotypes": int(np.unique(self.pool.pheno[ids]).size),
            "mean_tree_size": float(self.pool.tree_size[ids].mean()),
        }
        if len(scores) > 1:
            rec["arena_task_scores"] = [float(s) for s in scores]
            rec["arena_delivered"] = [float(v) for v in delivered]
        self.history.append(rec)
        return rec

    # -- sampling (docs/MODEL.md §6) ---------------------------------------------------------------

    def sample(self, method=None, fraction=None):
        """Per arena, the sampled trees (canonical JSON), best first: the single best agent's
        tree (``best``) or the best ceil(f N) agents' trees (``top``), ranked by fitness A or,
        with ``sampling.rank: task``, by the weight delivered this generation (O; ties by A,
        then by agent)."""
        method = method or self.cfg.sampling.method
        fraction = self.cfg.sampling.fraction if fraction is None else fraction
        fit = self.fitness()
        task = self.world.fitness_numpy()[0] if self.cfg.sampling.rank == "task" else None
        ids = self.genomes()
        A = self.agents_per_arena
        count = 1 if method == "best" else max(1, math.ceil(fraction * A))
        out = []
        for k in range(self.world.n_arenas):
            if self.compat.sample_food_stamps:
                gids, f = self._stamped_candidates(k, ids, fit)
            else:
                agents = slice(k * A, (k + 1) * A)
                gids, f = ids[agents], fit[agents]
            keys = [np.arange(len(f)), -np.asarray(f, np.float64)]
            if task is not None:  # O first (the last key is the primary one)
                keys.append(-np.asarray(task[k * A:(k + 1) * A], np.float64))
            order = np.lexsort(keys)[:count]
            genomes = [self.pool.genome(int(gids[i])) for i in order]
            out.append({"trees": [self.mapper.map(g).tree for g in genomes], "fitness": [float(f[i]) for i in order],
                        "genomes": genomes})
        return out

    def _stamped_candidates(self, k, ids, fit):
        """sample_food_stamps: arena k's candidates as the 2019 sampling lists them
        (sf/model.py behavior_sampling_objects): the phenotypes stamped on its items (with the
        stamper's fitness then), then its agents' current ones, merged as 2019 merges its
        dicts (``{**new, **old}``: a phenotype keeps the first fitness given to it and moves to
        the front), in that order for the stable sort by fitness. Returns (genome ids, fitness)."""
        s, A, I = self.world.state, self.agents_per_arena, self.world.dims.items_per_arena
        items, agents = slice(k * I, (k + 1) * I), slice(k * A, (k + 1) * A)
        stamp_g, stamp_f = s.item_stamp_genome.to_numpy()[items], s.item_stamp_fit.to_numpy()[items]
        entries = [(int(g), float(f)) for g, f in zip(stamp_g, stamp_f) if g >= 0]
        entries += [(int(g), float(f)) for g, f in zip(ids[agents], fit[agents])]
        merged: dict = {}
        for g, f in entries:
            merged = {int(self.pool.pheno[g]): (g, f), **merged}
        gids = np.array([v[0] for v in merged.values()], np.int64)
        return gids, np.array([v[1] for v in merged.values()], np.float64)

    def bytes_per_agent(self):
        """All arrays of the evolution (device fields and host arrays) per agent."""
        return memory_bytes(self) / self.n_agents


def memory_bytes(evo):
    """Bytes of every Taichi field and host array an evolution holds."""
    import taichi as ti

    seen, total = set(), 0

    def visit(obj, depth=0):
        nonlocal total
        if id(obj) in seen or depth > 3:
            return
        seen.add(id(obj))
        if isinstance(obj, ti.Field):
            shape = obj.shape
            size = int(np.prod(shape)) if shape else 1
            total += size * _dtype_bytes(obj.dtype) * (obj.n * obj.m if hasattr(obj, "n") else 1)
            return
        if isinstance(obj, np.ndarray):
            total += obj.nbytes
            return
        if callable(getattr(obj, "nbytes", None)):
            # An object that counts itself (the program buffer: its retired fields' SNode
            # trees are destroyed, and reading their shape crashes the process).
            total += obj.nbytes()
            return
        if isinstance(obj, (list, tuple)):
            for x in obj:
                visit(x, depth + 1)
            return
        if hasattr(obj, "__dict__") and type(obj).__module__.split(".")[0] in ("gebt", "kernels"):
            for v in vars(obj).values():
                visit(v, depth + 1)

    for part in (evo.world, evo.geese, evo.store, evo.pool):
        visit(part)
    return total


def _dtype_bytes(dtype):
    import taichi as ti

    table = {ti.i8: 1, ti.u8: 1, ti.i16: 2, ti.u16: 2, ti.i32: 4, ti.u32: 4, ti.f32: 4, ti.i64: 8, ti.u64: 8, ti.f64: 8}
    return table.get(dtype, 4)
