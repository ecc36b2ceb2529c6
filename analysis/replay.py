"""Replays drawn: recorded frames (a :class:`gebt.sim.replay.Replay`) rendered as an
animation (GIF with matplotlib and Pillow; MP4 with imageio-ffmpeg when it is installed,
``pip install 'gebt[video]'``), or shown live in Taichi's GUI while a
:class:`gebt.sim.replay.Recorder` records them.

Only drawing lives here: the frames come recorded (:mod:`gebt.sim.replay`), with what their
codes mean (``agent_states``: the name of each agent state code; ``item_bits``: the item
state bits by name), so nothing here imports the simulator.

:func:`render` draws a replay frame by frame with matplotlib (the figure is built once and
only the moving artists change) into the encoder: ffmpeg takes the frames as they come (MP4);
Pillow keeps the palette frames, about 0.4 MB each, until it writes the GIF.
"""

import os
import sys

import numpy as np

from gebt.errors import GebtError, InternalError

DEFAULT_FPS = 20
FRAME_PX = 640  # frames are FRAME_PX x FRAME_PX pixels (a multiple of 16, as H.264 wants)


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
TRAP_COLOURS = ("#e06666", "#990000")
BOUNDARY_COLOUR = "#8e44ad"
TRAIL_COLOUR = (0.25, 0.35, 0.55, 0.25)
TREE_CMAP = "tab10"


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

        if colour not in ("carry", "tree"):
            raise InternalError(f"unknown colouring {colour!r} (carry or tree)")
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
        colours = {"hub": HUB_COLOURS, "site": SITE_COLOURS, "obstacle": OBSTACLE_COLOURS, "trap": TRAP_COLOURS}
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
        # Palettes, indexed by the agent state codes (replay.agent_states: the name of each code).
        states = tuple(replay.agent_states)
        self._idle = states.index("idle")
        self._carried_bit = int(replay.item_bits["carried"])
        self._goal_bit = int(replay.item_bits["in_goal"])
        self._agent_pal = np.zeros((len(states), 4))
        for code, name in enumerate(states):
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
        if any(s[0] == "trap" for s in replay.statics):
            handles.append(Line2D([], [], ls="", marker="o", ms=9, mfc=TRAP_COLOURS[0], mec=TRAP_COLOURS[1], label="trap"))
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
        code = np.asarray(agent_code, np.int64)
        self.agents.set_offsets(np.asarray(agent_xy, np.float64).reshape(-1, 2))
        if self.colour == "carry":
            self.agents.set_facecolor(self._agent_pal[np.clip(code, 0, len(self._agent_pal) - 1)])
            self.agents.set_edgecolor("none")
        else:
            self.agents.set_facecolor(self._tree_rgba)
            rim = np.where((code != self._idle)[:, None], np.array([0.0, 0.0, 0.0, 1.0]), np.array([0, 0, 0, 0.0]))
            self.agents.set_edgecolor(rim)
            self.agents.set_linewidth(1.2)
        icode = np.asarray(item_code, np.int64)
        xy = np.asarray(item_xy, np.float64).reshape(-1, 2).copy()
        if len(xy):
            xy[(icode & self._carried_bit) != 0] = np.nan  # drawn as its carrier's colour
            goal = ((icode & self._goal_bit) != 0)[:, None]
            face = np.where(goal, self._item_goal, self._item_base)
            for sel, sc in self._item_sets:
                sc.set_offsets(xy[sel])
                sc.set_facecolor(face[sel])
        if self.trails and trail_xy is not None and len(trail_xy) > 1:
            paths = np.swapaxes(np.asarray(trail_xy, np.float64), 0, 1)  # [A, T, 2]
            self.trail.set_segments(list(paths))
        carried = int(np.count_nonzero((icode & self._carried_bit) != 0)) if len(icode) else 0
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
    is called with each frame tuple (see :meth:`gebt.sim.replay.Recorder.frames`); ``snapshot``: a PNG path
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

    states = tuple(recorder.agent_states)  # the name of each agent state code
    carried_bit, goal_bit = int(recorder.item_bits["carried"]), int(recorder.item_bits["in_goal"])
    agent_pal = np.zeros(len(states), np.uint32)  # indexed by the agent state codes
    for code, name in enumerate(states):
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
                c = {"hub": HUB_COLOURS, "site": SITE_COLOURS, "obstacle": OBSTACLE_COLOURS, "trap": TRAP_COLOURS}[kind]
                gui.circle(norm([[x, y]])[0], color=hexint(c[0]), radius=max(1.0, r * px_per_unit))
                if st["boundary"] is not None and kind == "hub":
                    n = 64
                    t = np.linspace(0, 2 * np.pi, n + 1)
                    ring = norm(np.stack([x + st["boundary"] * np.cos(t), y + st["boundary"] * np.sin(t)], 1))
                    gui.lines(ring[:-1], ring[1:], radius=1, color=hexint(BOUNDARY_COLOUR))
            cols = agent_pal[np.clip(np.asarray(acode, np.int64), 0, len(agent_pal) - 1)] if colour == "carry" else tree_cols
            gui.circles(norm(axy), radius=agent_px, color=cols)
            if len(ixy):
                lying = (np.asarray(icode) & carried_bit) == 0
                cols = np.where((np.asarray(icode) & goal_bit) != 0, goal_pal, item_pal)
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
