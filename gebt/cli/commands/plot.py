"""``gebt plot RESULTS_DIR``: the paper's figures and the summary table of a run or batch folder."""

NAME = "plot"
HELP = "draw the paper-style figures and the summary table of a run or batch folder"


def add_arguments(parser):
    parser.add_argument("results", metavar="RESULTS_DIR", help="a run folder (gebt run) or a batch folder (gebt batch)")
    parser.add_argument("-o", "--out", metavar="DIR", help="where the figures go (default: RESULTS_DIR/figures)")
    parser.add_argument("--format", choices=("png", "pdf", "svg"), default="png",
                        help="figure file format (default png)")


def run(args):
    import pathlib

    from gebt.errors import GebtError

    root = pathlib.Path(args.results)
    if not root.is_dir():
        raise GebtError(f"no such results folder: {root}")
    from gebt.analysis.plots import plot, summary_markdown

    try:
        paths, rows = plot(root, args.out, args.format)
    except ValueError as exc:
        raise GebtError(str(exc)) from None
    print(summary_markdown(rows), end="")
    for p in paths:
        print(f"wrote {p}")
    return 0
