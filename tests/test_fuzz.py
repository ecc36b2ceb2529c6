"""A fast subset of the command-line fuzzing (tests/_fuzz.py has the dedicated run)."""

import pytest

from tests._fuzz import KINDS, check, fuzz


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_generated_inputs_end_in_success_or_one_line_errors(kind, tmp_path):
    tally = {}
    fuzz(kind, 60, tmp_path, tally)
    assert sum(tally.values()) >= 30  # hypothesis ran the cases (and some of each outcome below)


def test_the_checker_catches_a_traceback(tmp_path, monkeypatch):
    # The harness must fail on an internal error: plant one.
    import gebt.cli.commands.grammar as grammar

    monkeypatch.setattr(grammar, "run", lambda args: 1 / 0)
    with pytest.raises(AssertionError):
        check(["grammar", "sf"])
