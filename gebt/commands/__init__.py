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


def print_json(obj):
    """One JSON object on one line of stdout (what every ``--json`` prints)."""
    json.dump(obj, sys.stdout)
    sys.stdout.write("\n")
