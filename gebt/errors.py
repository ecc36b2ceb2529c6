"""Errors that the command line reports as one line on stderr with exit status 2."""


class GebtError(Exception):
    """A problem with the user's input: a file, a grammar, a genome, a config value."""


class GrammarError(GebtError):
    """A malformed grammar; the message names the file, the line and the problem."""

    def __init__(self, problem, source="<string>", line=None):
        self.problem, self.source, self.line = problem, source, line
        where = f"{source}:{line}" if line is not None else source
        super().__init__(f"{where}: {problem}")
