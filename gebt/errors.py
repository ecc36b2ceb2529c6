"""Errors that the command line reports as one line on stderr with exit status 2."""


class GebtError(Exception):
    """A problem with the user's input: a file, a grammar, a genome, a config value."""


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
