"""``gebt diff A B``: do two run or batch folders hold byte-identical results?"""

NAME = "diff"
HELP = "check that two run or batch folders hold byte-identical test_scores.csv and history.csv in every run"


def add_arguments(parser):
    parser.add_argument("a", metavar="A", help="a run or batch folder")
    parser.add_argument("b", metavar="B", help="another, to compare with A")
    parser.add_argument("--file", action="append", dest="files", metavar="NAME",
                        help="a file of every run folder to compare (repeatable; default: test_scores.csv and history.csv)")
    parser.add_argument("--common", action="store_true",
                        help="compare only the runs both folders hold (say how many each holds alone): "
                             "a rerun of some jobs of a batch against the batch's record")


def run(args):
    import pathlib

    from gebt.errors import GebtError

    for root in (args.a, args.b):
        if not pathlib.Path(root).is_dir():
            raise GebtError(f"no such results folder: {root}")
    from gebt.analysis.diff import FILES, diff_folders, lone_runs

    same, problems = diff_folders(args.a, args.b, tuple(args.files or FILES), common=args.common)
    for line in problems:
        print(line)
    if args.common:
        for root, lone in zip((args.a, args.b), lone_runs(args.a, args.b)):
            if lone:
                print(f"left out (--common): {len(lone)} run(s) only in {root}")
    if problems or not same:
        print(f"differ: {len(problems)} difference(s), {same} identical file(s)")
        return 1
    print(f"identical: {same} file(s)")
    return 0
