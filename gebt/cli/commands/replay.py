"""``gebt replay (RUN_DIR | CONFIG --bt FILE.json|handcoded) [-o FILE.gif|FILE.mp4]``: watch a test run.

From a run folder (``gebt run``) it replays one test run of the trees sampled from evolution
arena ``--arena``, dealt out to the agents in turn exactly as the test phase did (the run's
resolved config, the test seed of ``gebt.experiments.protocol.seed_for_tests``, run index ``--run``), so the
animation ends on the score that ``test_scores.csv`` holds for that run. ``--bt`` replays
another tree in the same world instead (``handcoded``: the hand-coded team of the run).
From a config it replays run ``--run`` of ``gebt simulate CONFIG --bt ...``.
"""

import pathlib

from gebt.cli.commands import add_set_argument, add_threads_argument

NAME = "replay"
HELP = "animate a test run (GIF, or MP4 with the 'video' extra) of a run folder's sampled trees or a given tree"


def add_arguments(parser):
    from gebt.analysis.replay import DEFAULT_FPS
    from gebt.sim.replay import DEFAULT_EVERY

    parser.add_argument("source", metavar="RUN_DIR|CONFIG", help="a run folder (gebt run) or a YAML config")
    parser.add_argument("--bt", metavar="FILE.json|handcoded",
                        help="the tree every agent runs (needed with a CONFIG; with a RUN_DIR it replaces the sampled trees)")
    parser.add_argument("--arena", type=int, default=0, metavar="I",
                        help="RUN_DIR: replay the trees sampled from evolution arena I (default 0)")
    parser.add_argument("--run", type=int, default=0, metavar="R", help="which test run (world) to replay (default 0)")
    parser.add_argument("--steps", type=int, metavar="S", help="steps to run (default: test.steps)")
    parser.add_argument("--every", type=int, default=DEFAULT_EVERY, metavar="K",
                        help=f"steps per frame (default {DEFAULT_EVERY})")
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
                             "none with --live)")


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


def _setup(args):
    """(cfg, trees, seed, label) of the replay the arguments ask for."""
    from gebt.config import load_config
    from gebt.errors import GebtError
    from gebt.sim.simulate import load_tree

    src = pathlib.Path(args.source)
    overrides = list(args.set)
    if args.threads is not None:
        overrides.append(f"threads={args.threads}")
    if src.is_dir():
        if not (src / "config.yaml").exists():
            raise GebtError(f"{src} is not a run folder (no config.yaml; make one with gebt run)")
        from gebt.experiments.protocol import seed_for_tests

        cfg = load_config(src / "config.yaml", overrides)
        seed = seed_for_tests(cfg)
        if args.bt:
            trees = [load_tree(args.bt, cfg.task)]
            what = "hand-coded tree" if args.bt == "handcoded" else f"tree {pathlib.Path(args.bt).name}"
        else:
            trees = _sampled_trees(src, args.arena)
            what = f"{len(trees)} sampled tree{'s' if len(trees) != 1 else ''} of arena {args.arena}"
    elif src.exists():
        if not args.bt:
            raise GebtError("with a CONFIG, give the tree: --bt FILE.json or --bt handcoded")
        if args.arena != 0:
            raise GebtError("--arena picks a run folder's sampled trees; with a CONFIG use --run for the test run")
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
    import time

    from gebt.analysis import replay as rp
    from gebt.errors import GebtError

    if not args.out and not args.live:  # a GIF by default: into the run folder (gebt report embeds it)
        src = pathlib.Path(args.source)
        args.out = str(src / "replay.gif") if src.is_dir() else "replay.gif"
    if args.out:
        ext = os.path.splitext(args.out)[1].lower()
        if ext not in (".gif", ".mp4"):
            raise GebtError(f"-o must end in .gif or .mp4, not {args.out!r}")
        if ext == ".mp4" and not rp.video_available():
            raise GebtError("MP4 output needs imageio-ffmpeg: pip install 'gebt[video]' (or write a .gif)")
    if args.every < 1:
        raise GebtError("--every must be at least 1 step")
    if args.fps <= 0:
        raise GebtError("--fps must be positive")
    if args.live:
        problem = rp.display_problem()
        if problem:
            raise GebtError(f"--live needs a window, but there is {problem}; write a file with -o instead")
    cfg, trees, seed, label = _setup(args)
    steps = cfg.test.steps if args.steps is None else int(args.steps)
    if steps < 0:
        raise GebtError("--steps must be non-negative")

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
    t0 = time.perf_counter()
    if args.live:
        frames = []
        keep = args.out is not None
        shown = rp.live(rec, steps, title=f"gebt replay - {label}", colour=args.colour,
                        on_frame=frames.append if keep else None)
        print(f"live: {shown} frames shown")
        if not keep:
            return 0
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
    return 0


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
