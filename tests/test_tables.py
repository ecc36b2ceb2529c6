"""The numbers in ``gebt plot`` and ``gebt report`` tables, row by row, against an independent
computation from the run folders' test_scores.csv (Python's statistics module for the
quartiles, pair counting for U, the normal approximation written out for p).

The batch is made by hand, with a different number of seeds, arenas and test runs per point,
so a row that pools the wrong runs, swaps teams or points, or prints a fixed number shows.
"""

import csv
import html.parser
import itertools
import json
import math
import statistics

import numpy as np
import pytest
import yaml

from gebt.cli import main

STEPS = (0, 50, 100)
# point -> (task, seeds, evolved arenas, evolved runs per arena, hand-coded runs)
POINTS = {
    "a": ("foraging", 3, 2, 2, 3),
    "b": ("foraging", 2, 1, 6, 5),
    "c": ("foraging", 1, 1, 9, 2),
    "d": ("maintenance", 2, 1, 5, 5),
}
GROUP = ["b", "a", "c", "d", "e"]  # b is the reference of the pairwise tests
# Point e, written by hand: one seed with hand-coded runs only, then one whose three arenas'
# evolved finals have medians 0.5, 0 and 3.5 (an evolution median between 0 and 1 is above 0).
E_FINALS = {0: [0.0, 1.0], 1: [0.0, 0.0], 2: [3.0, 4.0]}


# The evolving swarms' task scores at the end of evolution, per point, seed and arena (5.0 is
# not above 5 %): what summary.json's evolution.arenas reports.
END_SCORES = (0.0, 2.5, 5.0, 5.5, 40.0)
TRIALS: dict = {}
DELIVERED: dict = {}  # the weight each trial delivered during evolution (another measure, other values)
# The evolution histories (history.csv) per point: [(seed, [(step, task score, genetic steps)])].
COURSES: dict = {}
# Per point: [sampled trees, those with both halves of a delivery] (points with histories).
SAMPLED: dict = {}
# Per point with the swarm's size in its configs: each run's agent-steps per genetic step.
LIVES: dict = {}


def _leaf(kind, behavior, obj):
    return {"type": kind, "behavior": behavior, "object": obj, "invert": False}


# Both halves of a foraging delivery, and three trees that lack one (a half of debris counts nothing).
CAN = {"type": "selector", "children": [
    {"type": "sequence", "children": [_leaf("condition", "NeighbourObjects", "Hub"), _leaf("action", "CompositeDrop", "Food")]},
    {"type": "sequence", "children": [_leaf("condition", "NeighbourObjects", "Food"),
                                      _leaf("action", "CompositeSingleCarry", "Food")]}]}
CANNOT = [
    {"type": "sequence", "children": [_leaf("condition", "NeighbourObjects", "Food"),
                                      _leaf("action", "CompositeSingleCarry", "Food")]},
    {"type": "selector", "children": [_leaf("action", "CompositeDrop", "Food"), _leaf("action", "CompositeSingleCarry", "Debris")]},
    {"type": "selector", "children": [_leaf("condition", "IsCarrying", "Food"), _leaf("action", "CompositeDrop", "Food"),
                                      _leaf("condition", "IsDropable", "Hub")]},
]


def _write_run(d, task, seed, arenas, runs, hc_runs, rng, shift):
    d.mkdir(parents=True)
    cfg = {"task": task, "seed": seed, "preset": "paper"}
    if shift != 1:  # a point without the swarm's size in its config (b): no generation length
        cfg.update(arenas=arenas, agents={"count": 10 + shift}, world={"tiles": [1, 1 + shift]})
    (d / "config.yaml").write_text(yaml.safe_dump(cfg))
    (d / "meta.json").write_text(json.dumps({"seed": seed}))
    ends = [END_SCORES[(seed + 2 * a + shift) % len(END_SCORES)] for a in range(arenas)]
    TRIALS.setdefault(d.parent.name, []).extend(ends)
    moved = [END_SCORES[(seed + a + 3 * shift + 1) % len(END_SCORES)] for a in range(arenas)]
    DELIVERED.setdefault(d.parent.name, []).extend(moved)
    (d / "summary.json").write_text(json.dumps({"evolution": {
        "task_score": sum(ends) / arenas,
        "arenas": [{"arena": a, "task_score": s, "learning_success": s > 5, "delivered": v, "delivered_success": v > 5}
                   for a, (s, v) in enumerate(zip(ends, moved))]}}))
    with open(d / "test_scores.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["team", "arena", "run", "step", "score"])
        for arena in range(arenas):
            for run in range(runs):
                for s in STEPS:
                    w.writerow(["evolved", arena, run, s, float(5 * rng.integers(0, 8) + shift) if s else 0.0])
        for run in range(hc_runs):
            for s in STEPS:
                w.writerow(["handcoded", "", run, s, float(5 * rng.integers(6, 21)) if s else 0.0])
    # An evolution history whose records differ by point, seed and step (point d has none).
    if task != "maintenance":
        recs = [(step, round(0.5 * seed ** 2 + shift + step / 40, 3), (seed + 1) ** 2 * (shift + 2) * step + 7 * shift)
                for step in (0, 40, 80)]
        COURSES.setdefault(d.parent.name, []).append((seed, recs))
        with open(d / "history.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["step", "task_score", "mean_fitness", "genetic_steps"])
            for step, score, gsteps in recs:
                w.writerow([step, score, 1.0, gsteps])
        (d / "sampled").mkdir()
        able = (seed + shift) % 4  # 0-3 of the run's 3 + able trees can deliver
        trees = [CAN] * able + CANNOT
        for k, t in enumerate(trees):
            (d / "sampled" / f"arena000_rank{k:03d}.json").write_text(json.dumps({"tree": t, "fitness": 1.0}))
        n, c = SAMPLED.get(d.parent.name, (0, 0))
        SAMPLED[d.parent.name] = (n + len(trees), c + able)
        if shift != 1:
            LIVES.setdefault(d.parent.name, []).append(arenas * (1 + shift) * (10 + shift) * 80 / recs[-1][2])
    (d / "DONE").write_text("")


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    root = tmp_path_factory.mktemp("tables") / "batch"
    rng = np.random.default_rng(21)
    for k, (point, (task, seeds, arenas, runs, hc)) in enumerate(POINTS.items()):
        for seed in range(seeds):
            _write_run(root / "runs" / point / f"seed-{seed}", task, seed, arenas, runs, hc, rng, shift=k)
    _write_e(root / "runs" / "e")
    (root / "batch.json").write_text(json.dumps({"groups": [{"name": "g", "title": "G", "points": GROUP}]}))
    return root


def _write_e(root):
    for seed, teams in ((0, {"handcoded": {"": [20.0, 30.0]}}), (1, {"evolved": E_FINALS, "handcoded": {"": [50.0]}})):
        d = root / f"seed-{seed}"
        d.mkdir(parents=True)
        (d / "config.yaml").write_text(yaml.safe_dump({"task": "foraging", "seed": seed}))
        (d / "meta.json").write_text("{}")
        with open(d / "test_scores.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["team", "arena", "run", "step", "score"])
            for team, arenas in teams.items():
                for arena, finals in arenas.items():
                    for run, v in enumerate(finals):
                        w.writerow([team, arena, run, 0, 0.0])
                        w.writerow([team, arena, run, 100, v])
        (d / "DONE").write_text("")


def _finals(run_dir):
    """{team: [final scores]} from a test_scores.csv, read here with the csv module."""
    last = {}
    with open(run_dir / "test_scores.csv", newline="") as fh:
        for r in csv.DictReader(fh):
            key = (r["team"], r["arena"], r["run"])
            if key not in last or int(r["step"]) > last[key][0]:
                last[key] = (int(r["step"]), float(r["score"]))
    out = {"evolved": [], "handcoded": []}
    for (team, _, _), (_, score) in sorted(last.items()):
        out[team].append(score)
    return out


def _pooled(batch, point):
    out = {"evolved": [], "handcoded": []}
    for d in sorted((batch / "runs" / point).iterdir()):
        for team, v in _finals(d).items():
            out[team] += v
    return out


def _quartiles(v):
    q1, med, q3 = statistics.quantiles(v, n=4, method="inclusive")
    return med, q1, q3


def _mwu(a, b):
    """Two-sided Mann-Whitney U of a against b: U by counting pairs; p exact (every split of
    the pooled values enumerated) for small samples without ties, else by the normal
    approximation with tie and continuity corrections (scipy's choice between the two)."""
    def count(x, y):
        return sum((p > q) + 0.5 * (p == q) for p in x for q in y)

    u = count(a, b)
    n1, n2 = len(a), len(b)
    n = n1 + n2
    if max(n1, n2) <= 8 and len(set(a + b)) == n:
        pooled = a + b
        us = [count([pooled[i] for i in pick], [pooled[i] for i in range(n) if i not in pick])
              for pick in itertools.combinations(range(n), n1)]
        lo = sum(x <= u for x in us) / len(us)
        hi = sum(x >= u for x in us) / len(us)
        return u, min(1.0, 2 * min(lo, hi))
    ties = sum(t ** 3 - t for t in (list(a + b).count(v) for v in set(a + b)))
    sigma = math.sqrt(n1 * n2 / 12 * ((n + 1) - ties / (n * (n - 1))))
    z = (max(u, n1 * n2 - u) - n1 * n2 / 2 - 0.5) / sigma
    return u, min(1.0, math.erfc(z / math.sqrt(2)))


def _cell(v):
    med, q1, q3 = _quartiles(v)
    return f"{med:.1f} [{q1:.1f}-{q3:.1f}] ({len(v)})"


def _p(p):
    return "< 1e-10" if p < 1e-10 else f"{p:.3g}"


class _Tables(html.parser.HTMLParser):
    """Every <table> of a page as lists of cell texts, by class; <p class=...> texts too."""

    def __init__(self):
        super().__init__()
        self.tables, self.paras, self._cls, self._row, self._cell, self._p = {}, {}, None, None, None, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._cls = a.get("class")
            self.tables.setdefault(self._cls, []).append([])
        elif tag == "tr" and self._cls is not None:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = ""
        elif tag == "p" and a.get("class"):
            self._p = a["class"]
            self.paras.setdefault(self._p, []).append("")

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append(self._cell.strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.tables[self._cls][-1].append(self._row)
            self._row = None
        elif tag == "table":
            self._cls = None
        elif tag == "p":
            self._p = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data
        if self._p is not None:
            self.paras[self._p][-1] += data


def _parse(path):
    t = _Tables()
    t.feed(path.read_text())
    return t


def test_plot_summary_rows_match_an_independent_computation(batch, capsys):
    assert main(["plot", str(batch)]) == 0
    capsys.readouterr()
    with open(batch / "figures" / "summary.csv", newline="") as fh:
        rows = {r["point"]: r for r in csv.DictReader(fh)}
    assert sorted(rows) == sorted(POINTS) + ["e"]
    text = (batch / "figures" / "summary.md").read_text()
    summary_part = text.split("\n\n")[0].splitlines()[2:]
    md = {c[0]: c for c in ([x.strip() for x in line.split("|")[1:-1]] for line in summary_part)}
    for point, (_, seeds, arenas, runs, hc_runs) in POINTS.items():
        got = _pooled(batch, point)
        ev, hc = got["evolved"], got["handcoded"]
        assert len(ev) == seeds * arenas * runs and len(hc) == seeds * hc_runs
        r = rows[point]
        assert int(r["seeds"]) == seeds
        for team, v in (("evolved", ev), ("handcoded", hc)):
            med, q1, q3 = _quartiles(v)
            assert int(r[f"{team}_n"]) == len(v)
            assert [float(r[f"{team}_{k}"]) for k in ("median", "q1", "q3", "iqr")] == pytest.approx(
                [med, q1, q3, q3 - q1], rel=1e-12)
        u, p = _mwu(ev, hc)
        assert float(r["mwu_u"]) == u and float(r["mwu_p"]) == pytest.approx(p, rel=1e-9)
        assert md[point] == [point, str(seeds), _cell(ev), _cell(hc), f"{u:.0f}", _p(p)]
    e = _pooled(batch, "e")
    assert (len(e["evolved"]), len(e["handcoded"])) == (6, 3) and rows["e"]["seeds"] == "2"
    u, p = _mwu(e["evolved"], e["handcoded"])
    assert md["e"] == ["e", "2", _cell(e["evolved"]), _cell(e["handcoded"]), f"{u:.0f}", _p(p)]


def test_plot_pairwise_rows_compare_each_point_with_the_groups_first(batch, capsys):
    assert main(["plot", str(batch)]) == 0
    capsys.readouterr()
    with open(batch / "figures" / "pairwise.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    # Within the group, per task: b is the first foraging point; d is alone in maintenance.
    assert [(r["task"], r["point"], r["against"]) for r in rows] == [("foraging", "a", "b"), ("foraging", "c", "b"),
                                                                      ("foraging", "e", "b")]
    ref = _pooled(batch, "b")["evolved"]
    md = (batch / "figures" / "summary.md").read_text().split("\n\n")[1].splitlines()[2:]
    assert len(md) == len(rows)
    for r, line in zip(rows, md):
        u, p = _mwu(_pooled(batch, r["point"])["evolved"], ref)
        assert float(r["u"]) == u and float(r["p"]) == pytest.approx(p, rel=1e-9)
        assert [x.strip() for x in line.split("|")[1:-1]] == ["g", r["task"], r["point"], "b", f"{u:.0f}", _p(p)]


def test_report_tables_match_an_independent_computation(batch, tmp_path, ti_cpu):
    out = tmp_path / "batch.html"
    assert main(["report", str(batch), "-o", str(out)]) == 0
    page = _parse(out)
    (summary,) = page.tables["summary"]
    body = {row[0]: row for row in summary[1:]}
    assert sorted(body) == sorted(POINTS) + ["e"]
    for point, (_, seeds, *_) in POINTS.items():
        got = _pooled(batch, point)
        u, p = _mwu(got["evolved"], got["handcoded"])
        assert body[point] == [point, str(seeds), _cell(got["evolved"]), _cell(got["handcoded"]), f"{u:.0f}", _p(p)]
    # One run folder's report: a row per team, in order, and the U test below them.
    run = batch / "runs" / "a" / "seed-1"
    out = tmp_path / "run.html"
    assert main(["report", str(run), "-o", str(out)]) == 0
    page = _parse(out)
    (scores,) = page.tables["scores"]
    assert len(scores) == 3  # the header and a row per team
    f = _finals(run)
    for row, team, label in zip(scores[1:], ("evolved", "handcoded"), ("evolved", "hand-coded")):
        v = f[team]
        med, q1, q3 = _quartiles(v)
        assert row == [label, str(len(v)), f"{med:.2f}", f"{q1:.2f} - {q3:.2f}", f"{statistics.mean(v):.2f}"]
    u, p = _mwu(f["evolved"], f["handcoded"])
    (text,) = page.paras["mwu"]
    assert text.endswith(f"U = {u:.1f}, p = {p:.3g}") or text.endswith(f"U = {u:.1f}, p < 1e-10")


def test_empty_teams_and_odd_values_print_as_dashes():
    from gebt.analysis.stats import compare
    from gebt.analysis.tables import esc, flat, num, scores_html, summary_markdown

    row = {"point": "p", "seeds": 2, **flat(compare([], [10.0, 20.0]))}
    assert summary_markdown([row]).splitlines()[2] == "| p | 2 | - | 15.0 [12.5-17.5] (2) | - | - |"
    assert "<td class=l>evolved</td><td>0</td><td>-</td><td>-</td><td>-</td>" in scores_html(compare([], [1.0]))
    assert (num(float("nan")), num(float("inf")), num(None), num(3), num("a<b")) == ("-", "-", "-", "3.00", "a&lt;b")
    assert esc('<a href="x">') == "&lt;a href=&quot;x&quot;&gt;"


def _evolution_medians(batch, point):
    """Per seed folder and arena: the median of that arena's final evolved scores (csv module)."""
    out = []
    for d in sorted((batch / "runs" / point).iterdir()):
        last = {}
        with open(d / "test_scores.csv", newline="") as fh:
            for r in csv.DictReader(fh):
                if r["team"] == "evolved":
                    key = (int(r["arena"]), int(r["run"]))
                    if key not in last or int(r["step"]) > last[key][0]:
                        last[key] = (int(r["step"]), float(r["score"]))
        for arena in sorted({a for a, _ in last}):
            out.append(statistics.median([v for (a, _), (_, v) in last.items() if a == arena]))
    return out


def test_plot_evolution_rows_treat_every_arena_as_one_evolution(batch, capsys):
    from scipy.stats import binomtest

    assert main(["plot", str(batch)]) == 0
    capsys.readouterr()
    with open(batch / "figures" / "evolutions.csv", newline="") as fh:
        rows = {r["point"]: r for r in csv.DictReader(fh)}
    text = (batch / "figures" / "summary.md").read_text().split("\n\n")[2].splitlines()[2:]
    md = {c[2]: c for c in ([x.strip() for x in line.split("|")[1:-1]] for line in text)}
    ref = _evolution_medians(batch, "b")
    assert _evolution_medians(batch, "e") == [0.5, 0.0, 3.5]
    for point in list(POINTS) + ["e"]:
        med = _evolution_medians(batch, point)
        r = rows[point]
        assert int(r["evolutions"]) == len(med) and (point != "e" or len(med) == 3)
        m, q1, q3 = _quartiles(med) if len(med) > 1 else (med[0], med[0], med[0])
        assert [float(r[k]) for k in ("median", "q1", "q3")] == pytest.approx([m, q1, q3], rel=1e-12)
        k = sum(v > 0 for v in med)
        ci = binomtest(k, len(med)).proportion_ci(method="wilson")
        assert int(r["above_0"]) == k and float(r["fraction_above_0"]) == pytest.approx(k / len(med))
        assert (float(r["fraction_lo"]), float(r["fraction_hi"])) == pytest.approx((ci.low, ci.high), abs=1e-12)
        first = "d" if point == "d" else "b"
        assert r["against"] == first
        frac = f"{k}/{len(med)} = {100 * k / len(med):.0f} % ({100 * ci.low:.0f}-{100 * ci.high:.0f} %)"
        ends = TRIALS.get(point, [])  # point e's folders predate the entry: no trials
        won = sum(s > 5.0 for s in ends)
        assert (int(r["learning_trials"]), int(r["learning_successes"])) == (len(ends), won)
        if ends:
            sci = binomtest(won, len(ends)).proportion_ci(method="wilson")
            assert float(r["success_rate"]) == pytest.approx(won / len(ends))
            assert (float(r["success_lo"]), float(r["success_hi"])) == pytest.approx((sci.low, sci.high), abs=1e-12)
            success = f"{won}/{len(ends)} = {100 * won / len(ends):.0f} % ({100 * sci.low:.0f}-{100 * sci.high:.0f} %)"
        else:
            assert r["success_rate"] == "" and point == "e"
            success = "-"
        assert md[point][3] == success
        moved = DELIVERED.get(point, [])
        got = sum(v > 5.0 for v in moved)
        assert (int(r["delivered_trials"]), int(r["delivered_successes"])) == (len(moved), got)
        if moved:
            dci = binomtest(got, len(moved)).proportion_ci(method="wilson")
            assert (float(r["delivered_lo"]), float(r["delivered_hi"])) == pytest.approx((dci.low, dci.high), abs=1e-12)
            assert md[point][-2] == f"{got}/{len(moved)} = {100 * got / len(moved):.0f} % ({100 * dci.low:.0f}-{100 * dci.high:.0f} %)"
            # Trials that delivered and ended at 5 % or less: both measures of the same arena.
            lost = sum(v > 5.0 and s <= 5.0 for v, s in zip(moved, ends))
            assert int(r["lost_trials"]) == lost and md[point][-1] == f"{lost}/{len(ends)}"
        else:
            assert md[point][-2:] == ["-", "-"] and r["lost_trials"] == ""
        if point != first:  # against the group's first point of the task
            u, p = _mwu(med, ref)
            assert float(r["mwu_u"]) == u and float(r["mwu_p"]) == pytest.approx(p, rel=1e-9)
            assert md[point][4:-2] == [str(len(med)), f"{m:.1f} [{q1:.1f}-{q3:.1f}]", frac, first, f"{u:.0f}", _p(p)]
        else:
            assert r["mwu_u"] == "" and md[point][7:-2] == ["-", "-", "-"]
            assert md[point][4:7] == [str(len(med)), f"{m:.1f} [{q1:.1f}-{q3:.1f}]", frac]
    assert TRIALS["a"] and 0 < sum(s > 5.0 for s in TRIALS["a"]) < len(TRIALS["a"])
    assert 5.0 in [s for v in TRIALS.values() for s in v]
    assert any(sum(v > 5 for v in DELIVERED[p]) != sum(s > 5 for s in TRIALS[p]) for p in DELIVERED)
    assert any(v > 5 >= s for p in DELIVERED for v, s in zip(DELIVERED[p], TRIALS[p]))  # some trial lost its food
    assert rows["e"]["above_0"] == "2"


def test_plot_reports_the_course_of_each_evolution(batch, capsys):
    # Per point with histories: the genetic steps and the evolving swarm's task score at the
    # last record, medians over the point's runs, and a figure of the task score over steps.
    assert main(["plot", str(batch)]) == 0
    capsys.readouterr()
    with open(batch / "figures" / "course.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    text = (batch / "figures" / "summary.md").read_text().split("\n\n")[3].splitlines()[2:]
    assert [r["point"] for r in rows] == ["b", "a", "c", "e"][:3] == [c.split("|")[3].strip() for c in text]
    for r, line in zip(rows, text):
        runs = COURSES[r["point"]]
        gsteps = statistics.median([recs[-1][2] for _, recs in runs])
        score = statistics.median([recs[-1][1] for _, recs in runs])
        assert (int(r["runs"]), int(r["last_step"])) == (len(runs), 80)
        assert (float(r["genetic_steps"]), float(r["task_score"])) == pytest.approx((gsteps, score), rel=1e-12)
        n, able = SAMPLED[r["point"]]
        assert (int(r["sampled_trees"]), int(r["delivery_trees"])) == (n, able)
        # agent-steps of the evolution (arenas x tiles x agents x 80 steps) per genetic step
        life = LIVES.get(r["point"])
        if life is None:
            assert r["generation_steps"] == ""
        else:
            assert float(r["generation_steps"]) == pytest.approx(statistics.median(life), rel=1e-12)
        assert [x.strip() for x in line.split("|")[1:-1]] == ["g", "foraging", r["point"], str(len(runs)),
                                                             f"{gsteps:,.0f}", f"{score:.2f} % (80)",
                                                             "-" if life is None else f"{statistics.median(life):,.1f}",
                                                             f"{able}/{n} = {100 * able / n:.0f} %"]
    assert sorted(LIVES) == ["a", "c"]
    assert len({r["genetic_steps"] for r in rows}) == 3  # the points differ: no row is another's
    assert (batch / "figures" / "g_evolution.png").stat().st_size > 1000
    from gebt.analysis.results import load_run
    from gebt.analysis.tables import evolution_course

    loaded = [load_run(batch / "runs" / "a" / f"seed-{seed}") for seed, _ in COURSES["a"]]
    want = {step: statistics.median([dict((st, sc) for st, sc, _ in recs)[step] for _, recs in COURSES["a"]])
            for step in (0, 40, 80)}
    assert evolution_course(loaded) == pytest.approx(want)


@pytest.mark.parametrize("task", ["foraging", "maintenance", "transport"])
def test_each_hand_coded_tree_holds_both_halves_of_a_delivery_and_none_without_one(task):
    from gebt.analysis.delivery import TASK_ITEM, can_deliver
    from gebt.tasks import handcoded_tree

    tree = handcoded_tree(task)
    assert can_deliver(tree, task)
    item = TASK_ITEM[task]
    halves = ([("CompositeMultipleCarry", item), ("MoveTowards", "Hub")] if task == "transport"
              else [("CompositeSingleCarry", item), ("CompositeDrop", item)])

    def without(t, leaf):
        if t.get("children"):
            return {**t, "children": [without(c, leaf) for c in t["children"] if (c.get("behavior"), c.get("object")) != leaf]}
        return t

    for half in halves:
        assert not can_deliver(without(tree, half), task)
    other = next(t for t in TASK_ITEM if TASK_ITEM[t] != item)
    assert not can_deliver(tree, other)  # the other task's item


def test_a_panel_of_points_tested_at_different_steps_shows_the_steps_all_share(batch, tmp_path, capsys):
    # betr's nest maintenance tests run longer than the paper's: one panel, two step grids.
    import shutil

    from gebt.analysis.plots import on_common_steps

    a = np.arange(6, dtype=float).reshape(2, 3)  # steps 0, 50, 100
    b = 10 + np.arange(10, dtype=float).reshape(2, 5)  # steps 0, 25, 50, 75, 100
    steps, panel = on_common_steps({"a": ([0, 50, 100], a), "b": ([0, 25, 50, 75, 100], b)})
    assert steps.tolist() == [0, 50, 100]
    assert panel["a"].tolist() == a.tolist() and panel["b"].tolist() == b[:, [0, 2, 4]].tolist()
    assert on_common_steps({"a": ([0, 50], a[:, :2]), "b": ([25, 75], b[:, [1, 3]])})[0].tolist() == []
    # The same in a batch: the panel's last point (e, tested at steps 0 and 100) re-recorded at
    # 0, 1, 2 and 100, more steps than the others have.
    folder = tmp_path / "b"
    shutil.copytree(batch, folder, ignore=shutil.ignore_patterns("figures"))
    for f in (folder / "runs" / "e").glob("seed-*/test_scores.csv"):
        rows = list(csv.DictReader(f.open()))
        extra = [{**r, "step": str(k), "score": "7.0"} for r in rows if r["step"] == "0" for k in (1, 2)]
        with open(f, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows + extra)
    assert main(["plot", str(folder)]) == 0
    capsys.readouterr()
    assert (folder / "figures" / "g.png").stat().st_size > 1000


def test_binomial_interval_and_the_default_group():
    from scipy.stats import binomtest

    from gebt.analysis.tables import batch_groups, binomial_interval

    assert binomial_interval(0, 0) == (None, None)
    for k, n in ((0, 5), (1, 5), (17, 41), (32, 32), (3, 64)):
        ci = binomtest(k, n).proportion_ci(method="wilson")
        assert binomial_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-12)
    assert batch_groups({}, {"x": [], "a": []}) == [{"name": "comparison", "title": "evolved vs hand-coded",
                                                      "points": ["a", "x"]}]


def test_the_evolution_table_leaves_out_a_point_without_evolutions_wherever_it_stands():
    from gebt.analysis.tables import evolution_markdown

    def row(point, n):
        return {"group": "g", "task": "foraging", "point": point, "evolutions": n, "median": 1.0, "q1": 0.5,
                "q3": 2.0, "above_0": n, "fraction_above_0": 1.0 if n else None, "fraction_lo": 0.5 if n else None,
                "fraction_hi": 1.0 if n else None, "against": "a", "mwu_u": None if point == "a" else 3.0,
                "mwu_p": None if point == "a" else 0.5}

    lines = evolution_markdown([row("a", 2), row("none", 0), row("c", 3)]).splitlines()
    assert [line.split("|")[3].strip() for line in lines[2:]] == ["a", "c"]
    assert lines[3] == "| g | foraging | c | - | 3 | 1.0 [0.5-2.0] | 3/3 = 100 % (50-100 %) | a | 3 | 0.5 | - | - |"


def test_a_batch_whose_csv_files_are_gzipped_gives_the_same_tables(batch, tmp_path, capsys):
    """A record kept in git (docs/study) holds test_scores.csv.gz, history.csv.gz and the
    sampled trees in one sampled.json.gz: gebt plot reads them and writes the tables it writes
    from the plain files, byte for byte."""
    import gzip
    import shutil

    plain, packed = tmp_path / "plain", tmp_path / "packed"
    shutil.copytree(batch, plain, ignore=shutil.ignore_patterns("figures"))
    shutil.copytree(batch, packed, ignore=shutil.ignore_patterns("figures"))
    n = 0
    for f in sorted(packed.glob("runs/*/seed-*/*.csv")):
        f.with_name(f.name + ".gz").write_bytes(gzip.compress(f.read_bytes()))
        f.unlink()
        n += 1
    assert n > len(POINTS)  # every run's test_scores.csv and the histories
    folders = sorted(packed.glob("runs/*/seed-*/sampled"))
    for d in folders:
        trees = [json.loads(f.read_text()) for f in sorted(d.glob("*.json"))]
        (d.parent / "sampled.json.gz").write_bytes(gzip.compress(json.dumps(trees).encode()))
        shutil.rmtree(d)
    assert len(folders) > len(POINTS)
    assert main(["plot", str(plain)]) == 0 and main(["plot", str(packed)]) == 0
    capsys.readouterr()
    tables = ("summary.csv", "summary.md", "evolutions.csv", "course.csv", "pairwise.csv")
    for name in tables:
        assert (packed / "figures" / name).read_bytes() == (plain / "figures" / name).read_bytes(), name
