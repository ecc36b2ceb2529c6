"""``gebt replay (RUN_DIR | CONFIG --bt FILE.json|handcoded) [-o FILE.gif|FILE.mp4]``: watch a test run.

From a run folder (``gebt run``) it replays one test run of the trees sampled from evolution
arena ``--arena``, dealt out to the agents in turn exactly as the test phase did (the run's
resolved config, the test seed of ``gebt.experiments.protocol.seed_for_tests``, run index ``--run``), so the
animation ends on the score that ``test_scores.csv`` holds for that run. ``--bt`` replays
another tree in the same world instead (``handcoded``: the hand-coded team of the run).
From a config it replays run ``--run`` of ``gebt simulate CONFIG --bt ...``.

With ``--evolution`` it replays the *evolving* swarm of arena ``--arena`` instead: the
evolution runs again from the config (a run folder's, or the CONFIG), with a frame buffer fused
into its step; recording only reads the world, so it is the evolution that ``gebt run`` made
(``--arena best``: the arena whose swarm scored highest at the end, from the run folder's
summary.json, and the replay's last score is checked against it).
"""

import pathlib

from gebt.cli.commands import add_set_argument, add_threads_argument

NAME = "replay"
HELP = ("animate a test run (GIF, or MP4 with the 'video' extra) of a run folder's sampled trees or a given tree, "
        "or (--evolution) an evolving swarm")
EVOLUTION_FRAMES = 200  # --evolution's default --every: about this many frames for the whole evolution


def add_arguments(parser):
    from gebt.analysis.replay import DEFAULT_FPS
    from gebt.sim.replay import DEFAULT_EVERY

    parser.add_argument("source", metavar="RUN_DIR|CONFIG", help="a run folder (gebt run) or a YAML config")
    parser.add_argument("--bt", metavar="FILE.json|FILE.xml|handcoded",
                        help="the tree every agent runs (needed with a CONFIG; with a RUN_DIR it replaces the sampled trees)")
    parser.add_argument("--evolution", action="store_true",
                        help="replay the evolving swarm of arena --arena (the evolution run again, recorded) "
                             "instead of a test run")
    parser.add_argument("--arena", default="0", metavar="I|best",
                        help="RUN_DIR: replay the trees sampled from evolution arena I (default 0); with --evolution, "
                             "the evolving swarm of arena I ('best': the arena that scored highest at the end of "
                             "evolution, from the run folder's summary.json)")
    parser.add_argument("--run", type=int, default=0, metavar="R", help="which test run (world) to replay (default 0)")
    parser.add_argument("--steps", type=int, metavar="S",
                        help="steps to run (default: test.steps; with --evolution, evolution.steps)")
    parser.add_argument("--every", type=int, metavar="K",
                        help=f"steps per frame (default {DEFAULT_EVERY}; with --evolution, about "
                             f"{EVOLUTION_FRAMES} frames in all)")
    parser.add_argument("--colour", "--color", dest="colour", choices=("carry", "tree"), default="carry",
                        help="colour agents by what they carry (default) or by which sampled tree they run")
    parser.add_argument("--trails", type=int, default=0, metavar="N",
                        help="draw each agent's path over its last N frames (default 0: none)")
    parser.add_argument("--fps", type=float, default=DEFAULT_FPS, metavar="F", help=f"frames per second (default {DEFAULT_FPS})")
    parser.add_argument("--live", action="store_true", help="show the swarm in a window (Taichi GUI) while it runs")
    add_threads_argument(parser)
    add_set_argument(parser)
    parser.add_argument("-o", "--out", metavar="FILE.gif|FILE.mp4",
                        help="the animation to write (default: RUN_DIR/replay.gif, or replay.gif here for a CONFIG; "
                             "evolution.gif with --evolution; none with --live)")


def _sampled_trees(run_dir, arena):
    import json

    from gebt.errors import GebtError

    files = sorted((run_dir / "sampled").glob(f"arena{arena:03d}_rank*.json"))
    if not files:
        have = sorted({p.name[5:8] for p in (run_dir / "sampled").glob("arena*_rank*.json")})
        hint = f" (it has arenas {', '.join(str(int(a)) for a in have)})" if have else " (it has no sampled trees)"
        raise GebtError(f"{run_dir}: no trees sampled from arena {arena}{hint}")
    trees = []
    for p in files:
        try:
            trees.append(json.loads(p.read_text())["tree"])
        except (OSError, ValueError, KeyError) as exc:
            raise GebtError(f"{p}: not a sampled-tree file ({exc})") from None
    return trees


def _overrides(args):
    """The config overrides of ``--set`` and ``--threads``."""
    return list(args.set) + ([f"threads={args.threads}"] if args.threads is not None else [])


def _summary_arenas(summary):
    """summary.json's per-arena evolution rows (one row for a summary without them)."""
    evo = summary["evolution"]
    return evo.get("arenas") or [{"arena": 0, "task_score": evo["task_score"]}]


def _arena(args, summary):
    """The arena index ``--arena`` names (``best``: from the run's summary.json)."""
    from gebt.errors import GebtError

    if args.arena == "best":
        if not args.evolution:
            raise GebtError("--arena best picks an evolving swarm: use it with --evolution")
        if summary is None:
            raise GebtError("--arena best needs a finished run folder (its summary.json); give an arena index")
        best = max(_summary_arenas(summary), key=lambda a: (float(a["task_score"]), -int(a["arena"])))  # ties: lowest
        return int(best["arena"])
    try:
        k = int(args.arena)
    except ValueError:
        raise GebtError(f"--arena must be an arena index or 'best', not {args.arena!r}") from None
    if k < 0:
        raise GebtError("--arena must be a non-negative arena index")
    return k


def _summary(run_dir):
    import json

    from gebt.errors import GebtError

    path = run_dir / "summary.json"
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise GebtError(f"{path}: not a summary file ({exc})") from None


def _setup_evolution(args):
    """(cfg, arena, expected final score or None, label) of an evolving swarm's replay."""
    from gebt.config import load_config
    from gebt.errors import GebtError

    if args.bt:
        raise GebtError("--evolution replays the evolving swarm, in which every agent runs its own tree: drop --bt")
    if args.run != 0:
        raise GebtError("--run picks a test run; --evolution replays the evolution itself")
    if args.colour == "tree":
        raise GebtError("--colour tree colours agents by sampled tree; in an evolving swarm every agent runs its own")
    src = pathlib.Path(args.source)
    overrides = _overrides(args)
    summary = None
    if src.is_dir():
        if not (src / "config.yaml").exists():
            raise GebtError(f"{src} is not a run folder (no config.yaml; make one with gebt run)")
        cfg = load_config(src / "config.yaml", overrides)
        summary = _summary(src)
    elif src.exists():
        cfg = load_config(src, overrides)
    else:
        raise GebtError(f"no such run folder or config: {src}")
    arena = _arena(args, summary)
    if arena >= cfg.arenas:
        raise GebtError(f"arena {arena} is not in this evolution (it has {cfg.arenas}: arenas)")
    expected = None
    if summary is not None and not args.set:
        expected = next((float(r["task_score"]) for r in _summary_arenas(summary) if int(r["arena"]) == arena), None)
    return cfg, arena, expected, f"{cfg.task}: the evolving swarm of arena {arena}"


def _setup(args):
    """(cfg, trees, seed, label) of the replay the arguments ask for."""
    from gebt.config import load_config
    from gebt.errors import GebtError
    from gebt.sim.simulate import load_tree

    src = pathlib.Path(args.source)
    overrides = _overrides(args)
    if src.is_dir():
        if not (src / "config.yaml").exists():
            raise GebtError(f"{src} is not a run folder (no config.yaml; make one with gebt run)")
        from gebt.experiments.protocol import seed_for_tests

        cfg = load_config(src / "config.yaml", overrides)
        seed = seed_for_tests(cfg)
        args.arena = _arena(args, None)
        if args.bt:
            trees = [load_tree(args.bt, cfg.task)]
            what = "hand-coded tree" if args.bt == "handcoded" else f"tree {pathlib.Path(args.bt).name}"
        else:
            trees = _sampled_trees(src, args.arena)
            what = f"{len(trees)} sampled tree{'s' if len(trees) != 1 else ''} of arena {args.arena}"
    elif src.exists():
        if not args.bt:
            raise GebtError("with a CONFIG, give the tree: --bt FILE.json or --bt handcoded")
        if args.arena != "0":
            raise GebtError("--arena picks a run folder's sampled trees; with a CONFIG use --run for the test run")
        args.arena = 0
        cfg = load_config(src, overrides)
        seed = cfg.seed
        trees = [load_tree(args.bt, cfg.task)]
        what = "hand-coded tree" if args.bt == "handcoded" else f"tree {pathlib.Path(args.bt).name}"
    else:
        raise GebtError(f"no such run folder or config: {src}")
    if args.run < 0:
        raise GebtError("--run must be a non-negative run index")
    return cfg, trees, seed, f"{cfg.task}: {what}, test run {args.run}"


def run(args):
    import os

    from gebt.analysis import replay as rp
    from gebt.errors import GebtError
    from gebt.sim.replay import DEFAULT_EVERY

    if not args.out and not args.live:  # a GIF by default: into the run folder (gebt report embeds it)
        src = pathlib.Path(args.source)
        name = "evolution.gif" if args.evolution else "replay.gif"
        args.out = str(src / name) if src.is_dir() else name
    if args.out:
        ext = os.path.splitext(args.out)[1].lower()
        if ext not in (".gif", ".mp4"):
            raise GebtError(f"-o must end in .gif or .mp4, not {args.out!r}")
        if ext == ".mp4" and not rp.video_available():
            raise GebtError("MP4 output needs imageio-ffmpeg: pip install 'gebt[video]' (or write a .gif)")
    if args.every is not None and args.every < 1:
        raise GebtError("--every must be at least 1 step")
    if args.fps <= 0:
        raise GebtError("--fps must be positive")
    if args.live:
        problem = rp.display_problem()
        if problem:
            raise GebtError(f"--live needs a window, but there is {problem}; write a file with -o instead")
    if args.evolution:
        return _run_evolution(args)
    cfg, trees, seed, label = _setup(args)
    steps = cfg.test.steps if args.steps is None else int(args.steps)
    if steps < 0:
        raise GebtError("--steps must be non-negative")
    if args.every is None:
        args.every = DEFAULT_EVERY

    import numpy as np

    from gebt.sim.replay import Recorder, replay_world
    from gebt.sim.runtime import init_taichi

    init_taichi(cfg.arch, cfg.threads)
    from gebt.bt.tree import parallel_width

    combined = cfg.sampling.combine == "parallel" and len(trees) > 1
    if combined:  # as the test phase runs them: all under one Parallel root per agent
        from gebt.experiments.protocol import parallel_trees

        trees = parallel_trees(cfg, trees, args.arena)
    world, buffer = replay_world(cfg, [args.run], seed, max(parallel_width(t) for t in trees))
    A = world.dims.agents_per_arena
    world.set_trees(trees)  # dealt out in turn, as the test phase does
    agent_tree = np.zeros(A, np.int64) if combined else np.arange(A) % len(trees)
    rec = Recorder(world, every=args.every, agent_tree=agent_tree, n_trees=1 if combined else len(trees),
                   buffer=buffer)
    _record_and_render(args, rec, steps, label)
    return 0


def _record_and_render(args, rec, steps, label):
    """Record ``steps`` steps (live, or straight into frames), write the animation; returns
    the final score."""
    import os
    import time

    from gebt.analysis import replay as rp

    t0 = time.perf_counter()
    if args.live:
        frames = []
        keep = args.out is not None
        shown = rp.live(rec, steps, title=f"gebt replay - {label}", colour=args.colour,
                        on_frame=frames.append if keep else None)
        print(f"live: {shown} frames shown")
        if not keep:
            return None
        replay = _replay_from_frames(rec, frames, label)
    else:
        replay = rec.record(steps, title=label)
    t1 = time.perf_counter()
    n = rp.render(replay, args.out, fps=args.fps, colour=args.colour, trails=args.trails)
    t2 = time.perf_counter()
    size = os.path.getsize(args.out)
    print(f"{label}: {n} frames (steps {int(replay.steps[0])}-{int(replay.steps[-1])}, every {args.every}), "
          f"final score {replay.score[-1]:.2f} %")
    print(f"wrote {args.out} ({size / 1e6:.2f} MB; simulate+record {t1 - t0:.1f} s, render {t2 - t1:.1f} s)")
    return float(replay.score[-1])


def _run_evolution(args):
    """``--evolution``: the evolving swarm of one arena, recorded while it evolves."""
    import math
    import sys

    from tqdm import tqdm

    from gebt.errors import GebtError
    from gebt.evolution.geese import Evolution
    from gebt.sim.replay import evolution_recorder

    cfg, arena, expected, label = _setup_evolution(args)
    steps = cfg.evolution.steps if args.steps is None else int(args.steps)
    if steps < 0:
        raise GebtError("--steps must be non-negative")
    if args.every is None:
        args.every = max(1, math.ceil(steps / EVOLUTION_FRAMES))
    evo = Evolution(cfg)
    with tqdm(total=steps, desc=f"evolve {cfg.task}", unit="step", disable=not sys.stderr.isatty(), file=sys.stderr,
              mininterval=0.5) as bar:
        rec = evolution_recorder(evo, arena=arena, every=args.every, progress=bar)
        final = _record_and_render(args, rec, steps, label)
    if final is not None and expected is not None and steps == cfg.evolution.steps:
        same, text = summary_check(final, expected, arena)
        print(text if same else f"warning: {text}", file=sys.stdout if same else sys.stderr)
    return 0


def summary_check(final, expected, arena):
    """``(same, message)``: does the replay's last score match the run's (both as printed, to
    the hundredth of a percent)?"""
    head = f"the run's summary.json has {expected:.2f} % for arena {arena} at the end of evolution"
    if abs(final - expected) <= 0.005:
        return True, f"{head}: the same"
    return False, f"{head}, this replay {final:.2f} %: not the same evolution (another code revision?)"


def _replay_from_frames(rec, frames, label):
    """A :class:`gebt.sim.replay.Replay` of the frames a live view collected."""
    import numpy as np

    from gebt.sim.replay import Replay

    st = dict(rec.static())
    st.pop("total_fx")
    cols = list(zip(*frames)) if frames else [[] for _ in range(6)]
    A, I = rec.A, rec.I
    return Replay(steps=np.array(cols[0], np.int64), agent_xy=np.array(cols[1], np.float32).reshape(-1, A, 2),
                  agent_code=np.array(cols[2], np.int8).reshape(-1, A), item_xy=np.array(cols[3], np.float32).reshape(-1, I, 2),
                  item_code=np.array(cols[4], np.int8).reshape(-1, I), score=np.array(cols[5], np.float64),
                  agent_tree=rec.agent_tree, n_trees=rec.n_trees, title=label, **st)
