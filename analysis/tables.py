"""The summary tables of run and batch folders: what ``gebt plot`` and ``gebt report`` print.

A *final score* is a test run's task score at its last recorded step. Per sweep point the
evolved runs of every seed are pooled, and so are the hand-coded runs; a row gives each
team's median, quartiles and count, and the two-sided Mann-Whitney U test of evolved against
hand-coded (:mod:`gebt.analysis.stats`). The same rows are written as CSV (``summary.csv``),
Markdown (``summary.md``, printed by ``gebt plot``) and HTML (``gebt report``).
"""

import html
import pathlib

import numpy as np

from gebt.analysis.delivery import delivery_trees
from gebt.analysis.results import find_runs, load_run
from gebt.analysis.stats import compare, format_p, p_text

TEAMS = ("evolved", "handcoded")
STATS = ("n", "median", "q1", "q3", "iqr")


def team_label(team):
    return {"evolved": "evolved", "handcoded": "hand-coded"}.get(team, team)


def finals(scores):
    """The final score of every test run (rows of a [runs, steps] array), NaN-free."""
    last = scores[:, -1]
    return last[np.isfinite(last)]


def team_finals(runs, team):
    """The pooled final scores of ``team`` over loaded runs."""
    parts = [finals(r["test"][team][1]) for r in runs if team in r["test"]]
    return np.concatenate(parts) if parts else np.array([])


def run_comparison(run):
    """compare() of a loaded run's evolved and hand-coded final scores."""
    return compare(team_finals([run], "evolved"), team_finals([run], "handcoded"))


def evolution_medians(runs):
    """Per evolution (an arena of a run) of the loaded runs: the median final score of the
    test runs of its sampled trees, in run and arena order (the unit of a seed-level study)."""
    out = []
    for r in runs:
        if "evolved" not in r["test"]:
            continue
        last = finals_with_arena(r["test"]["evolved"][1], r["test_arenas"]["evolved"])
        for a in sorted(last):
            out.append(float(np.median(last[a])))
    return np.array(out)


def finals_with_arena(scores, arenas):
    """{arena: final scores of its test runs}."""
    last = scores[:, -1]
    ok = np.isfinite(last)
    return {int(a): last[ok & (arenas == a)] for a in np.unique(arenas[ok])}


def learning_trials(runs, key="learning_success"):
    """Per learning trial (an arena of a run) of the loaded runs: whether it succeeded, as
    summary.json's ``evolution.arenas`` says (``learning_success``: the evolving swarm's task
    score above 5 % at the end of evolution; ``delivered_success``: the weight it delivered
    during evolution above 5 %, BeTr-GEESE's measure). Runs written before an entry existed
    give none for it."""
    return [bool(a[key]) for a in _arenas(runs) if key in a]


def _arenas(runs):
    """summary.json's ``evolution.arenas`` entries of the loaded runs, one per trial."""
    return [a for r in runs for a in r.get("summary", {}).get("evolution", {}).get("arenas", [])]


def lost_trials(runs):
    """The learning trials of the loaded runs that delivered more than 5 % during evolution
    and still ended at 5 % or less (the food they brought in went out of its goal again):
    (how many, out of how many trials report both measures)."""
    pairs = [(a["delivered_success"], a["learning_success"]) for a in _arenas(runs)
             if "delivered_success" in a and "learning_success" in a]
    return sum(moved and not won for moved, won in pairs), len(pairs)


def binomial_interval(k, n):
    """The Wilson score interval, 95 %, of a proportion k / n: (low, high); (None, None) for
    n = 0."""
    if n == 0:
        return (None, None)
    from scipy.stats import binomtest

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=0.95, method="wilson")
    return (float(ci.low), float(ci.high))


def evolution_rows(groups, points):
    """Per group, task and point: the learning trials' success rate with its 95 % interval
    (and by the weight delivered, ``delivered_*``, where the runs report it), the evolutions' test medians (median, IQR), the fraction of evolutions above 0 with its
    95 % interval, and the Mann-Whitney U test against the group's first point of that task."""
    rows = []
    for g in groups:
        for task, pts in group_tasks(g, points).items():
            ref = evolution_medians(points[pts[0]])
            for p in pts:
                med = evolution_medians(points[p])
                s = compare(med, [])["evolved"]
                k = int((med > 0).sum())
                lo, hi = binomial_interval(k, len(med))
                mw = compare(med, ref)["mann_whitney"] if p != pts[0] else {"u": None, "p": None}
                trials = learning_trials(points[p])
                won = sum(trials)
                slo, shi = binomial_interval(won, len(trials))
                moved = learning_trials(points[p], "delivered_success")
                dlo, dhi = binomial_interval(sum(moved), len(moved))
                lost, paired = lost_trials(points[p])
                rows.append({"group": g["name"], "task": task, "point": p, "learning_trials": len(trials),
                             "learning_successes": won, "success_rate": won / len(trials) if trials else None,
                             "success_lo": slo, "success_hi": shi, "evolutions": len(med),
                             "median": s["median"], "q1": s["q1"], "q3": s["q3"], "above_0": k,
                             "fraction_above_0": k / len(med) if len(med) else None, "fraction_lo": lo,
                             "fraction_hi": hi, "against": pts[0], "mwu_u": mw["u"], "mwu_p": mw["p"],
                             "delivered_trials": len(moved), "delivered_successes": sum(moved),
                             "delivered_lo": dlo, "delivered_hi": dhi,
                             "lost_trials": lost if paired else None})
    return rows


def evolution_course(runs):
    """The evolving swarm's task score over evolution, per step recorded: {step: median over
    the runs of their history's ``task_score`` (each the mean over the run's arenas)}."""
    by_step = {}
    for r in runs:
        for rec in r.get("history", []):
            if rec.get("task_score") not in (None, ""):
                by_step.setdefault(int(rec["step"]), []).append(float(rec["task_score"]))
    return {step: float(np.median(v)) for step, v in sorted(by_step.items())}


def generation_steps(run):
    """Agent-steps of a run's evolution per genetic step at its last record: how many steps a
    generation lasts on average (None where the run's config does not say its swarm's size,
    or where nothing bred)."""
    cfg, last = run["config"], run["history"][-1]
    agents = (cfg.get("evolution") or {}).get("agents") or (cfg.get("agents") or {}).get("count")
    gsteps = float(last["genetic_steps"])
    if not agents or gsteps <= 0:
        return None
    tiles = (cfg.get("world") or {}).get("tiles") or [1, 1]
    return int(cfg.get("arenas") or 1) * int(tiles[0]) * int(tiles[1]) * int(agents) * int(last["step"]) / gsteps


def course_rows(groups, points):
    """Per group, task and point with an evolution history: the runs, the genetic steps of a
    run, all its arenas together (median over the runs of the last record's cumulative count),
    the evolving swarm's task score at the last record (median over the runs), how long a
    generation lasts (:func:`generation_steps`, median over the runs), and how many of the
    sampled trees hold both halves of a delivery (:mod:`gebt.analysis.delivery`)."""
    rows = []
    for g in groups:
        for task, pts in group_tasks(g, points).items():
            for p in pts:
                last = [r["history"][-1] for r in points[p] if r.get("history")]
                if not last:
                    continue
                lives = [g for g in (generation_steps(r) for r in points[p] if r.get("history")) if g is not None]
                sampled, deliver = delivery_trees(points[p], task)
                rows.append({"group": g["name"], "task": task, "point": p, "runs": len(last),
                             "last_step": int(np.median([int(h["step"]) for h in last])),
                             "genetic_steps": float(np.median([float(h["genetic_steps"]) for h in last])),
                             "task_score": float(np.median([float(h["task_score"]) for h in last])),
                             "generation_steps": float(np.median(lives)) if lives else None,
                             "sampled_trees": sampled, "delivery_trees": deliver})
    return rows


def course_markdown(rows):
    out = ("| group | task | point | runs | genetic steps of a run (all its arenas) | evolving swarm's task score at "
           "its last record (step) | steps a generation lasts (agent-steps per genetic step) | sampled trees "
           "with both halves of a delivery |\n|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        n, k = r.get("sampled_trees"), r.get("delivery_trees")
        trees = f"{k}/{n} = {100 * k / n:.0f} %" if n else "-"
        life = r.get("generation_steps")
        life = "-" if life is None else f"{life:,.1f}"
        out += (f"| {r['group']} | {r['task']} | {r['point']} | {r['runs']} | {r['genetic_steps']:,.0f} | "
                f"{r['task_score']:.2f} % ({r['last_step']}) | {life} | {trees} |\n")
    return out


def evolution_markdown(rows):
    out = ("| group | task | point | learning success (95 % interval) | evolutions | median [IQR] of their test "
           "medians | above 0 (95 % interval) | against | Mann-Whitney U | p | delivered above 5 % (95 % interval) | "
           "delivered above 5 %, ended at 5 % or less |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        if not r["evolutions"]:
            continue
        frac = _fraction(r["above_0"], r["evolutions"], r["fraction_lo"], r["fraction_hi"])
        won = _fraction(r.get("learning_successes"), r.get("learning_trials"), r.get("success_lo"), r.get("success_hi"))
        vs = "-" if r["mwu_u"] is None else r["against"]
        moved = _fraction(r.get("delivered_successes"), r.get("delivered_trials"), r.get("delivered_lo"),
                          r.get("delivered_hi"))
        lost = "-" if r.get("lost_trials") in (None, "") else f"{r['lost_trials']}/{r['delivered_trials']}"
        out += (f"| {r['group']} | {r['task']} | {r['point']} | {won} | {r['evolutions']} | {r['median']:.1f} "
                f"[{r['q1']:.1f}-{r['q3']:.1f}] | {frac} | {vs} | {_u(r['mwu_u'])} | {format_p(r['mwu_p'])} | {moved} | {lost} |\n")
    return out


def _fraction(k, n, lo, hi):
    """``k/n = f % (lo-hi %)``, or ``-`` without trials."""
    if not n:
        return "-"
    return f"{k}/{n} = {100 * k / n:.0f} % ({100 * lo:.0f}-{100 * hi:.0f} %)"


def flat(c):
    """A compare() result as one flat table row."""
    out = {}
    for team in TEAMS:
        for k in STATS:
            out[f"{team}_{k}"] = c[team][k]
    out["mwu_u"], out["mwu_p"] = c["mann_whitney"]["u"], c["mann_whitney"]["p"]
    return out


def batch_points(batch_dir):
    """{sweep point: [loaded runs]} of a batch folder (``runs/<point>/seed-<s>``); a lone run
    folder is the point ``run``."""
    points = {}
    for rd in find_runs(pathlib.Path(batch_dir)):
        point = rd.parent.name if rd.parent.parent.name == "runs" else "run"
        points.setdefault(point, []).append(load_run(rd))
    return points


def batch_table(batch_dir):
    """Per sweep point (sorted by name): pooled final scores of evolved and hand-coded,
    compared. Returns (rows, points)."""
    points = batch_points(batch_dir)
    rows = []
    for point, runs in sorted(points.items()):
        c = compare(team_finals(runs, "evolved"), team_finals(runs, "handcoded"))
        rows.append({"point": point, "seeds": len(runs), "task": point_task(runs), **flat(c)})
    return rows, points


def batch_groups(batch, points, title=None):
    """The sweep groups of a batch (``batch.json``), or one group of every point."""
    return batch.get("groups") or [{"name": "comparison", "title": title or "evolved vs hand-coded",
                                    "points": sorted(points)}]


def group_tasks(group, points):
    """{task: [the group's points of that task, in the group's order]} (finished points only)."""
    by_task = {}
    for p in group["points"]:
        if p in points:
            by_task.setdefault(point_task(points[p]), []).append(p)
    return by_task


def point_task(runs):
    """The task of a sweep point's runs (one task: a point is one config)."""
    (task,) = {r["config"]["task"] for r in runs}
    return task


def pairwise_rows(groups, points):
    """Per group and task, every point's pooled evolved final scores against the first
    point's (the Mann-Whitney U test of the paper's Figures 1-3)."""
    rows = []
    for g in groups:
        for task, pts in group_tasks(g, points).items():
            ref = team_finals(points[pts[0]], "evolved")
            for p in pts[1:]:
                mw = compare(team_finals(points[p], "evolved"), ref)["mann_whitney"]
                rows.append({"group": g["name"], "task": task, "point": p, "against": pts[0], **mw})
    return rows


def _cell(r, team):
    if r[f"{team}_n"] == 0:
        return "-"
    return f"{r[f'{team}_median']:.1f} [{r[f'{team}_q1']:.1f}-{r[f'{team}_q3']:.1f}] ({r[f'{team}_n']})"


def _u(u):
    return "-" if u is None else f"{u:.0f}"


SUMMARY_HEAD = ("point", "seeds", "evolved median [IQR] (n)", "hand-coded median [IQR] (n)", "Mann-Whitney U", "p")


def summary_markdown(rows):
    lines = ["| " + " | ".join(SUMMARY_HEAD) + " |", "|" + "---|" * len(SUMMARY_HEAD)]
    for r in rows:
        cells = (r["point"], r["seeds"], _cell(r, "evolved"), _cell(r, "handcoded"), _u(r["mwu_u"]), format_p(r["mwu_p"]))
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"


def pairwise_markdown(rows):
    out = "| group | task | point | against | Mann-Whitney U | p |\n|---|---|---|---|---|---|\n"
    for r in rows:
        out += f"| {r['group']} | {r['task']} | {r['point']} | {r['against']} | {_u(r['u'])} | {format_p(r['p'])} |\n"
    return out


def esc(x):
    return html.escape(str(x), quote=True)


def num(v, fmt="{:.2f}"):
    """A number for an HTML cell ("-" when missing or not finite)."""
    if v is None:
        return "-"
    if isinstance(v, float) and not np.isfinite(v):
        return "-"
    return fmt.format(v) if isinstance(v, (int, float)) else esc(v)


def summary_html(rows):
    head = "<th class=l>" + "</th><th>".join(esc(h) for h in SUMMARY_HEAD) + "</th>"
    body = "".join(
        f"<tr><td class=l>{esc(r['point'])}</td><td>{r['seeds']}</td><td>{_cell(r, 'evolved')}</td>"
        f"<td>{_cell(r, 'handcoded')}</td><td>{num(r['mwu_u'], '{:.0f}')}</td><td>{esc(format_p(r['mwu_p']))}</td></tr>"
        for r in rows)
    return f"<table class=summary><tr>{head}</tr>{body}</table>"


def scores_html(c):
    """A compare() result as an HTML table (a row per team) and the U test in a sentence."""
    rows = []
    for team in TEAMS:
        s = c[team]
        iqr = "-" if s["n"] == 0 else f"{s['q1']:.2f} - {s['q3']:.2f}"
        rows.append(f"<tr><td class=l>{esc(team_label(team))}</td><td>{s['n']}</td><td>{num(s['median'])}</td>"
                    f"<td>{iqr}</td><td>{num(s['mean'])}</td></tr>")
    mw = c["mann_whitney"]
    return ("<table class=scores><tr><th class=l>team</th><th>test runs</th><th>median final score (%)</th>"
            "<th>IQR (%)</th><th>mean (%)</th></tr>" + "".join(rows) + "</table>"
            f"<p class=mwu>Mann-Whitney U (evolved vs hand-coded, two-sided): U = {num(mw.get('u'), '{:.1f}')}, "
            f"{esc(p_text(mw.get('p')))}</p>")
