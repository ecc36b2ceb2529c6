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

from gebt.analysis.figures import draw_tree, score_boxes
from gebt.analysis.results import load_run
from gebt.analysis.tables import (
    batch_groups,
    batch_table,
    course_markdown,
    course_rows,
    evolution_course,
    evolution_markdown,
    evolution_rows,
    finals,
    flat,
    group_tasks,
    pairwise_markdown,
    pairwise_rows,
    run_comparison,
    summary_markdown,
    team_label,
)

TASK_TITLES = {"foraging": "Foraging", "transport": "Cooperative transport", "maintenance": "Nest maintenance"}


FORMATS = ("png", "pdf", "svg")


def run_figures(run_dir, out_dir=None, fmt="png"):
    """Figures of one run folder (as ``fmt``: png, pdf or svg); returns their paths."""
    run = load_run(run_dir)
    out = pathlib.Path(out_dir or pathlib.Path(run_dir) / "figures")
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    task = run["config"]["task"]
    if run["test"]:
        steps, _ = next(iter(run["test"].values()))
        groups = {team_label(t): scores for t, (_, scores) in sorted(run["test"].items(), key=lambda kv: kv[0] != "evolved")}
        p = out / f"test_scores.{fmt}"
        score_boxes(groups, steps, f"{TASK_TITLES.get(task, task)}: evolved vs hand-coded (test)", path=p)
        paths.append(p)
    if run["sampled"]:
        best = min(run["sampled"], key=lambda s: (s.get("arena", 0), s.get("rank", 0)))
        p = out / f"best_tree.{fmt}"
        draw_tree(best["tree"], f"Best evolved tree ({TASK_TITLES.get(task, task)}, fitness {best['fitness']:.1f})", path=p)
        paths.append(p)
    return paths










def _pooled(runs, team):
    parts = [r["test"][team] for r in runs if team in r["test"]]
    if not parts:
        return None, None
    return parts[0][0], np.concatenate([p[1] for p in parts])


def on_common_steps(series):
    """``{label: (steps, scores [runs, len(steps)])}`` -> (the test steps that every series
    recorded, ``{label: its scores at those steps}``). The points of one panel may record their
    tests at different steps (a preset's own test length): each is shown where all have a score."""
    common = None
    for steps, _ in series.values():
        mine = {int(x) for x in steps}
        common = mine if common is None else common & mine
    common = np.array(sorted(common or ()), dtype=np.int64)
    out = {}
    for label, (steps, scores) in series.items():
        col = {int(x): i for i, x in enumerate(steps)}
        out[label] = np.asarray(scores)[:, [col[x] for x in common]]
    return common, out


def batch_figures(batch_dir, out_dir=None, title=None, fmt="png"):
    """Figures and summary tables of a batch folder; returns (paths written, summary rows).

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
    groups = batch_groups(batch, points, title)
    paths = []
    import matplotlib.pyplot as plt

    for g in groups:
        by_task = group_tasks(g, points)
        if not by_task:
            continue
        fig, axes = plt.subplots(len(by_task), 1, figsize=(11, 3.8 * len(by_task)), squeeze=False)
        for ax, (task, pts) in zip(axes[:, 0], by_task.items()):
            series = {}
            for p in pts:
                steps, scores = _pooled(points[p], "evolved")
                if scores is not None:
                    series[p] = (steps, scores)
            hc_steps, hc = _pooled(points[pts[0]], "handcoded")
            if hc is not None:
                series["hand-coded"] = (hc_steps, hc)
            steps, panel = on_common_steps(series)
            if len(steps):
                score_boxes(panel, steps, f"{g['title']}: {TASK_TITLES.get(task, task)}", ax=ax)
        fig.tight_layout()
        path = out / f"{g['name']}.{fmt}"
        fig.savefig(path, dpi=110, bbox_inches="tight")  # keeps the legends outside the axes
        plt.close(fig)
        paths.append(path)
    for g in groups:
        path = _course_figure(g, points, out, fmt)
        if path is not None:
            paths.append(path)
    for point, runs in sorted(points.items()):
        best = max(runs, key=lambda r: np.median(finals(r["test"]["evolved"][1])) if "evolved" in r["test"] else -1)
        for q in run_figures(best["path"], out / "points" / point, fmt):
            paths.append(q)
    write_csv(out / "summary.csv", rows, list(rows[0]))
    text = summary_markdown(rows)
    pairwise = pairwise_rows(groups, points)
    if pairwise:
        write_csv(out / "pairwise.csv", pairwise, list(pairwise[0]))
        text += "\n" + pairwise_markdown(pairwise)
        paths.append(out / "pairwise.csv")
    evolutions = evolution_rows(groups, points)
    if evolutions:
        # Seed-level figures: every evolution (an arena of a run) is one sample.
        write_csv(out / "evolutions.csv", evolutions, list(evolutions[0]))
        text += "\n" + evolution_markdown(evolutions)
        paths.append(out / "evolutions.csv")
    course = course_rows(groups, points)
    if course:
        write_csv(out / "course.csv", course, list(course[0]))
        text += "\n" + course_markdown(course)
        paths.append(out / "course.csv")
    atomic_write(out / "summary.md", text)
    paths += [out / "summary.csv", out / "summary.md"]
    return paths, rows


def _course_figure(group, points, out, fmt):
    """``<group>_evolution.<fmt>``: the evolving swarms' task score over evolution steps, a
    line per point (median over its runs), a panel per task; None without histories."""
    import matplotlib.pyplot as plt

    panels = {task: {p: evolution_course(points[p]) for p in pts}
              for task, pts in group_tasks(group, points).items()}
    panels = {t: {p: c for p, c in lines.items() if c} for t, lines in panels.items()}
    panels = {t: lines for t, lines in panels.items() if lines}
    if not panels:
        return None
    fig, axes = plt.subplots(len(panels), 1, figsize=(11, 3.2 * len(panels)), squeeze=False)
    for ax, (task, lines) in zip(axes[:, 0], panels.items()):
        for p, c in lines.items():
            ax.plot(list(c), list(c.values()), marker="o" if len(c) < 40 else None, label=p)
        ax.set_title(f"{group['title']}: {TASK_TITLES.get(task, task)}, during evolution")
        ax.set_xlabel("evolution step")
        ax.set_ylabel("evolving swarm's task score (%)")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = out / f"{group['name']}_evolution.{fmt}"
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def plot(results_dir, out_dir=None, fmt="png"):
    """``gebt plot``: a run folder or a batch folder; figures as ``fmt`` (png, pdf, svg)."""
    if fmt not in FORMATS:
        raise ValueError(f"figure format must be one of {', '.join(FORMATS)}, not {fmt!r}")
    root = pathlib.Path(results_dir)
    if (root / "DONE").exists():
        paths = run_figures(root, out_dir, fmt)
        run = load_run(root)
        rows = [{"point": "run", "seeds": 1, **flat(run_comparison(run))}]
        from gebt.runfolder import atomic_write

        p = pathlib.Path(out_dir or root / "figures") / "summary.md"
        atomic_write(p, summary_markdown(rows))
        return paths + [p], rows
    return batch_figures(root, out_dir, fmt=fmt)
