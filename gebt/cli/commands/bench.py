"""``gebt bench TARGET [--json]``: the benchmark commands (one module per target)."""

import importlib
import pkgutil

NAME = "bench"
HELP = "measure throughput (mapping, bt, world, evolve), replay overhead and the paper batch's time; --json for machine-readable output"


def _targets():
    import gebt.cli.benchmarks as package

    names = sorted(m.name for m in pkgutil.iter_modules(package.__path__) if not m.name.startswith("_"))
    return {name: importlib.import_module(f"gebt.cli.benchmarks.{name}") for name in names}


def add_arguments(parser):
    sub = parser.add_subparsers(dest="target", metavar="TARGET", required=True)
    for name, module in _targets().items():
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        p.add_argument("--json", action="store_true", help="print one JSON document instead of a table")
        if hasattr(module, "add_arguments"):
            module.add_arguments(p)
        p.set_defaults(_bench=module.run)


def run(args):
    return args._bench(args)
