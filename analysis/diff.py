"""Do two run or batch folders hold the same results, byte for byte?

A run is a pure function of its config and seed, so the same batch run twice, by two
revisions that should not change results, or in another order, must write the same
``test_scores.csv`` and ``history.csv`` in every run folder. Timings (``meta.json``) and
anything derived from them are left out on purpose. A gzipped copy (``history.csv.gz``, as
a record kept in git holds them) is compared by its contents, so a record can be checked
against the runs it was made from.
"""

import gzip
import hashlib
import pathlib

from gebt.analysis.results import csv_file, find_runs

FILES = ("test_scores.csv", "history.csv")


def _digest(path):
    data = path.read_bytes()
    return hashlib.sha256(gzip.decompress(data) if path.suffix == ".gz" else data).hexdigest()


def _runs(root):
    return {p.relative_to(root).as_posix() or ".": p for p in find_runs(root)}


def _lone(runs_a, runs_b):
    return sorted(runs_a.keys() - runs_b.keys()), sorted(runs_b.keys() - runs_a.keys())


def lone_runs(a, b):
    """The finished runs (their paths below each root) that only ``a`` holds, and those that
    only ``b`` holds, each sorted."""
    return _lone(_runs(pathlib.Path(a)), _runs(pathlib.Path(b)))


def diff_folders(a, b, files=FILES, common=False):
    """Compare every finished run below folders ``a`` and ``b``, matched by their path below
    each root. Returns ``(same, problems)``: the number of (run, file) pairs that are
    byte-identical, and one line per difference (a run or file on one side only, or bytes that
    differ), sorted. No problems and at least one pair compared means the folders agree.
    With ``common``, a run that only one folder holds is no difference: only the runs both
    hold are compared (a rerun of some jobs of a batch against the batch's record)."""
    a, b = pathlib.Path(a), pathlib.Path(b)
    runs_a, runs_b = _runs(a), _runs(b)
    problems = []
    if not common:
        only_a, only_b = _lone(runs_a, runs_b)
        problems += [f"{rel}: only in {a}" for rel in only_a] + [f"{rel}: only in {b}" for rel in only_b]
    same = 0
    for rel in sorted(runs_a.keys() & runs_b.keys()):
        for name in files:
            fa, fb = csv_file(runs_a[rel], name), csv_file(runs_b[rel], name)
            if fa is None and fb is None:
                continue
            if (fa is None) != (fb is None):
                problems.append(f"{rel}/{name}: only in {a if fa else b}")
            elif _digest(fa) != _digest(fb):
                problems.append(f"{rel}/{name}: differs")
            else:
                same += 1
    return same, sorted(problems)
