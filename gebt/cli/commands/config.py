"""``gebt config schema|show``: the config's JSON Schema (editor completion) and a resolved config."""

import json
import sys

from gebt.cli.commands import add_set_argument

NAME = "config"
HELP = "print the config's JSON Schema (schema) or a config file resolved with its defaults (show)"


def add_arguments(parser):
    parser.add_argument("action", choices=("schema", "show"),
                        help="schema: the JSON Schema of config files; show: CONFIG resolved (task and preset "
                             "defaults, --set overrides) as YAML")
    parser.add_argument("config", nargs="?", metavar="CONFIG", help="with show: the YAML config file")
    parser.add_argument("-o", "--out", metavar="FILE", help="write to FILE instead of standard output")
    add_set_argument(parser)


def run(args):
    from gebt.config import dump_yaml, json_schema, load_config
    from gebt.errors import GebtError
    from gebt.runfolder import atomic_write

    if args.action == "schema":
        if args.config or args.set:
            raise GebtError("config schema takes no CONFIG and no --set")
        text = json.dumps(json_schema(), indent=1) + "\n"
    else:
        if not args.config:
            raise GebtError("config show needs a CONFIG file")
        text = dump_yaml(load_config(args.config, args.set))
    if args.out:
        atomic_write(args.out, text)
    else:
        sys.stdout.write(text)
    return 0
