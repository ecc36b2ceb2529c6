"""Coverage in every Python process of the baseline run, children included (tests/mutation).

On ``PYTHONPATH`` only while ``tests/mutation/run.py`` maps which tests execute which lines.
A child process (a spawned worker, a CLI run in a subprocess) inherits ``PYTEST_CURRENT_TEST``
from the test that started it: its lines are put down to that test."""

import os

if os.environ.get("COVERAGE_PROCESS_START"):
    import coverage

    _cov = coverage.process_startup()
    _node = os.environ.get("PYTEST_CURRENT_TEST", "").rsplit(" ", 1)[0]
    if _cov is not None and _node:
        _cov.switch_context(_node)
