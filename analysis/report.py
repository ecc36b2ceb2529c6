"""``gebt report``: one self-contained HTML file of a run folder or a batch folder.

Everything the page shows is inside the file: figures and trees are inline SVG drawn with
matplotlib (text as paths, so no fonts are needed), a replay is a ``data:`` URI, the styles
are one inline ``<style>``; there is no script, no stylesheet link, no web font and no other
URL, so the page opens offline and fetches nothing.

A run folder's report: the summary table (final test scores of the evolved and hand-coded
teams, median and IQR, Mann-Whitney U), the end of evolution and timings, the paper-style
figures (Figure 4: test scores over time, box plots per interval; the evolution history),
every distinct sampled tree drawn as in the paper's Figure 5 (with the arenas and ranks it
was sampled as), the replay when there is one (``replay.gif`` or ``replay.mp4`` in the run
folder or its ``figures/``, or one given explicitly), the resolved ``config.yaml`` and
``meta.json``. A batch folder's report: ``batch.json``, the table of sweep points, the
comparison figure (Figures 1-3), and every run's report as a section.
"""

import base64
import datetime
import io
import json
import pathlib
import re

import numpy as np

from gebt.analysis.figures import draw_tree, score_boxes
from gebt.analysis.plots import TASK_TITLES
from gebt.analysis.results import find_runs, is_run, load_run
from gebt.analysis.tables import batch_table, esc, num, run_comparison, scores_html, summary_html, team_label

REPLAY_NAMES = ("replay.gif", "replay.mp4", "figures/replay.gif", "figures/replay.mp4")
MIME = {".gif": "image/gif", ".mp4": "video/mp4", ".png": "image/png"}

CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif;
       margin: 0 auto; max-width: 1100px; padding: 1.2em 1.5em 3em; color: #1d1d1f; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #ddd; padding-bottom: 0.2em; margin-top: 1.8em; }
h3 { margin-top: 1.4em; } .sub { color: #666; margin-top: 0; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.93em; }
th, td { border: 1px solid #d6d6d6; padding: 0.25em 0.6em; text-align: right; }
th { background: #f3f4f6; } td.l, th.l { text-align: left; }
figure { margin: 1em 0; } figcaption { color: #555; font-size: 0.9em; margin-top: 0.2em; }
figure svg, figure img, figure video { max-width: 100%; height: auto; display: block; }
.trees { display: flex; flex-wrap: wrap; gap: 1.2em; } .trees figure { flex: 1 1 420px; margin: 0.4em 0; }
pre { background: #f6f8fa; border: 1px solid #e1e4e8; padding: 0.7em; overflow: auto; font-size: 0.85em; max-height: 32em; }
details > summary { cursor: pointer; color: #0b5394; } .note { color: #666; font-size: 0.9em; }
section.run { border-left: 3px solid #e3e3e3; padding-left: 1em; margin: 1.2em 0; }
"""


class Page:
    """An HTML page being assembled; figures get unique SVG ids."""

    def __init__(self):
        self.parts = []
        self.n_figures = 0

    def add(self, text):
        self.parts.append(text)

    def svg(self, fig):
        """Inline SVG of a matplotlib figure (then closed), ids prefixed to keep them unique."""
        import matplotlib
        import matplotlib.pyplot as plt

        self.n_figures += 1
        prefix = f"f{self.n_figures}-"
        buf = io.StringIO()
        with matplotlib.rc_context({"svg.hashsalt": "gebt", "svg.fonttype": "path"}):
            fig.savefig(buf, format="svg", metadata={"Date": None})
        plt.close(fig)
        return inline_svg(buf.getvalue(), prefix)


def inline_svg(text, prefix):
    """An SVG document as an element for inline HTML: no XML prolog, DOCTYPE or metadata,
    no namespace URLs, every ``id`` and reference to it prefixed with ``prefix``."""
    text = re.sub(r"<\?xml[^>]*\?>", "", text)
    text = re.sub(r"<!DOCTYPE[^>]*>", "", text, flags=re.S)
    text = re.sub(r"<metadata>.*?</metadata>", "", text, flags=re.S)
    text = re.sub(r'\s+xmlns(:\w+)?="[^"]*"', "", text)
    text = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{prefix}{m.group(1)}"', text)
    text = re.sub(r'href="#([^"]+)"', lambda m: f'href="#{prefix}{m.group(1)}"', text)
    text = re.sub(r"url\(#([^)]+)\)", lambda m: f"url(#{prefix}{m.group(1)})", text)
    return text.strip()






def data_uri(path):
    p = pathlib.Path(path)
    mime = MIME.get(p.suffix.lower(), "application/octet-stream")
    return f"data:{mime};base64,{base64.b64encode(p.read_bytes()).decode('ascii')}"


def find_replay(run_dir):
    """The replay stored in a run folder (``replay.gif``/``.mp4``, also under figures/), or None."""
    for name in REPLAY_NAMES:
        p = pathlib.Path(run_dir) / name
        if p.is_file():
            return p
    return None


# ---- pieces ----------------------------------------------------------------------------------




def _kv_table(d, title_key="quantity"):
    rows = "".join(f"<tr><td class=l>{esc(k)}</td><td>{num(v, '{:.4g}')}</td></tr>" for k, v in d.items())
    return f"<table><tr><th class=l>{esc(title_key)}</th><th>value</th></tr>{rows}</table>"


def _history_figure(history, task):
    """Evolution history: best and mean fitness, and the task score, over evolution steps."""
    import matplotlib.pyplot as plt

    def col(name):
        return np.array([float(r[name]) for r in history if r.get(name) not in (None, "")])

    steps = col("step")
    mark = "o" if len(steps) < 40 else None  # a short history is a few points: show them
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.2))
    for name, style in (("best_fitness", "-"), ("mean_fitness", "--")):
        if history and name in history[0]:
            a1.plot(steps, col(name), style, marker=mark, ms=3, label=name.replace("_", " "))
    a1.set_xlabel("evolution step")
    a1.set_ylabel("fitness")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    if history and "task_score" in history[0]:
        a2.plot(steps, col("task_score"), color="#2ca02c", marker=mark, ms=3)
    a2.set_xlabel("evolution step")
    a2.set_ylabel("task score (%)")
    a2.set_ylim(-3, 103)
    a2.grid(alpha=0.3)
    fig.suptitle(f"{TASK_TITLES.get(task, task)}: evolution")
    fig.tight_layout()
    return fig


def _test_figure(test, task):
    steps, _ = next(iter(test.values()))
    groups = {team_label(t): s for t, (_, s) in sorted(test.items(), key=lambda kv: kv[0] != "evolved")}
    return score_boxes(groups, steps, f"{TASK_TITLES.get(task, task)}: evolved vs hand-coded (test)")


def distinct_trees(sampled):
    """Sampled trees grouped by equal trees, in order of first appearance:
    ``[(tree, [sampled entries...]), ...]``."""
    groups = {}
    for s in sorted(sampled, key=lambda s: (s.get("arena", 0), s.get("rank", 0))):
        key = json.dumps(s["tree"], sort_keys=True)
        groups.setdefault(key, (s["tree"], []))[1].append(s)
    return list(groups.values())


def _tree_stats(tree):
    from gebt.bt.tree import from_json

    t = from_json(tree)
    return t, t.size, t.depth


def _trees_html(page, sampled, task):
    out = []
    groups = distinct_trees(sampled)
    if not groups:
        return "<p class=note>No sampled trees in this run folder.</p>"
    out.append(f"<p>{len(sampled)} sampled tree{'s' if len(sampled) != 1 else ''}, {len(groups)} distinct; "
               "selectors are blue hexagons (?), sequences orange rectangles (&rarr;), conditions and actions grey "
               "ellipses (the paper's Figure 5).</p><div class=trees>")
    for n, (tree, entries) in enumerate(groups, 1):
        t, size, depth = _tree_stats(tree)
        where = ", ".join(f"arena {e.get('arena', 0)} rank {e.get('rank', 0)}" for e in entries)
        fits = ", ".join(f"{float(e['fitness']):.2f}" for e in entries if e.get("fitness") is not None)
        fig = draw_tree(tree, f"Tree {n} ({TASK_TITLES.get(task, task)})")
        out.append(f"<figure class=tree data-tree='{n}'>{page.svg(fig)}<figcaption>Tree {n}: {size} nodes, depth {depth}; "
                   f"sampled as {esc(where)}; fitness {esc(fits or '-')}."
                   f"<details><summary>text and JSON</summary><pre>{esc(t.to_ascii())}</pre>"
                   f"<pre>{esc(json.dumps(tree, indent=1))}</pre></details></figcaption></figure>")
    out.append("</div>")
    return "".join(out)


def _replay_html(path):
    p = pathlib.Path(path)
    uri = data_uri(p)
    mb = p.stat().st_size / 1e6
    if p.suffix.lower() == ".mp4":
        media = f"<video class=replay controls loop muted src='{uri}'></video>"
    else:
        media = f"<img class=replay alt='replay of a test run' src='{uri}'>"
    return (f"<figure>{media}<figcaption>Replay {esc(p.name)} ({mb:.2f} MB), made with <code>gebt replay</code>: "
            "agents coloured by what they carry (or by the tree they run), items, hub, sites, obstacles, "
            "the drop boundary where there is debris; step and task score on every frame.</figcaption></figure>")


def run_section(page, run_dir, *, level=2, replay=None, heading=None):
    """The HTML of one run folder's report (``level``: the heading level of its sections)."""
    run = load_run(run_dir)
    cfg, meta, summary = run["config"], run["meta"], run["summary"]
    task = cfg.get("task", "?")
    h, hh = f"h{level}", f"h{level + 1}"
    out = []
    if heading:
        out.append(f"<{h}>{esc(heading)}</{h}>")
    # Summary.
    # From test_scores.csv, the record every table reads (as gebt plot does).
    c = run_comparison(run) if run["test"] else None
    out.append(f"<{hh}>Summary</{hh}>")
    out.append(f"<p>Task <b>{esc(TASK_TITLES.get(task, task))}</b>, preset {esc(cfg.get('preset', '-'))}, "
               f"seed {esc(cfg.get('seed', '-'))}; evolution {esc(cfg.get('evolution', {}).get('steps', '-'))} steps in "
               f"{esc(cfg.get('arenas', '-'))} arena(s); test {esc(cfg.get('test', {}).get('runs', '-'))} runs of "
               f"{esc(cfg.get('test', {}).get('steps', '-'))} steps.</p>")
    if c:
        out.append(scores_html(c))
    if summary.get("evolution"):
        evo = dict(summary["evolution"])
        arenas = evo.pop("arenas", None)
        if arenas:  # one learning trial per arena: the evolving swarm's task score above 5 %
            evo["learning trials succeeded"] = f"{sum(a['learning_success'] for a in arenas)}/{len(arenas)}"
        out.append("<details><summary>end of evolution and timings</summary>"
                   + _kv_table(evo, "evolution (last record)")
                   + _kv_table(summary.get("timings", {}), "timing") + "</details>")
    # Figures.
    out.append(f"<{hh}>Figures</{hh}>")
    if run["test"]:
        out.append(f"<figure class=fig>{page.svg(_test_figure(run['test'], task))}<figcaption>Task score over the test "
                   "runs, at regular intervals: box per team (IQR box, whiskers at 1.5 IQR, outliers as points), the "
                   "paper's Figure 4.</figcaption></figure>")
    if run["history"]:
        out.append(f"<figure class=fig>{page.svg(_history_figure(run['history'], task))}<figcaption>Evolution: best "
                   "and mean agent fitness and the task score, per record.</figcaption></figure>")
    # Replay.
    rp = replay if replay is not None else find_replay(run_dir)
    if rp is not None:
        out.append(f"<{hh}>Replay</{hh}>")
        out.append(_replay_html(rp))
    # Trees.
    out.append(f"<{hh}>Sampled trees</{hh}>")
    out.append(_trees_html(page, run["sampled"], task))
    # Config and meta.
    out.append(f"<{hh}>Configuration and provenance</{hh}>")
    cfg_text = (pathlib.Path(run_dir) / "config.yaml").read_text()
    out.append(f"<details open><summary>config.yaml (resolved)</summary><pre class=config>{esc(cfg_text)}</pre></details>")
    out.append(f"<details open><summary>meta.json</summary><pre class=meta>{esc(json.dumps(meta, indent=1))}</pre></details>")
    return "".join(out)


def _batch_html(page, root):
    rows, points = batch_table(root)
    if not rows:
        raise ValueError(f"{root}: no finished runs to report")
    batch = json.loads((root / "batch.json").read_text()) if (root / "batch.json").exists() else {}
    out = ["<h2>Summary</h2>",
           f"<p>{sum(len(r) for r in points.values())} finished runs in {len(points)} sweep point(s); final test "
           "scores pooled over seeds per point.</p>",
           summary_html(rows)]
    # Comparison figure over the sweep points (as gebt plot draws it).
    groups, steps = {}, None
    for point, runs in sorted(points.items()):
        ev = [r["test"]["evolved"] for r in runs if "evolved" in r["test"]]
        if ev:
            steps = ev[0][0]
            groups[point] = np.concatenate([s for _, s in ev])
    # Hand-coded: the first point's runs, pooled over its seeds (points that sweep evolution
    # settings test the hand-coded tree in the same worlds: pooling them would count it again).
    first = next(iter(sorted(points.items())))[1]
    hc = [r["test"]["handcoded"][1] for r in first if "handcoded" in r["test"]]
    if steps is not None:
        if hc:
            groups["hand-coded"] = np.concatenate(hc)
        title = batch.get("title") or "evolved (per sweep point) vs hand-coded"
        out.append("<h2>Figures</h2>")
        out.append(f"<figure class=fig>{page.svg(score_boxes(groups, steps, title))}<figcaption>Task score over the "
                   "test, every sweep point's evolved runs pooled over seeds, and the hand-coded runs (of the first "
                   "point, pooled over its seeds; the paper's Figures 1-3).</figcaption></figure>")
    if batch:
        out.append(f"<details><summary>batch.json</summary><pre class=meta>{esc(json.dumps(batch, indent=1))}</pre></details>")
    out.append("<h2>Runs</h2>")
    for _point, runs in sorted(points.items()):
        for run in runs:
            rel = run["path"].relative_to(root) if run["path"].is_relative_to(root) else run["path"]
            out.append(f"<section class=run><h3>{esc(rel)}</h3>")
            out.append(run_section(page, run["path"], level=4))
            out.append("</section>")
    return "".join(out)


def build(results_dir, *, replay=None, title=None):
    """The report of a run folder or a batch folder, as one HTML string."""
    root = pathlib.Path(results_dir)
    page = Page()
    if is_run(root):
        run_cfg = load_run(root)["config"]
        name = title or f"gebt run: {TASK_TITLES.get(run_cfg.get('task'), run_cfg.get('task'))}, seed {run_cfg.get('seed')}"
        body = run_section(page, root, level=2, replay=replay)
        kind = "run folder"
    else:
        if not find_runs(root):
            raise ValueError(f"{root}: neither a finished run folder (no DONE) nor a batch folder with finished runs")
        batch = json.loads((root / "batch.json").read_text()) if (root / "batch.json").exists() else {}
        name = title or f"gebt batch: {batch.get('title') or root.name}"
        body = _batch_html(page, root)
        kind = "batch folder"
    when = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    return ("<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8>"
            "<meta name=viewport content='width=device-width, initial-scale=1'>"
            f"<title>{esc(name)}</title><style>{CSS}</style></head><body>"
            f"<h1>{esc(name)}</h1><p class=sub>Report of the {kind} <code>{esc(root.resolve())}</code>, made {when} by "
            "<code>gebt report</code>. Self-contained: it opens offline.</p>"
            f"{body}</body></html>\n")


def write(results_dir, out, *, replay=None, title=None):
    """Write the report to ``out`` (atomically); returns the path."""
    from gebt.runfolder import atomic_write

    text = build(results_dir, replay=replay, title=title)
    out = pathlib.Path(out)
    if out.parent and not out.parent.exists():
        out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(out, text)
    return out
