"""Figures and summary tables of run and batch folders (``gebt plot``).

A run folder gets ``figures/test_scores.png`` (the paper's Figure 4 for its task: evolved
and hand-coded box plots over the test) and ``figures/best_tree.png`` (Figure 5: the best
evolved tree). A batch folder gets one figure comparing its sweep points (Figures 1 to 3:
every point's evolved runs pooled over seeds, and the hand-coded runs, side by side),
plus every point's Figure 4, and ``summary.csv`` / ``summary.md``: median, IQR and the
Mann-Whitney U test of evolved against hand-coded final scores, per point.
"""

import json
import pathlib

import numpy as np

from analysis.figures import draw_tree, score_boxes
from analysis.results import find_runs, load_run
from analysis.stats import compare

TASK_TITLES = {"foraging": "Foraging", "transport": "Cooperative transport", "maintenance": "Nest maintenance"}


def run_figures(run_dir, out_dir=None):
    """Figures of one run folder; returns their paths."""
    run = load_run(run_dir)
    out = pathlib.Path(out_dir or pathlib.Path(run_dir) / "figures")
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    task = run["config"]["task"]
    if run["test"]:
        steps, _ = next(iter(run["test"].values()))
        groups = {_label(t): scores for t, (_, scores) in sorted(run["test"].items(), key=lambda kv: kv[0] != "evolved")}
        p = out / "test_scores.png"
        score_boxes(groups, steps, f"{TASK_TITLES.get(task, task)}: evolved vs hand-coded (test)", path=p)
        paths.append(p)
    if run["sampled"]:
        best = min(run["sampled"], key=lambda s: (s.get("arena", 0), s.get("rank", 0)))
        p = out / "best_tree.png"
        draw_tree(best["tree"], f"Best evolved tree ({TASK_TITLES.get(task, task)}, fitness {best['fitness']:.1f})", path=p)
        paths.append(p)
    return paths


def _label(team):
    return {"evolved": "evolved", "handcoded": "hand-coded"}.get(team, team)


def _finals(scores):
    last = scores[:, -1]
    return last[np.isfinite(last)]


def batch_table(batch_dir):
    """Per sweep point: pooled final scores of evolved and hand-coded, compared."""
    root = pathlib.Path(batch_dir)
    points = {}
    for rd in find_runs(root):
        run = load_run(rd)
        point = rd.parent.name if rd.parent.parent.name == "runs" else "run"
        points.setdefault(point, []).append(run)
    rows = []
    for point, runs in sorted(points.items()):
        ev = np.concatenate([_finals(r["test"]["evolved"][1]) for r in runs if "evolved" in r["test"]] or [np.array([])])
        hc = np.concatenate([_finals(r["test"]["handcoded"][1]) for r in runs if "handcoded" in r["test"]] or [np.array([])])
        c = compare(ev, hc)
        rows.append({"point": point, "seeds": len(runs), "task": runs[0]["config"]["task"], **_flat(c)})
    return rows, points


def _flat(c):
    out = {}
    for team in ("evolved", "handcoded"):
        for k in ("n", "median", "q1", "q3", "iqr"):
            out[f"{team}_{k}"] = c[team][k]
    out["mwu_u"], out["mwu_p"] = c["mann_whitney"]["u"], c["mann_whitney"]["p"]
    return out


def batch_figures(batch_dir, out_dir=None, title=None):
    """Figures and summary tables of a batch folder; returns the paths written."""
    from gebt.runfolder import atomic_write, write_csv

    root = pathlib.Path(batch_dir)
    out = pathlib.Path(out_dir or root / "figures")
    out.mkdir(parents=True, exist_ok=True)
    rows, points = batch_table(root)
    if not rows:
        raise ValueError(f"{root}: no finished runs to plot")
    paths = []
    # One comparison figure over the sweep points (pooled over seeds), hand-coded once.
    groups, steps = {}, None
    for point, runs in sorted(points.items()):
        ev = [r["test"]["evolved"] for r in runs if "evolved" in r["test"]]
        if ev:
            steps = ev[0][0]
            groups[point] = np.concatenate([s for _, s in ev])
    hc = [r["test"]["handcoded"][1] for runs in points.values() for r in runs[:1] if "handcoded" in r["test"]]
    if steps is not None:
        if hc:
            groups["hand-coded"] = hc[0]
        batch = json.loads((root / "batch.json").read_text()) if (root / "batch.json").exists() else {}
        name = title or batch.get("title") or "evolved (per sweep point) vs hand-coded"
        p = out / "comparison.png"
        score_boxes(groups, steps, name, path=p)
        paths.append(p)
    for point, runs in sorted(points.items()):
        for rd in runs[:1]:
            for q in run_figures(rd["path"], out / point):
                paths.append(q)
    fields = list(rows[0])
    write_csv(out / "summary.csv", rows, fields)
    atomic_write(out / "summary.md", summary_markdown(rows))
    paths += [out / "summary.csv", out / "summary.md"]
    return paths


def summary_markdown(rows):
    head = "| point | seeds | evolved median [IQR] (n) | hand-coded median [IQR] (n) | Mann-Whitney U | p |\n"
    head += "|---|---|---|---|---|---|\n"
    lines = []
    for r in rows:
        def cell(t):
            if r[f"{t}_n"] == 0:
                return "-"
            return f"{r[f'{t}_median']:.1f} [{r[f'{t}_q1']:.1f}-{r[f'{t}_q3']:.1f}] ({r[f'{t}_n']})"
        p = "-" if r["mwu_p"] is None else f"{r['mwu_p']:.3g}"
        u = "-" if r["mwu_u"] is None else f"{r['mwu_u']:.0f}"
        lines.append(f"| {r['point']} | {r['seeds']} | {cell('evolved')} | {cell('handcoded')} | {u} | {p} |")
    return head + "\n".join(lines) + "\n"


def plot(results_dir, out_dir=None):
    """``gebt plot``: a run folder or a batch folder."""
    root = pathlib.Path(results_dir)
    if (root / "DONE").exists():
        paths = run_figures(root, out_dir)
        run = load_run(root)
        rows = [{"point": "run", "seeds": 1, **_flat(compare(_finals(run["test"]["evolved"][1]),
                                                          _finals(run["test"]["handcoded"][1])))}]
        from gebt.runfolder import atomic_write

        p = pathlib.Path(out_dir or root / "figures") / "summary.md"
        atomic_write(p, summary_markdown(rows))
        return paths + [p], rows
    rows, _ = batch_table(root)
    return batch_figures(root, out_dir), rows
