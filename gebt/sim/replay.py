"""Replay recording: frames of one arena of a :class:`gebt.sim.world.World`, recorded while it steps.

Recording (:class:`Recorder`) is fused into the world's own step kernel
(``World.set_extra`` with a :class:`gebt.kernels.frames.FrameBuffer`): every ``every`` steps
the step's launch also packs the arena's agent and item positions, what each agent carries,
and the arena's task score into a frame slot on the device; the host copies the buffer back
once per ``capacity`` frames. A replay therefore costs no extra kernel launch per step and
one device-to-host copy per few hundred frames (``measure_overhead`` times it; see
``gebt bench replay``). Recording only reads the world: a recorded run is the same run.

A :class:`Replay` is plain numpy data (frames, the static layout, the codes' meaning);
:mod:`gebt.analysis.replay` draws it (GIF, MP4, or live in Taichi's GUI) without the
simulator.

An evolving swarm is recorded the same way (:func:`evolution_recorder`, ``gebt replay
--evolution``): the buffer is fused after the genome exchange and the recorder steps the
evolution, genetic steps included.

Typical use (what ``gebt replay`` does)::

    world, buffer = replay_world(cfg, [run], seed)   # or any World: Recorder(world) fuses one in
    world.set_trees(trees)
    replay = Recorder(world, every=25, buffer=buffer).record(steps, title="...")
    gebt.analysis.replay.render(replay, "replay.gif")
"""

import time

import numpy as np

from gebt.errors import GebtError, InternalError

DEFAULT_EVERY = 25  # steps per frame: 201 frames (10 s at 20 fps) for a 5000-step test run
MAX_BUFFER_VALUES = 1 << 21  # device frame buffer size bound (frames x (agents + items))


class Replay:
    """Recorded frames of one arena, and what is needed to draw them (all numpy).

    Attributes:
        steps: ``[F]`` step count of each frame (0 is the placed world)
        agent_xy: ``[F, A, 2]`` float32 agent positions
        agent_code: ``[F, A]`` int8, ``gebt.kernels.frames.AGENT_*`` (what the agent carries)
        item_xy: ``[F, I, 2]`` float32 item positions (a carried item is at its carrier)
        item_code: ``[F, I]`` int8, ``gebt.kernels.frames.ITEM_*`` bits
        score: ``[F]`` float64 task score, percent (the same formula as ``World.scores``)
        item_food: ``[I]`` bool, food (else debris); item_weight: ``[I]``
        agent_tree: ``[A]`` which tree each agent runs (index into the trees dealt out)
        n_trees: how many trees were dealt out
        statics: list of ``(kind, x, y, r)`` with kind ``hub``, ``site``, ``obstacle`` or ``trap``
        bounds: ``(x_min, x_max, y_min, y_max)``
        boundary: the maintenance drop boundary (radius around each hub), or None when the
            world has no debris (it means nothing there)
        agent_radius, capacity: agent radius and carrying capacity (heavy items are drawn larger)
        title: a caption for the frames
        agent_states, item_bits: what the codes mean, so that drawing needs no simulator: the
            name of each agent state code (``agent_states[code]``) and the item state bits by
            name (``gebt.kernels.frames.AGENT_STATES``, ``ITEM_BITS``)
    """

    def __init__(self, **kw):
        from gebt.kernels import frames as fr

        self.agent_states = fr.AGENT_STATES
        self.item_bits = dict(fr.ITEM_BITS)
        self.__dict__.update(kw)

    @property
    def n_frames(self):
        return len(self.steps)



def default_capacity(world):
    d = world.dims
    return max(1, min(256, MAX_BUFFER_VALUES // max(d.agents_per_arena + d.items_per_arena, 1)))


def attach_buffer(world, capacity=None, fuse=None):
    """Fuse a new :class:`gebt.kernels.frames.FrameBuffer` into ``world``'s step (recording off
    until a :class:`Recorder` turns it on) through ``fuse`` (default ``world.set_extra``);
    returns it. The step kernel is compiled anew once."""
    from gebt.kernels.frames import FrameBuffer

    buf = FrameBuffer(world.state, world.fitness, int(capacity or default_capacity(world)))
    buf.configure(0, 0)
    (world.set_extra if fuse is None else fuse)(buf)
    return buf


def evolution_recorder(evo, arena=0, every=DEFAULT_EVERY, capacity=None, progress=None):
    """A :class:`Recorder` of arena ``arena`` of an evolving swarm (a fresh
    ``gebt.evolution.geese.Evolution``): the frame buffer is fused into its step after the
    genome exchange, and the recorder steps it with ``Evolution.run`` (history rows, genetic
    steps and ``progress`` as in a plain evolution). Recording only reads the world, so the
    evolution is the one ``gebt run`` makes with the same config."""
    buf = attach_buffer(evo.world, capacity, fuse=evo.fuse)
    return Recorder(evo.world, arena=arena, every=every, buffer=buf, advance=lambda n: evo.run(n, progress=progress))


_WORLDS = None  # a gebt.sim.runtime.WorldCache of worlds with a frame buffer, made on first use
_KEEP_WORLDS = 2


def replay_world(cfg, runs, seed=None, parallel_slots=0):
    """A test-phase world of run indices ``runs`` with a frame buffer fused into its step,
    freshly placed: ``(world, buffer)``. Like ``gebt.sim.simulate.world_for_runs``, a world of the
    same shape from an earlier call in this process is reseeded and reused (no compilation)."""
    global _WORLDS
    if _WORLDS is None:
        from gebt.sim.runtime import WorldCache

        _WORLDS = WorldCache(_KEEP_WORLDS, attach=attach_buffer)
    return _WORLDS.get(cfg, runs, seed, parallel_slots)


class Recorder:
    """Record one arena of ``world`` every ``every`` steps while it runs.

    Args:
        world: a built :class:`gebt.sim.world.World` (its step kernel gets the recording fused in:
            the first step after this recompiles it once, or loads it from Taichi's cache)
        arena: which arena (index into the world's runs)
        every: steps per frame (>= 1)
        capacity: frames held on the device between copies (default: up to 256, fewer for
            big arenas, ``MAX_BUFFER_VALUES``)
        agent_tree: which tree each of the arena's agents runs (for colouring by tree;
            default: every agent runs tree 0), and ``n_trees``
        buffer: the :class:`gebt.kernels.frames.FrameBuffer` already fused into ``world``'s step
            (:func:`attach_buffer`, :func:`replay_world`, :func:`evolution_recorder`); default:
            fuse a new one in
        advance: what makes ``n`` steps (default ``world.step``; an evolving swarm's
            ``Evolution.run``, whose genetic steps come between the world's steps)

    ``agent_states`` and ``item_bits`` say what the frames' codes mean (as on :class:`Replay`).
    """

    def __init__(self, world, *, arena=0, every=DEFAULT_EVERY, capacity=None, agent_tree=None, n_trees=1, buffer=None,
                 advance=None):
        if not 0 <= int(arena) < world.n_arenas:
            raise InternalError(f"arena {arena} is not in this world (it has {world.n_arenas})")
        if int(every) < 1:
            raise GebtError("the frame interval (--every) must be at least 1 step")
        self.world = world
        self.advance = world.step if advance is None else advance
        self.arena = int(arena)
        self.every = int(every)
        d = world.dims
        self.A, self.I = d.agents_per_arena, d.items_per_arena
        if buffer is None:
            buffer = attach_buffer(world, capacity)
        self.buffer = buffer
        self.buffer.configure(0, self.arena)
        self.copies = 0  # device-to-host copies of the frame buffer (three to_numpy calls each)
        self.agent_tree = np.zeros(self.A, np.int64) if agent_tree is None else np.asarray(agent_tree, np.int64)
        self.n_trees = int(n_trees)
        from gebt.kernels import frames as fr

        self.agent_states = fr.AGENT_STATES
        self.item_bits = dict(fr.ITEM_BITS)
        self._static = None

    @property
    def capacity(self):
        return self.buffer.capacity

    def _slot(self, n):
        return (n // self.every) % self.capacity

    def _copy(self, counts):
        """Frames for step counts ``counts`` (all in the buffer now) as numpy arrays."""
        from gebt.kernels.frames import COL_STEP

        pos = self.buffer.pos.to_numpy()
        codes = self.buffer.codes.to_numpy()
        score = self.buffer.score.to_numpy()
        self.copies += 1
        slots = np.array([self._slot(n) for n in counts], np.int64)
        A, I = self.A, self.I
        got = codes[slots, A + I + COL_STEP]
        if not np.array_equal(got, np.asarray(counts)):  # a frame was overwritten or never written
            raise RuntimeError(f"internal: frame buffer holds steps {got.tolist()}, expected {list(counts)}")
        return {"steps": np.asarray(counts, np.int64), "agent_xy": pos[slots, :A], "item_xy": pos[slots, A:A + I],
                "agent_code": codes[slots, :A].astype(np.int8), "item_code": codes[slots, A:A + I].astype(np.int8),
                "score_fx": score[slots].astype(np.float64)}

    def _record_now(self, counts):
        """Pack the world as it is now into the slot of step count ``counts[-1]`` and copy."""
        n = self.world.step_index
        self.buffer.record(self._slot(n), self.arena, n)
        return self._copy(counts + [n])

    def chunks(self, steps):
        """Step the world ``steps`` steps; yield frame chunks (dicts of arrays, see ``_copy``)
        as the buffer fills: the world as it is now, every ``every``-th step count, and the
        last step."""
        world, every, cap = self.world, self.every, self.capacity
        steps = int(steps)
        if steps < 0:
            raise GebtError("steps must be non-negative")
        start = world.step_index
        end = start + steps
        self.buffer.configure(0, self.arena)
        yield self._record_now([])
        self.buffer.configure(every, self.arena)
        n = start
        try:
            while n < end:
                first = (n // every + 1) * every  # the next frame's step count
                if first > end:  # no more frames at multiples of `every`: step to the end
                    self.advance(end - n)
                    n = end
                    break
                last = min(first + (cap - 1) * every, (end // every) * every)
                self.advance(last - n)
                n = last
                yield self._copy(list(range(first, last + 1, every)))
            if n != start and n % every != 0:  # the last step is no multiple of `every`
                self.buffer.configure(0, self.arena)
                yield self._record_now([])
        finally:
            self.buffer.configure(0, self.arena)

    def static(self):
        """The layout and the items' fixed properties (read once)."""
        if self._static is None:
            from gebt.kernels import bytecode as bc

            w = self.world
            L = w.layout
            kinds = {bc.OBJ_HUB: "hub", bc.OBJ_SITES: "site", bc.OBJ_OBSTACLES: "obstacle"}
            statics = [(kinds[int(t)], float(x), float(y), float(r))
                       for t, x, y, r in zip(L.static_type, L.static_x, L.static_y, L.static_r)]
            statics += [("trap", float(x), float(y), float(r)) for x, y, r in zip(L.trap_x, L.trap_y, L.trap_r)]
            s = w.state
            sl = slice(self.arena * self.I, (self.arena + 1) * self.I)
            food = s.item_type.to_numpy()[sl] == bc.OBJ_FOOD if self.I else np.zeros(0, bool)
            weight = s.item_weight.to_numpy()[sl] if self.I else np.zeros(0, np.float32)
            total = float(s.arena_total_fx.to_numpy()[self.arena])
            has_debris = bool(np.any(~food)) or any(g.type == "debris" for g in L.items)
            cfg = w.cfg
            self._static = dict(statics=statics, bounds=(L.x_min, L.x_max, L.y_min, L.y_max),
                                boundary=float(cfg.world.boundary) if has_debris else None, item_food=food,
                                item_weight=weight, agent_radius=float(cfg.agents.radius),
                                capacity=float(cfg.agents.capacity), total_fx=total)
        return self._static

    def score_percent(self, score_fx):
        """Fixed-point weight in goal -> percent, exactly as ``Fitness.scores`` computes it."""
        total = self.static()["total_fx"]
        return np.where(total > 0, 100.0 * np.asarray(score_fx, np.float64) / max(total, 1), 0.0)

    def frames(self, steps):
        """Like :meth:`chunks`, one frame at a time: ``(step, agent_xy, agent_code, item_xy,
        item_code, score_percent)``."""
        for c in self.chunks(steps):
            pct = self.score_percent(c["score_fx"])
            for k in range(len(c["steps"])):
                yield (int(c["steps"][k]), c["agent_xy"][k], c["agent_code"][k], c["item_xy"][k],
                       c["item_code"][k], float(pct[k]))

    def record(self, steps, title=""):
        """Run ``steps`` steps and return the whole :class:`Replay`."""
        chunks = list(self.chunks(steps))
        cat = {k: np.concatenate([c[k] for c in chunks]) for k in chunks[0]}
        st = dict(self.static())
        st.pop("total_fx")
        return Replay(steps=cat["steps"], agent_xy=cat["agent_xy"], agent_code=cat["agent_code"],
                      item_xy=cat["item_xy"], item_code=cat["item_code"], score=self.score_percent(cat["score_fx"]),
                      agent_tree=self.agent_tree, n_trees=self.n_trees, title=title, **st)


def measure_overhead(cfg, tree, *, every=(DEFAULT_EVERY,), steps=5000, repeats=5, threads=0):
    """Microseconds per step of a one-arena test world without and with recording every
    ``k`` steps, for each ``k`` in ``every``: medians of ``repeats`` alternating repetitions
    of ``steps`` steps (both worlds compiled beforehand). Returns one dict per interval:
    ``{"every", "plain_us_per_step", "recorded_us_per_step", "overhead" (a fraction),
    "frames", "copies", "agents", "items"}``."""
    from gebt.sim.runtime import init_taichi
    from gebt.sim.simulate import world_for_runs

    ti = init_taichi(cfg.arch, threads or cfg.threads)
    plain = world_for_runs(cfg, [0])
    plain.set_trees([tree])
    plain.warm_up()
    rec_world, buffer = replay_world(cfg, [0])
    rec_world.set_trees([tree])
    rec = Recorder(rec_world, every=1, buffer=buffer)
    rec_world.warm_up()
    list(rec.chunks(2))  # compile the record kernel and the copies

    def timed(world, go):
        world.place()
        world.set_trees([tree])
        ti.sync()
        t0 = time.perf_counter()
        out = go()
        ti.sync()
        return time.perf_counter() - t0, out

    rows = []
    for k in every:
        rec.every = int(k)
        t_plain, t_rec = [], []
        for _ in range(int(repeats)):
            t_plain.append(timed(plain, lambda: plain.step(steps))[0])
            rec.copies = 0
            dt, frames = timed(rec_world, lambda: sum(len(c["steps"]) for c in rec.chunks(steps)))
            t_rec.append(dt)
        p, r = float(np.median(t_plain)), float(np.median(t_rec))
        rows.append({"every": int(k), "plain_us_per_step": 1e6 * p / steps, "recorded_us_per_step": 1e6 * r / steps,
                     "overhead": r / p - 1.0, "frames": frames, "copies": rec.copies,
                     "agents": plain.dims.agents_per_arena, "items": plain.dims.items_per_arena})
    return rows

