"""The paper's figures, drawn headless with matplotlib (Agg).

Figures 1-4 are box plots of the task score at regular intervals over the test: for each
recorded interval, one box per group (e.g. evolved and hand-coded) side by side; IQR boxes,
whiskers at 1.5 IQR, outliers as points. Figure 5 draws a behaviour tree in the paper's
style: selectors as blue hexagons, sequences as orange rectangles, execution nodes
(conditions and actions) as grey ellipses.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Ellipse, Rectangle, RegularPolygon  # noqa: E402

COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2")


def score_boxes(groups, steps, title="", ylabel="task score (%)", intervals=10, path=None, ax=None):
    """Box plots of scores over time. ``groups``: {label: scores [runs, len(steps)]}."""
    steps = np.asarray(steps)
    pick = np.unique(np.linspace(0, len(steps) - 1, min(intervals, len(steps))).round().astype(int))
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(max(6, 0.9 * len(pick) * max(1, len(groups)) ** 0.5 + 3), 4))
    n = len(groups)
    width = 0.8 / max(n, 1)
    handles = []
    for g, (label, scores) in enumerate(groups.items()):
        scores = np.asarray(scores, float)
        data = [scores[:, i][np.isfinite(scores[:, i])] for i in pick]
        pos = np.arange(len(pick)) + (g - (n - 1) / 2) * width
        colour = COLOURS[g % len(COLOURS)]
        bp = ax.boxplot(data, positions=pos, widths=width * 0.9, whis=1.5, patch_artist=True,
                        flierprops={"marker": "o", "markersize": 3, "markerfacecolor": colour, "markeredgecolor": colour},
                        medianprops={"color": "black"}, manage_ticks=False)
        for box in bp["boxes"]:
            box.set_facecolor(colour)
            box.set_alpha(0.6)
        handles.append((bp["boxes"][0], label))
    ax.set_xticks(np.arange(len(pick)))
    ax.set_xticklabels([str(int(s)) for s in steps[pick]], rotation=0)
    ax.set_xlabel("test step")
    ax.set_ylabel(ylabel)
    ax.set_ylim(-3, 103)
    ax.set_title(title)
    # Outside the axes: scores sit at 0 and 100, so any corner inside hides boxes.
    ax.legend([h for h, _ in handles], [lab for _, lab in handles], loc="upper left", bbox_to_anchor=(1.01, 1.0),
              fontsize=8, borderaxespad=0)
    ax.grid(axis="y", alpha=0.3)
    if own:
        fig.tight_layout()
        if path:
            fig.savefig(path, dpi=120, bbox_inches="tight")
            plt.close(fig)
        return fig
    return ax


def _label(node):
    text = node["behavior"]
    if node.get("object"):
        text += f"\n{node['object']}"
    if node.get("invert"):
        text = "NOT " + text
    return text


def _layout(tree):
    """(x, depth) of every node by a tidy in-order placement of the leaves."""
    nodes, edges = [], []
    cursor = [0.0]

    def place(node, depth):
        idx = len(nodes)
        nodes.append([node, 0.0, depth])
        kids = node.get("children") or []
        if not kids:
            nodes[idx][1] = cursor[0]
            cursor[0] += 1.0
        else:
            xs = []
            for child in kids:
                c = place(child, depth + 1)
                edges.append((idx, c))
                xs.append(nodes[c][1])
            nodes[idx][1] = (xs[0] + xs[-1]) / 2
        return idx

    place(tree, 0)
    return nodes, edges


def draw_tree(tree, title="", path=None):
    """Figure 5: a canonical tree drawn in the paper's style."""
    nodes, edges = _layout(tree)
    width = max(n[1] for n in nodes) + 1
    depth = max(n[2] for n in nodes) + 1
    fig, ax = plt.subplots(figsize=(max(4, 1.6 * width), max(2.5, 1.3 * depth)))
    for a, b in edges:
        ax.plot([nodes[a][1], nodes[b][1]], [-nodes[a][2], -nodes[b][2]], color="0.4", lw=1, zorder=1)
    for node, x, d in nodes:
        y = -d
        kind = node["type"]
        if kind == "selector":
            ax.add_patch(RegularPolygon((x, y), 6, radius=0.32, orientation=np.pi / 6, fc="#4a7fd4", ec="black", zorder=2))
            ax.text(x, y, "?", ha="center", va="center", color="white", fontsize=11, weight="bold", zorder=3)
        elif kind == "sequence":
            ax.add_patch(Rectangle((x - 0.3, y - 0.2), 0.6, 0.4, fc="#f0a030", ec="black", zorder=2))
            ax.text(x, y, "\u2192", ha="center", va="center", fontsize=12, weight="bold", zorder=3)
        else:
            ax.add_patch(Ellipse((x, y), 0.95, 0.5, fc="#c8c8c8", ec="black", zorder=2))
            ax.text(x, y, _label(node), ha="center", va="center", fontsize=6.5, zorder=3)
    ax.set_xlim(-0.7, width - 0.3)
    ax.set_ylim(-depth + 0.4, 0.6)
    ax.set_aspect("equal")
    ax.axis("off")
    if title:
        ax.set_title(title)
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return fig
