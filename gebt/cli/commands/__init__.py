"""One module per ``gebt`` subcommand.

Each module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``;
``gebt.cli`` finds them all, so adding a command touches no other file.
"""

import json
import sys


def add_set_argument(parser):
    """``--set dotted.key=value``, the same on every command that takes a config."""
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a config key (dotted, value parsed as YAML); repeatable")


def add_threads_argument(parser):
    parser.add_argument("--threads", type=int, metavar="K", help="CPU threads (default: threads)")


def checkpoint_minutes(text):
    """``--checkpoint-minutes`` values: minutes, at least 0; an argparse ``type``."""
    import argparse

    try:
        minutes = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of minutes: {text!r}") from None
    if not minutes >= 0 or minutes == float("inf"):
        raise argparse.ArgumentTypeError(f"expected minutes of at least 0 (0: no checkpoints), got {text!r}")
    return minutes


def add_checkpoint_argument(parser):
    """``--checkpoint-minutes M``, the same on every command that writes run folders."""
    from gebt.evolution.checkpoint import DEFAULT_MINUTES

    parser.add_argument("--checkpoint-minutes", type=checkpoint_minutes, default=None, metavar="M",
                        help=f"save the evolution into its run folder every M minutes, and go on from there when "
                             f"the run is started again after an interruption (default {DEFAULT_MINUTES:g}; "
                             "0: no checkpoints)")


def agent_counts(text):
    """``--agents`` values: swarm sizes separated by commas or spaces, in any number notation
    (``1e3,1e4`` or ``1000 10000``); an argparse ``type``."""
    import argparse

    try:
        sizes = [int(float(s)) for s in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a list of numbers: {text!r}") from None
    if not sizes or min(sizes) < 1:
        raise argparse.ArgumentTypeError(f"expected swarm sizes of at least 1, got {text!r}")
    return sizes


def add_agents_argument(parser, default, help):
    """``--agents 1e3,1e4 ...`` (one or several words), the same on every command that sizes swarms."""
    parser.add_argument("--agents", type=agent_counts, nargs="+", default=[list(default)], metavar="N[,N...]",
                        help=help)


def agents_of(args):
    """The swarm sizes given to :func:`add_agents_argument`, flattened."""
    return [n for group in args.agents for n in group]


def print_json(obj):
    """One JSON object on one line of stdout (what every ``--json`` prints)."""
    json.dump(obj, sys.stdout)
    sys.stdout.write("\n")


def write_result_folder(out, name, rows, fields, draw, config, overrides, extra_files=None, **meta):
    """A ``gebt scale`` / ``gebt profile`` result folder: ``NAME.csv`` of ``rows``,
    ``meta.json`` (the command, machine, versions, ``meta``), any ``extra_files`` (name ->
    JSON object) and the plot ``NAME.png`` drawn by ``draw(path)``; returns the paths."""
    import pathlib

    from gebt.provenance import result_meta
    from gebt.runfolder import write_csv, write_json

    out = pathlib.Path(out)
    paths = [out / f"{name}.csv"]
    write_csv(paths[0], rows, fields)
    for file, obj in (extra_files or {}).items():
        write_json(out / file, obj)
        paths.append(out / file)
    write_json(out / "meta.json", result_meta(config, overrides, **meta))
    draw(out / f"{name}.png")
    return paths + [out / "meta.json", out / f"{name}.png"]
