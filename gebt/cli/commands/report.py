"""``gebt report (RUN_DIR | BATCH_DIR) -o report.html``: one self-contained HTML report."""

NAME = "report"
HELP = "write one self-contained HTML report (figures, trees, replay, config) of a run or batch folder"


def add_arguments(parser):
    parser.add_argument("results", metavar="RUN_DIR|BATCH_DIR", help="a run folder (gebt run) or a batch folder (gebt batch)")
    parser.add_argument("-o", "--out", metavar="FILE.html", help="where to write it (default: RESULTS/report.html)")
    parser.add_argument("--replay", metavar="FILE.gif|FILE.mp4",
                        help="a run folder: embed this replay (default: its replay.gif or replay.mp4, if any)")
    parser.add_argument("--title", help="the page title (default: from the task and seed)")


def run(args):
    import pathlib

    from gebt.errors import GebtError

    root = pathlib.Path(args.results)
    if not root.is_dir():
        raise GebtError(f"no such results folder: {root}")
    replay = None
    if args.replay:
        replay = pathlib.Path(args.replay)
        if not replay.is_file():
            raise GebtError(f"no such replay file: {replay}")
        if replay.suffix.lower() not in (".gif", ".mp4"):
            raise GebtError(f"--replay must be a .gif or .mp4 file, not {replay.name}")
    out = pathlib.Path(args.out) if args.out else root / "report.html"
    if out.suffix.lower() not in (".html", ".htm"):
        raise GebtError(f"-o must end in .html, not {out.name}")
    from gebt.analysis.report import write

    try:
        path = write(root, out, replay=replay, title=args.title)
    except (ValueError, OSError) as exc:
        raise GebtError(str(exc).splitlines()[0]) from None
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    return 0
