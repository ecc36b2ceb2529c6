"""The ``gebt`` command line: parse, call, print. Thin on purpose; the work lives elsewhere.

Errors follow :mod:`gebt.errors`: a :class:`~gebt.errors.GebtError` (the user's input) is one
line on stderr and exit status 2; an :class:`~gebt.errors.InternalError` or any other
unexpected exception (a bug in gebt) is its traceback and exit status 1.

One module per subcommand in :mod:`gebt.cli.commands`, one per benchmark target in
:mod:`gebt.cli.benchmarks`.
"""

import argparse
import importlib
import pkgutil
import sys

from gebt.errors import GebtError
from gebt.sim.runtime import quiet_environment

# Taichi prints a banner on import to stdout, which would corrupt --json output.
quiet_environment()


def _command_modules():
    import gebt.cli.commands as package

    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            yield importlib.import_module(f"gebt.cli.commands.{info.name}")


def build_parser():
    parser = argparse.ArgumentParser(
        prog="gebt", description="GEESE-BT: evolve swarm behaviour trees with grammatical evolution."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in _command_modules():
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def _one_line_warnings(message, category, filename, lineno, file=None, line=None):
    return f"gebt: warning: {message}\n"


def one_line(text):
    """An error message on one line: control characters from the user's input (a newline or
    carriage return inside a key, a value, a file's text) are shown escaped."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def main(argv=None):
    import warnings

    warnings.formatwarning = _one_line_warnings
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args._run(args) or 0
    except GebtError as exc:
        print(f"gebt {args.command}: error: {one_line(str(exc))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"gebt {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # Output piped into head and the like: not an error worth a traceback.
        return 0
    except Exception:  # noqa: BLE001 - InternalError or anything unexpected: a bug in gebt
        import traceback

        traceback.print_exc()
        print(f"gebt {args.command}: internal error: this is a bug in gebt, not in your input; "
              "please report it with the traceback above", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
