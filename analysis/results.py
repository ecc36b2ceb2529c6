"""Reading run and batch folders (the only input of the analysis package).

A run folder (written by ``gebt run``) holds ``config.yaml``, ``meta.json``,
``history.csv`` (evolution records), ``test_scores.csv`` (columns team, run, step, score;
team is ``evolved`` or ``handcoded``), ``summary.json``, ``sampled/`` (trees as JSON and DOT)
and ``DONE``. A batch folder holds ``batch.json`` and one run folder per point and seed
under ``runs/``.
"""

import csv
import json
import pathlib

import numpy as np


class NotARunFolder(ValueError):
    pass


def is_run(path):
    return (pathlib.Path(path) / "DONE").exists()


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_scores(run_dir, arenas=False):
    """{team: (steps [T], scores [runs, T])} from a run's test_scores.csv (a row per
    (arena, run): every evolution arena's test runs are runs of the team). With ``arenas``
    the tuples carry a third item, the arena of every row (-1 where the team has none)."""
    rows = read_csv(pathlib.Path(run_dir) / "test_scores.csv")
    out = {}
    for team in sorted({r["team"] for r in rows}):
        mine = [r for r in rows if r["team"] == team]
        steps = sorted({int(r["step"]) for r in mine})
        runs = sorted({(_arena(r), int(r["run"])) for r in mine})
        col = {s: i for i, s in enumerate(steps)}
        row = {r: i for i, r in enumerate(runs)}
        scores = np.full((len(runs), len(steps)), np.nan)
        for r in mine:
            scores[row[(_arena(r), int(r["run"]))], col[int(r["step"])]] = float(r["score"])
        out[team] = (np.array(steps), scores) + ((np.array([a for a, _ in runs], np.int64),) if arenas else ())
    return out


def _arena(row):
    a = row.get("arena", "")
    return int(a) if a not in ("", None) else -1


def load_run(run_dir):
    """Everything a run folder holds, as Python objects."""
    d = pathlib.Path(run_dir)
    if not is_run(d):
        raise NotARunFolder(f"{d} is not a finished run folder (no DONE marker)")
    import yaml

    run = {
        "path": d,
        "config": yaml.safe_load((d / "config.yaml").read_text()),
        "meta": json.loads((d / "meta.json").read_text()),
        "summary": json.loads((d / "summary.json").read_text()) if (d / "summary.json").exists() else {},
        "history": read_csv(d / "history.csv") if (d / "history.csv").exists() else [],
        "test": test_scores(d) if (d / "test_scores.csv").exists() else {},
        "test_arenas": {t: v[2] for t, v in test_scores(d, arenas=True).items()} if (d / "test_scores.csv").exists() else {},
        "sampled": [json.loads(p.read_text()) for p in sorted((d / "sampled").glob("*.json"))]
        if (d / "sampled").exists() else [],
    }
    return run


def find_runs(root):
    """Every finished run folder at or below root, in a stable order."""
    root = pathlib.Path(root)
    if is_run(root):
        return [root]
    return sorted(p.parent for p in root.rglob("DONE") if (p.parent / "meta.json").exists())
