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
from analysis.stats import compare, format_p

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


def _pooled(runs, team):
    parts = [r["test"][team] for r in runs if team in r["test"]]
    if not parts:
        return None, None
    return parts[0][0], np.concatenate([p[1] for p in parts])


def batch_figures(batch_dir, out_dir=None, title=None):
    """Figures and summary tables of a batch folder; returns the paths written.

    One figure per sweep group (``batch.json``), one panel per task within it: every point's
    evolved test runs pooled over its seeds, and the hand-coded runs of the same worlds.
    """
    from gebt.runfolder import atomic_write, write_csv

    root = pathlib.Path(batch_dir)
    out = pathlib.Path(out_dir or root / "figures")
    out.mkdir(parents=True, exist_ok=True)
    rows, points = batch_table(root)
    if not rows:
        raise ValueError(f"{root}: no finished runs to plot")
    batch = json.loads((root / "batch.json").read_text()) if (root / "batch.json").exists() else {}
    groups = batch.get("groups") or [{"name": "comparison", "title": title or "evolved vs hand-coded",
                                      "points": sorted(points)}]
    paths, pairwise = [], []
    import matplotlib.pyplot as plt

    for g in groups:
        members = [p for p in g["points"] if p in points]
        if not members:
            continue
        by_task = {}
        for p in members:
            by_task.setdefault(points[p][0]["config"]["task"], []).append(p)
        fig, axes = plt.subplots(len(by_task), 1, figsize=(11, 3.8 * len(by_task)), squeeze=False)
        for ax, (task, pts) in zip(axes[:, 0], by_task.items()):
            panel, steps = {}, None
            for p in pts:
                steps, scores = _pooled(points[p], "evolved")
                if scores is not None:
                    panel[p] = scores
            hc_steps, hc = _pooled(points[pts[0]], "handcoded")
            if hc is not None:
                panel["hand-coded"] = hc
                steps = steps if steps is not None else hc_steps
            if steps is not None:
                score_boxes(panel, steps, f"{g['title']}: {TASK_TITLES.get(task, task)}", ax=ax)
            ref = panel.get(pts[0])
            for p in pts[1:]:
                if ref is not None and p in panel:
                    c = compare(_finals(panel[p]), _finals(ref))["mann_whitney"]
                    pairwise.append({"group": g["name"], "task": task, "point": p, "against": pts[0], **c})
        fig.tight_layout()
        path = out / f"{g['name']}.png"
        fig.savefig(path, dpi=110, bbox_inches="tight")  # keeps the legends outside the axes
        plt.close(fig)
        paths.append(path)
    for point, runs in sorted(points.items()):
        best = max(runs, key=lambda r: np.median(_finals(r["test"]["evolved"][1])) if "evolved" in r["test"] else -1)
        for q in run_figures(best["path"], out / "points" / point):
            paths.append(q)
    write_csv(out / "summary.csv", rows, list(rows[0]))
    text = summary_markdown(rows)
    if pairwise:
        write_csv(out / "pairwise.csv", pairwise, list(pairwise[0]))
        text += "\n" + pairwise_markdown(pairwise)
        paths.append(out / "pairwise.csv")
    atomic_write(out / "summary.md", text)
    paths += [out / "summary.csv", out / "summary.md"]
    return paths


def pairwise_markdown(rows):
    out = "| group | task | point | against | Mann-Whitney U | p |\n|---|---|---|---|---|---|\n"
    for r in rows:
        p = format_p(r["p"])
        u = "-" if r["u"] is None else f"{r['u']:.0f}"
        out += f"| {r['group']} | {r['task']} | {r['point']} | {r['against']} | {u} | {p} |\n"
    return out


def summary_markdown(rows):
    head = "| point | seeds | evolved median [IQR] (n) | hand-coded median [IQR] (n) | Mann-Whitney U | p |\n"
    head += "|---|---|---|---|---|---|\n"
    lines = []
    for r in rows:
        def cell(t):
            if r[f"{t}_n"] == 0:
                return "-"
            return f"{r[f'{t}_median']:.1f} [{r[f'{t}_q1']:.1f}-{r[f'{t}_q3']:.1f}] ({r[f'{t}_n']})"
        p = format_p(r["mwu_p"])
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
