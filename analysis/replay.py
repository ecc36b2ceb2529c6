"""Replays: record frames of one arena of a :class:`gebt.world.World` while it steps, and
render them as an animation (GIF with matplotlib and Pillow; MP4 with imageio-ffmpeg when it
is installed, ``pip install 'gebt[video]'``) or show them live in Taichi's GUI.

Recording (:class:`Recorder`) is fused into the world's own step kernel
(``World.set_extra`` with a :class:`kernels.frames.FrameBuffer`): every ``every`` steps the
step's launch also packs the arena's agent and item positions, what each agent carries, and
the arena's task score into a frame slot on the device; the host copies the buffer back
once per ``capacity`` frames. A replay therefore costs no extra kernel launch per step and
one device-to-host copy per few hundred frames (``measure_overhead`` times it; see
``gebt bench replay``). Recording only reads the world: a recorded run is the same run.

A :class:`Replay` is plain numpy data (frames, the static layout, the colours' meaning);
:func:`render` draws it frame by frame with matplotlib (the figure is built once and only the
moving artists change) into the encoder: ffmpeg takes the frames as they come (MP4); Pillow
keeps the palette frames, about 0.4 MB each, until it writes the GIF.

Typical use (what ``gebt replay`` does)::

    world, buffer = replay_world(cfg, [run], seed)   # or any World: Recorder(world) fuses one in
    world.set_trees(trees)
    replay = Recorder(world, every=25, buffer=buffer).record(steps, title="...")
    render(replay, "replay.gif")
"""

import os
import sys
import time

import numpy as np

from gebt.errors import GebtError

DEFAULT_EVERY = 25  # steps per frame: 201 frames (10 s at 20 fps) for a 5000-step test run
DEFAULT_FPS = 20
FRAME_PX = 640  # frames are FRAME_PX x FRAME_PX pixels (a multiple of 16, as H.264 wants)
MAX_BUFFER_VALUES = 1 << 21  # device frame buffer size bound (frames x (agents + items))

# Colours (RGB hex). Agents by what they carry; items by type, green once in their goal (items
# are drawn above the agents: they pile up where agents stand).
AGENT_COLOURS = {
    "idle": "#3b6fb6",      # carries nothing
    "food": "#d7263d",      # carries food
    "debris": "#7b2cbf",    # carries debris
    "attached": "#1b998b",  # attached to a heavy item
}
ITEM_COLOURS = {"food": "#f0a020", "debris": "#6f5b4b", "food_goal": "#2f8f3a", "debris_goal": "#2f8f3a"}
HUB_COLOURS = ("#d5efcf", "#2f8f3a")  # fill, edge
SITE_COLOURS = ("#fde6bf", "#c98a2b")
OBSTACLE_COLOURS = ("#a0a0a0", "#5a5a5a")
BOUNDARY_COLOUR = "#8e44ad"
TRAIL_COLOUR = (0.25, 0.35, 0.55, 0.25)
TREE_CMAP = "tab10"


class Replay:
    """Recorded frames of one arena, and what is needed to draw them (all numpy).

    Attributes:
        steps: ``[F]`` step count of each frame (0 is the placed world)
        agent_xy: ``[F, A, 2]`` float32 agent positions
        agent_code: ``[F, A]`` int8, ``kernels.frames.AGENT_*`` (what the agent carries)
        item_xy: ``[F, I, 2]`` float32 item positions (a carried item is at its carrier)
        item_code: ``[F, I]`` int8, ``kernels.frames.ITEM_*`` bits
        score: ``[F]`` float64 task score, percent (the same formula as ``World.scores``)
        item_food: ``[I]`` bool, food (else debris); item_weight: ``[I]``
        agent_tree: ``[A]`` which tree each agent runs (index into the trees dealt out)
        n_trees: how many trees were dealt out
        statics: list of ``(kind, x, y, r)`` with kind ``hub``, ``site`` or ``obstacle``
        bounds: ``(x_min, x_max, y_min, y_max)``
        boundary: the maintenance drop boundary (radius around each hub), or None when the
            world has no debris (it means nothing there)
        agent_radius, capacity: agent radius and carrying capacity (heavy items are drawn larger)
        title: a caption for the frames
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    @property
    def n_frames(self):
        return len(self.steps)


# ---- recording -------------------------------------------------------------------------------


def default_capacity(world):
    d = world.dims
    return max(1, min(256, MAX_BUFFER_VALUES // max(d.agents_per_arena + d.items_per_arena, 1)))


def attach_buffer(world, capacity=None):
    """Fuse a new :class:`kernels.frames.FrameBuffer` into ``world``'s step (recording off
    until a :class:`Recorder` turns it on); returns it. The step kernel is compiled anew once."""
    from kernels.frames import FrameBuffer

    buf = FrameBuffer(world.state, world.fitness, int(capacity or default_capacity(world)))
    buf.configure(0, 0)
    world.set_extra(buf)
    return buf


_WORLDS = None  # a gebt.world.WorldCache of worlds with a frame buffer, made on first use
_KEEP_WORLDS = 2


def replay_world(cfg, runs, seed=None):
    """A test-phase world of run indices ``runs`` with a frame buffer fused into its step,
    freshly placed: ``(world, buffer)``. Like ``gebt.simulate.world_for_runs``, a world of the
    same shape from an earlier call in this process is reseeded and reused (no compilation)."""
    global _WORLDS
    if _WORLDS is None:
        from gebt.world import WorldCache

        _WORLDS = WorldCache(_KEEP_WORLDS, attach=attach_buffer)
    return _WORLDS.get(cfg, runs, seed)


class Recorder:
    """Record one arena of ``world`` every ``every`` steps while it runs.

    Args:
        world: a built :class:`gebt.world.World` (its step kernel gets the recording fused in:
            the first step after this recompiles it once, or loads it from Taichi's cache)
        arena: which arena (index into the world's runs)
        every: steps per frame (>= 1)
        capacity: frames held on the device between copies (default: up to 256, fewer for
            big arenas, ``MAX_BUFFER_VALUES``)
        agent_tree: which tree each of the arena's agents runs (for colouring by tree;
            default: every agent runs tree 0), and ``n_trees``
        buffer: the :class:`kernels.frames.FrameBuffer` already fused into ``world``'s step
            (:func:`attach_buffer`, :func:`replay_world`); default: fuse a new one in
    """

    def __init__(self, world, *, arena=0, every=DEFAULT_EVERY, capacity=None, agent_tree=None, n_trees=1, buffer=None):
        if not 0 <= int(arena) < world.n_arenas:
            raise GebtError(f"arena {arena} is not in this world (it has {world.n_arenas})")
        if int(every) < 1:
            raise GebtError("the frame interval (--every) must be at least 1 step")
        self.world = world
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
        self._static = None

    @property
    def capacity(self):
        return self.buffer.capacity

    def _slot(self, n):
        return (n // self.every) % self.capacity

    def _copy(self, counts):
        """Frames for step counts ``counts`` (all in the buffer now) as numpy arrays."""
        from kernels.frames import COL_STEP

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
                    world.step(end - n)
                    n = end
                    break
                last = min(first + (cap - 1) * every, (end // every) * every)
                world.step(last - n)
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
            from kernels import bytecode as bc

            w = self.world
            L = w.layout
            kinds = {bc.OBJ_HUB: "hub", bc.OBJ_SITES: "site", bc.OBJ_OBSTACLES: "obstacle"}
            statics = [(kinds[int(t)], float(x), float(y), float(r))
                       for t, x, y, r in zip(L.static_type, L.static_x, L.static_y, L.static_r)]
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
    from gebt.simulate import world_for_runs
    from gebt.world import init_taichi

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


# ---- drawing ---------------------------------------------------------------------------------


def _rgba(hex_colour, alpha=1.0):
    from matplotlib.colors import to_rgba

    return np.array(to_rgba(hex_colour, alpha), np.float64)


class Painter:
    """A matplotlib figure of one arena, built once; :meth:`frame` updates the moving parts
    and returns the frame as an ``[FRAME_PX, FRAME_PX, 3]`` uint8 RGB array.

    ``colour``: ``"carry"`` (agents coloured by what they carry) or ``"tree"`` (by the tree
    they run; a black rim on agents carrying something). ``trails``: how many past frames of
    each agent's path to draw (0: none).
    """

    def __init__(self, replay, colour="carry", trails=0, px=FRAME_PX, dpi=100):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.patches import Circle, Rectangle

        from kernels import frames as fr

        if colour not in ("carry", "tree"):
            raise GebtError(f"unknown colouring {colour!r} (carry or tree)")
        self.r = replay
        self.colour = colour
        self.trails = max(0, int(trails))
        self.fig = fig = Figure(figsize=(px / dpi, px / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(fig)
        self.px = px
        ax = fig.add_axes((0.04, 0.12, 0.92, 0.79))
        self.ax = ax
        x0, x1, y0, y1 = replay.bounds
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fc="white", ec="0.3", lw=1.0, zorder=0))
        colours = {"hub": HUB_COLOURS, "site": SITE_COLOURS, "obstacle": OBSTACLE_COLOURS}
        for kind, x, y, rad in replay.statics:
            fc, ec = colours[kind]
            ax.add_patch(Circle((x, y), rad, fc=fc, ec=ec, lw=1.2, zorder=1))
            if replay.boundary is not None and kind == "hub":
                ax.add_patch(Circle((x, y), replay.boundary, fill=False, ec=BOUNDARY_COLOUR, lw=1.0, ls=(0, (4, 3)),
                                    zorder=1))
        # Marker sizes from data units: points per data unit along x.
        ax_w_pt = 0.92 * px / dpi * 72.0
        pt_per_unit = ax_w_pt / max(x1 - x0, 1e-9)
        # True to scale agents (radius 3 in a 100-unit arena) hide each other and the items:
        # they are drawn at most 2 % of the arena's width across, at least 2.5 points.
        agent_d = float(np.clip(2.0 * replay.agent_radius * pt_per_unit, 2.5, 0.02 * ax_w_pt))
        self.item_s = np.where(np.asarray(replay.item_weight) >= replay.capacity,
                               (agent_d * 1.8) ** 2, (max(agent_d * 0.6, 2.0)) ** 2)
        A = replay.agent_xy.shape[1]
        nan = np.full((max(A, 1), 2), np.nan)
        if self.trails:
            self.trail = LineCollection([], colors=[TRAIL_COLOUR], linewidths=0.8, zorder=2)
            ax.add_collection(self.trail)
        # Light items above the agents (they pile up where agents drop them), heavy ones below
        # (the agents attached to one stand at its centre).
        heavy = np.asarray(replay.item_weight) >= replay.capacity
        self._item_sets = []
        for sel, z in ((np.flatnonzero(~heavy), 5), (np.flatnonzero(heavy), 3)):
            if sel.size:
                sc = ax.scatter(np.full(sel.size, np.nan), np.full(sel.size, np.nan), s=self.item_s[sel], marker="s",
                                lw=0.4, ec="0.15", zorder=z)
                self._item_sets.append((sel, sc))
        self.agents = ax.scatter(nan[:, 0], nan[:, 1], s=agent_d ** 2, marker="o", zorder=4)
        self.text = ax.text(0.0, 1.012, "", transform=ax.transAxes, ha="left", va="bottom", fontsize=10.5,
                            family="monospace")
        if replay.title:
            fig.text(0.5, 0.99, replay.title, ha="center", va="top", fontsize=10)
        # Palettes, indexed by the agent state codes of kernels.frames.
        self._agent_pal = np.zeros((4, 4))
        for code, name in ((fr.AGENT_IDLE, "idle"), (fr.AGENT_FOOD, "food"), (fr.AGENT_DEBRIS, "debris"),
                           (fr.AGENT_ATTACHED, "attached")):
            self._agent_pal[code] = _rgba(AGENT_COLOURS[name])
        if colour == "tree":
            from matplotlib import colormaps

            cmap = colormaps[TREE_CMAP]
            self._tree_rgba = np.array([cmap(t % cmap.N) for t in np.asarray(replay.agent_tree)]).reshape(-1, 4)
        food = np.asarray(replay.item_food, bool)
        heavy = np.asarray(replay.item_weight) >= replay.capacity
        self._item_base = np.where(food[:, None], _rgba(ITEM_COLOURS["food"]), _rgba(ITEM_COLOURS["debris"]))
        self._item_goal = np.where(food[:, None], _rgba(ITEM_COLOURS["food_goal"]), _rgba(ITEM_COLOURS["debris_goal"]))
        # Legend (static): what the colours mean, only for the states this world can show.
        handles = []
        if colour == "carry":
            names = {"idle": "agent", "food": "carrying food", "debris": "carrying debris", "attached": "attached"}
            kinds = ["idle"] + (["food"] if np.any(food & ~heavy) else []) + (["debris"] if np.any(~food & ~heavy) else [])
            kinds += ["attached"] if heavy.any() else []
            for k in kinds:
                handles.append(Line2D([], [], ls="", marker="o", mfc=AGENT_COLOURS[k], mec="none", label=names[k]))
        else:
            handles.append(Line2D([], [], ls="", marker="o", mfc="white", mec="black",
                                  label=f"agent (colour: its tree of {replay.n_trees}; rim: carrying)"))
        if food.any():
            handles.append(Line2D([], [], ls="", marker="s", mfc=ITEM_COLOURS["food"], mec="0.15", mew=0.4, label="food"))
        if (~food).any():
            handles.append(Line2D([], [], ls="", marker="s", mfc=ITEM_COLOURS["debris"], mec="0.15", mew=0.4, label="debris"))
        handles.append(Line2D([], [], ls="", marker="s", mfc=ITEM_COLOURS["food_goal" if food.any() else "debris_goal"],
                              mec="0.15", mew=0.4, label="item in goal"))
        handles.append(Line2D([], [], ls="", marker="o", ms=9, mfc=HUB_COLOURS[0], mec=HUB_COLOURS[1], label="hub"))
        if any(s[0] == "site" for s in replay.statics):
            handles.append(Line2D([], [], ls="", marker="o", ms=9, mfc=SITE_COLOURS[0], mec=SITE_COLOURS[1], label="site"))
        if any(s[0] == "obstacle" for s in replay.statics):
            handles.append(Line2D([], [], ls="", marker="o", ms=9, mfc=OBSTACLE_COLOURS[0], mec=OBSTACLE_COLOURS[1],
                                  label="obstacle"))
        if replay.boundary is not None:
            handles.append(Line2D([], [], color=BOUNDARY_COLOUR, ls=(0, (4, 3)), label="drop boundary"))
        fig.legend(handles=handles, loc="lower center", ncol=min(4, len(handles)), fontsize=8, frameon=False,
                   bbox_to_anchor=(0.5, 0.0), handletextpad=0.3, columnspacing=1.0)
        self.total_steps = int(replay.steps[-1]) if len(replay.steps) else 0

    def frame(self, k):
        """Draw frame ``k`` of the replay; return it as RGB pixels."""
        r = self.r
        return self.draw(int(r.steps[k]), r.agent_xy[k], r.agent_code[k], r.item_xy[k], r.item_code[k],
                         float(r.score[k]), r.agent_xy[max(0, k - self.trails):k + 1] if self.trails else None)

    def draw(self, step, agent_xy, agent_code, item_xy, item_code, score, trail_xy=None):
        """Draw one frame from its arrays (used by :meth:`frame` and the live view)."""
        from kernels import frames as fr

        code = np.asarray(agent_code, np.int64)
        self.agents.set_offsets(np.asarray(agent_xy, np.float64).reshape(-1, 2))
        if self.colour == "carry":
            self.agents.set_facecolor(self._agent_pal[np.clip(code, 0, 3)])
            self.agents.set_edgecolor("none")
        else:
            self.agents.set_facecolor(self._tree_rgba)
            rim = np.where((code != fr.AGENT_IDLE)[:, None], np.array([0.0, 0.0, 0.0, 1.0]), np.array([0, 0, 0, 0.0]))
            self.agents.set_edgecolor(rim)
            self.agents.set_linewidth(1.2)
        icode = np.asarray(item_code, np.int64)
        xy = np.asarray(item_xy, np.float64).reshape(-1, 2).copy()
        if len(xy):
            xy[(icode & fr.ITEM_CARRIED) != 0] = np.nan  # drawn as its carrier's colour
            goal = ((icode & fr.ITEM_IN_GOAL) != 0)[:, None]
            face = np.where(goal, self._item_goal, self._item_base)
            for sel, sc in self._item_sets:
                sc.set_offsets(xy[sel])
                sc.set_facecolor(face[sel])
        if self.trails and trail_xy is not None and len(trail_xy) > 1:
            paths = np.swapaxes(np.asarray(trail_xy, np.float64), 0, 1)  # [A, T, 2]
            self.trail.set_segments(list(paths))
        carried = int(np.count_nonzero((icode & fr.ITEM_CARRIED) != 0)) if len(icode) else 0
        self.text.set_text(f"step {step:>6d} / {self.total_steps}   score {score:5.1f} %   carried {carried:>4d}")
        self.canvas.draw()
        rgba = np.asarray(self.canvas.buffer_rgba())
        return np.ascontiguousarray(rgba[:, :, :3])


def _gif_frames(painter, n):
    from PIL import Image

    for k in range(n):
        rgb = painter.frame(k)
        # A few flat colours: an adaptive palette without dithering keeps them exact.
        yield Image.fromarray(rgb).quantize(colors=64, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)


def video_available():
    """Whether MP4 output is possible (the optional ``video`` extra: imageio-ffmpeg)."""
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


def render(replay, path, *, fps=DEFAULT_FPS, colour="carry", trails=0):
    """Write ``replay`` to ``path``: ``.gif`` (Pillow) or ``.mp4`` (imageio-ffmpeg, H.264).
    Returns the number of frames written."""
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".gif", ".mp4"):
        raise GebtError(f"replay output must end in .gif or .mp4, not {path!r}")
    if ext == ".mp4" and not video_available():
        raise GebtError("MP4 output needs imageio-ffmpeg: pip install 'gebt[video]' (or write a .gif)")
    n = replay.n_frames
    if n == 0:
        raise GebtError("the replay has no frames")
    painter = Painter(replay, colour=colour, trails=trails)
    parent = os.path.dirname(os.path.abspath(path))
    os.makedirs(parent, exist_ok=True)
    tmp = path + ".part" + ext  # written whole, then renamed: never a half-written file at path
    try:
        if ext == ".gif":
            frames = _gif_frames(painter, n)
            first = next(frames)
            first.save(tmp, format="GIF", save_all=True, append_images=frames, duration=int(round(1000 / fps)),
                       loop=0, optimize=False)
        else:
            import imageio_ffmpeg

            writer = imageio_ffmpeg.write_frames(tmp, (painter.px, painter.px), fps=fps, codec="libx264",
                                                 pix_fmt_out="yuv420p", quality=7, macro_block_size=16,
                                                 ffmpeg_log_level="error")
            writer.send(None)
            try:
                for k in range(n):
                    writer.send(painter.frame(k).tobytes())
            finally:
                writer.close()
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return n


# ---- live view -------------------------------------------------------------------------------


def display_problem():
    """Why no window can be opened here (one line), or None when a display seems available."""
    if sys.platform.startswith("linux") or "bsd" in sys.platform:
        if not os.environ.get("DISPLAY"):
            return "no display (DISPLAY is not set)"
    return None


def live(recorder, steps, *, title="gebt replay", colour="carry", on_frame=None, snapshot=None):
    """Show the swarm in Taichi's GUI while the world runs ``steps`` steps, one frame every
    ``recorder.every`` steps (Esc or closing the window stops early). ``on_frame(frame)``
    is called with each frame tuple (see :meth:`Recorder.frames`); ``snapshot``: a PNG path
    where the last frame shown is saved. Returns the number of frames shown."""
    import taichi as ti

    problem = display_problem()
    if problem:
        raise GebtError(f"--live needs a window, but there is {problem}: write a file with -o instead")
    st = recorder.static()
    x0, x1, y0, y1 = st["bounds"]
    res = FRAME_PX
    scale = 1.0 / max(x1 - x0, y1 - y0)

    def norm(xy):
        xy = np.asarray(xy, np.float64).reshape(-1, 2)
        return np.stack([(xy[:, 0] - x0) * scale, (xy[:, 1] - y0) * scale], 1).astype(np.float32)

    def hexint(h):
        return int(h.lstrip("#"), 16)

    from kernels import frames as fr

    agent_pal = np.zeros(4, np.uint32)  # indexed by the agent state codes
    for code, name in ((fr.AGENT_IDLE, "idle"), (fr.AGENT_FOOD, "food"), (fr.AGENT_DEBRIS, "debris"),
                       (fr.AGENT_ATTACHED, "attached")):
        agent_pal[code] = hexint(AGENT_COLOURS[name])
    if colour == "tree":
        from matplotlib import colormaps
        from matplotlib.colors import to_hex

        cmap = colormaps[TREE_CMAP]
        tree_cols = np.array([hexint(to_hex(cmap(t % cmap.N))) for t in recorder.agent_tree], np.uint32)
    food = np.asarray(st["item_food"], bool)
    item_pal = np.where(food, hexint(ITEM_COLOURS["food"]), hexint(ITEM_COLOURS["debris"])).astype(np.uint32)
    goal_pal = np.where(food, hexint(ITEM_COLOURS["food_goal"]), hexint(ITEM_COLOURS["debris_goal"])).astype(np.uint32)
    px_per_unit = res * scale
    agent_px = float(np.clip(st["agent_radius"] * px_per_unit, 1.5, 0.01 * res))  # as Painter: at most 2 % across
    try:
        gui = ti.GUI(title, res=(res, res), background_color=0xFFFFFF, show_gui=True)
    except Exception as exc:  # no usable display after all
        raise GebtError(f"--live could not open a window: {str(exc).splitlines()[0] if str(exc) else exc}") from None
    shown = 0
    end = recorder.world.step_index + int(steps)
    frames = recorder.frames(steps)
    try:
        for frame in frames:
            if not gui.running or gui.get_event(ti.GUI.ESCAPE):
                break
            step, axy, acode, ixy, icode, score = frame
            for kind, x, y, r in st["statics"]:
                c = {"hub": HUB_COLOURS, "site": SITE_COLOURS, "obstacle": OBSTACLE_COLOURS}[kind]
                gui.circle(norm([[x, y]])[0], color=hexint(c[0]), radius=max(1.0, r * px_per_unit))
                if st["boundary"] is not None and kind == "hub":
                    n = 64
                    t = np.linspace(0, 2 * np.pi, n + 1)
                    ring = norm(np.stack([x + st["boundary"] * np.cos(t), y + st["boundary"] * np.sin(t)], 1))
                    gui.lines(ring[:-1], ring[1:], radius=1, color=hexint(BOUNDARY_COLOUR))
            cols = agent_pal[np.clip(np.asarray(acode, np.int64), 0, 3)] if colour == "carry" else tree_cols
            gui.circles(norm(axy), radius=agent_px, color=cols)
            if len(ixy):
                lying = (np.asarray(icode) & fr.ITEM_CARRIED) == 0
                cols = np.where((np.asarray(icode) & fr.ITEM_IN_GOAL) != 0, goal_pal, item_pal)
                if lying.any():
                    gui.circles(norm(ixy)[lying], radius=max(1.0, agent_px * 0.6), color=cols[lying])
            gui.text(f"step {step} / {end}   score {score:.1f} %", (0.01, 0.99),
                     font_size=18, color=0x000000)
            last = step >= end
            gui.show(os.fspath(snapshot) if snapshot is not None and last else None)
            shown += 1
            if on_frame is not None:
                on_frame(frame)
    finally:
        frames.close()  # a window closed early: stop recording at once
        gui.close()
    return shown
