"""Reading run and batch folders (the only input of the analysis package).

A run folder (written by ``gebt run``) holds ``config.yaml``, ``meta.json``,
``history.csv`` (evolution records), ``test_scores.csv`` (columns team, run, step, score;
team is ``evolved`` or ``handcoded``), ``summary.json``, ``sampled/`` (trees as JSON and DOT)
and ``DONE``. A batch folder holds ``batch.json`` and one run folder per point and seed
under ``runs/``. Any of the CSV files may be gzipped instead (``test_scores.csv.gz``: a
record kept in git, such as docs/study), and ``sampled/`` may be one ``sampled.json.gz``
(the list of its JSON objects); every reader here takes either.
"""

import csv
import gzip
import json
import pathlib

import numpy as np


class NotARunFolder(ValueError):
    pass


def is_run(path):
    """True if ``path`` is a finished run folder (it holds ``DONE``)."""
    return (pathlib.Path(path) / "DONE").exists()


def csv_file(folder, name):
    """``folder/name``, or ``folder/name.gz`` where only the gzipped copy is there; None if
    neither is."""
    path = pathlib.Path(folder) / name
    for p in (path, path.with_name(path.name + ".gz")):
        if p.exists():
            return p
    return None


def read_csv(path):
    """The rows of a CSV file (plain or gzipped, by its ``.gz`` suffix) as dicts of strings
    (``to_frame`` gives typed tables)."""
    path = pathlib.Path(path)
    opener = gzip.open if path.suffix == ".gz" else open
    with opener(path, "rt", newline="") as fh:
        return list(csv.DictReader(fh))


def read_test_scores(run_dir, arenas=False):
    """{team: (steps [T], scores [runs, T])} from a run's test_scores.csv (a row per
    (arena, run): every evolution arena's test runs are runs of the team). With ``arenas``
    the tuples carry a third item, the arena of every row (-1 where the team has none)."""
    rows = read_csv(csv_file(run_dir, "test_scores.csv") or pathlib.Path(run_dir) / "test_scores.csv")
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

    scores = csv_file(d, "test_scores.csv")
    test = read_test_scores(d, arenas=True) if scores else {}  # one read: (steps, scores, arenas) a team
    history = csv_file(d, "history.csv")
    run = {
        "path": d,
        "config": yaml.safe_load((d / "config.yaml").read_text()),
        "meta": json.loads((d / "meta.json").read_text()),
        "summary": json.loads((d / "summary.json").read_text()) if (d / "summary.json").exists() else {},
        "history": read_csv(history) if history else [],
        "test": {t: v[:2] for t, v in test.items()},
        "test_arenas": {t: v[2] for t, v in test.items()},
        "sampled": _sampled(d),
    }
    return run


def _sampled(d):
    """The sampled trees' JSON objects, in file order: from ``sampled/*.json``, or from the one
    ``sampled.json.gz`` (a list of them) that a record kept in git holds instead."""
    if (d / "sampled").exists():
        return [json.loads(p.read_text()) for p in sorted((d / "sampled").glob("*.json"))]
    if (d / "sampled.json.gz").exists():
        return json.loads(gzip.decompress((d / "sampled.json.gz").read_bytes()))
    return []


def find_runs(root):
    """Every finished run folder at or below root, in a stable order."""
    root = pathlib.Path(root)
    if is_run(root):
        return [root]
    return sorted(p.parent for p in root.rglob("DONE") if (p.parent / "meta.json").exists())


# -- batch tables --------------------------------------------------------------------------------

RUNS_CSV = "runs.csv"
TABLES = ("runs", "test_scores", "history")


def _point_keys(batch_dir):
    """{point: {swept key: value}} from batch.json (written by gebt batch)."""
    path = pathlib.Path(batch_dir) / "batch.json"
    if not path.exists():
        return {}
    keys = {}
    for group in json.loads(path.read_text()).get("groups", []):
        keys.update(group.get("point_keys", {}))
    return keys


def _run_ids(batch_dir, run_dir):
    """(point, seed) of a run folder ``runs/<point>/seed-<seed>`` (a lone run: its folder name)."""
    run_dir = pathlib.Path(run_dir)
    seed = run_dir.name[5:] if run_dir.name.startswith("seed-") else ""
    point = run_dir.parent.name if seed and run_dir.parent.parent.name == "runs" else run_dir.name
    return point, seed


def runs_rows(batch_dir):
    """One row (a dict) per finished run of a batch or run folder: the point, each swept key,
    the seed, the final-score median and quartiles of the evolved and hand-coded teams, the
    Mann-Whitney U and p, the run's timings and versions, and its folder."""
    batch_dir = pathlib.Path(batch_dir)
    keys = _point_keys(batch_dir)
    swept = list(dict.fromkeys(k for ks in keys.values() for k in ks))
    rows = []
    for d in find_runs(batch_dir):
        meta = json.loads((d / "meta.json").read_text())
        summary = json.loads((d / "summary.json").read_text()) if (d / "summary.json").exists() else {}
        point, _ = _run_ids(batch_dir, d)
        row = {"point": point}
        row.update({k: keys.get(point, {}).get(k, "") for k in swept})
        row.update({"seed": meta.get("seed"), "task": meta.get("task"), "preset": meta.get("preset")})
        finals = summary.get("final_scores", {})
        for team in ("evolved", "handcoded"):
            s = finals.get(team, {})
            row.update({f"{team}_n": s.get("n"), f"{team}_median": s.get("median"), f"{team}_q1": s.get("q1"),
                        f"{team}_q3": s.get("q3")})
        mw = finals.get("mann_whitney", {})
        row.update({"mann_whitney_u": mw.get("u"), "p": mw.get("p")})
        evo = summary.get("evolution", {})
        trials = evo.get("arenas")
        row.update({"evolution_task_score": evo.get("task_score"),
                    "learning_trials": len(trials) if trials is not None else None,
                    "learning_successes": sum(a["learning_success"] for a in trials) if trials is not None else None})
        t = meta.get("timings", {})
        row.update({"evolution_s": t.get("evolution_s"), "test_s": t.get("test_s"), "wall_s": meta.get("wall_s"),
                    "threads": meta.get("threads")})
        row.update({f"{name}_version": v for name, v in meta.get("versions", {}).items()})
        row.update({"git": meta.get("git"), "path": str(d.relative_to(batch_dir)) if d != batch_dir else "."})
        rows.append(row)
    return rows


def to_frame(folder, table="runs"):
    """A batch (or run) folder's table as a pandas DataFrame with proper dtypes:

    - ``runs``: one row per run (see :func:`runs_rows`);
    - ``test_scores``: every test record of every run (team, arena, run, step, score), with
      the run's point, swept keys and seed;
    - ``history``: every evolution record of every run, likewise.

    Needs pandas (``pip install 'gebt[analysis]'``)."""
    if table not in TABLES:
        raise ValueError(f"table must be one of {', '.join(TABLES)}, not {table!r}")
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("to_frame needs pandas: pip install 'gebt[analysis]'") from None
    folder = pathlib.Path(folder)
    runs = runs_rows(folder)
    if table == "runs":
        frame = pd.DataFrame(runs)
    else:
        parts = []
        for row in runs:
            path = csv_file(folder / row["path"], f"{table}.csv")
            if path is None:
                continue
            part = pd.read_csv(path)  # pandas reads a .gz by its suffix
            ids = {k: v for k, v in row.items() if k not in ("path",) and not k.endswith(("_median", "_q1", "_q3", "_n",
                                                                                           "_s", "_version"))
                   and k not in ("mann_whitney_u", "p", "threads", "git", "evolution_task_score", "learning_trials",
                                 "learning_successes")}
            for k, v in reversed(list(ids.items())):
                part.insert(0, k, v)
            parts.append(part)
        frame = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()
    return _typed(frame, pd)


def _typed(frame, pd):
    """Numbers as numbers (integers where every value is whole), text as strings, team and
    point as categories."""
    for col in frame.columns:
        if frame[col].dtype == object:
            num = pd.to_numeric(frame[col], errors="coerce")
            if num.notna().sum() == frame[col].notna().sum() and frame[col].notna().any():
                frame[col] = num
            elif col in ("team", "point", "task", "preset"):
                frame[col] = frame[col].astype("category")
            else:
                frame[col] = frame[col].astype("string")
        real = col in ("score", "mann_whitney_u", "p") or col.endswith(("_median", "_q1", "_q3", "_s", "_score",
                                                                          "_fitness", "_size"))
        if frame[col].dtype.kind == "f" and not real and (frame[col].dropna() % 1 == 0).all():
            # Whole numbers stay integers; a gap (a hand-coded row's arena) makes them nullable.
            frame[col] = frame[col].astype("int64" if frame[col].notna().all() else "Int64")
    for col in ("team", "point", "task", "preset"):
        if col in frame.columns and frame[col].dtype != "category":
            frame[col] = frame[col].astype("category")
    return frame
