"""The error policy: whose fault it is decides the exception, and so what the user sees.

:class:`GebtError` is raised only for what the user gave: a file, a command-line flag, a
config key or value, a tree, a grammar, a genome (and the environment they run in: a
missing optional package, no display, no device). The message says what to change. The
command line (:func:`gebt.cli.main`) prints it as one line, ``gebt COMMAND: error: ...``,
on standard error and exits with status 2, without a traceback.

:class:`InternalError` is raised when one of gebt's own checks fails: an invariant of its
data structures (a forest, a compiled program, the program store), an argument one part
of gebt passed to another, two implementations that must agree and do not. That is a bug
in gebt, not something the user can fix; the command line prints the full traceback, a
one-line note that this is a bug in gebt, and exits with status 1. Any other unexpected
exception is reported the same way.
"""


class GebtError(Exception):
    """A problem with the user's input: a file, a flag, a config value, a tree, a genome.
    The command line prints it as one line and exits with status 2."""


class InternalError(RuntimeError):
    """A failed internal check: a bug in gebt, never the user's input. The command line
    prints its traceback and exits with status 1."""


class GrammarError(GebtError):
    """A malformed grammar; the message names the file, the line and the problem."""

    def __init__(self, problem, source="<string>", line=None):
        self.problem, self.source, self.line = problem, source, line
        where = f"{source}:{line}" if line is not None else source
        super().__init__(f"{where}: {problem}")


def read_text(path, what, missing=None):
    """The text of a file the user named, or ``-`` for standard input; any problem is one
    GebtError naming ``what`` the file was meant to be ("config file", "grammar", ...)."""
    import pathlib
    import sys

    if str(path) == "-":
        return sys.stdin.read()
    p = pathlib.Path(path)
    if not p.exists():
        raise GebtError(missing or f"{what} not found: {path}")
    if p.is_dir():
        raise GebtError(f"{what} {path} is a directory, not a file")
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise GebtError(f"cannot read {what} {path}: not a text file") from None
    except OSError as exc:
        raise GebtError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
