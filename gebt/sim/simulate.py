"""Fixed-tree test runs: the test phase of docs/MODEL.md §6 without evolution.

:func:`simulate` runs ``runs`` independent test runs of one config with every agent running the
same tree (the hand-coded baseline, or any tree from a file). Runs are the arenas of one world,
stepped together in the same kernel launches; very many runs are split into equal batches of
arenas (a run's result does not depend on which batch it is in, nor on the thread count).
"""

import math
import time

import numpy as np

from gebt.bt.tree import parallel_width
from gebt.errors import GebtError
from gebt.tasks import handcoded_tree

MAX_AGENTS_PER_WORLD = 2_000_000
_WORLDS = None  # a gebt.sim.runtime.WorldCache, made on first use (its worlds import Taichi)
_KEEP_WORLDS = 4


def world_for_runs(cfg, runs, seed=None, parallel_slots=0):
    """A test-phase :class:`~gebt.sim.world.World` for run indices ``runs``, freshly placed: one
    kept from an earlier call with the same shape (reseeded: no recompilation) or a new one."""
    global _WORLDS
    if _WORLDS is None:
        from gebt.sim.runtime import WorldCache

        _WORLDS = WorldCache(_KEEP_WORLDS)
    return _WORLDS.get(cfg, runs, seed, parallel_slots)[0]


def load_tree(bt, task):
    """The tree named on the command line: ``handcoded`` (the task's), or a tree file
    (:func:`gebt.bt.tree.read_tree_file`: canonical JSON, a mapper result, a run folder's
    ``sampled/*.json``, or BehaviorTree.CPP XML)."""
    from gebt.bt.tree import from_json, read_tree_file

    if bt == "handcoded":
        return from_json(handcoded_tree(task))
    return read_tree_file(bt, other=" or 'handcoded'")


def simulate(cfg, tree, *, runs=None, steps=None, seed=None, record_every=None, trees=None, parallel_slots=0):
    """Run fixed-tree test runs; returns the ``gebt simulate --json`` object.

    Args:
        cfg: the config (task world, ``test.*`` keys, ``record_every``, ``seed``)
        tree: the tree every agent runs (ignored when ``trees`` is given)
        trees: optional list of trees dealt out to each run's agents in turn (sampled BTs)
        runs: overrides ``test.runs``
        steps: overrides ``test.steps``
        seed: overrides ``seed``
        record_every: overrides ``record_every``
        parallel_slots: the most children of a root Parallel among the trees (at least what
            the trees need is kept in any case)

    Returns:
        ``{"runs": [{"final_score": s, "scores": [...]}, ...], "steps_per_s": v}``: per run, the
        task score (percent) after the last step and after every ``record_every`` steps;
        ``steps_per_s`` is simulation steps per second of wall time while stepping (every step
        advances all runs of a batch).
    """
    from gebt.sim.runtime import init_taichi

    init_taichi(cfg.arch, cfg.threads)
    runs = cfg.test.runs if runs is None else int(runs)
    steps = cfg.test.steps if steps is None else int(steps)
    every = cfg.record_every if record_every is None else int(record_every)
    if runs < 1 or steps < 1 or every < 1:
        raise GebtError("runs, steps and record_every must be at least 1")
    trees = [tree] if trees is None else list(trees)
    parallel_slots = max([int(parallel_slots)] + [parallel_width(t) for t in trees if not isinstance(t, str)])
    agents_per_run = cfg.agents_in_test() * cfg.world.tiles[0] * cfg.world.tiles[1]
    per_batch = max(1, min(runs, MAX_AGENTS_PER_WORLD // max(agents_per_run, 1)))
    n_batches = math.ceil(runs / per_batch)
    per_batch = math.ceil(runs / n_batches)  # equal batches: one compile for all of them
    out_runs = []
    stepping = 0.0
    for b in range(n_batches):
        ids = list(range(b * per_batch, min((b + 1) * per_batch, runs)))
        world = world_for_runs(cfg, ids, seed, parallel_slots)
        world.set_trees(trees)
        world.warm_up()  # compile the step and score kernels outside the timed stepping
        world.set_trees(trees)
        t0 = time.perf_counter()
        scores, final = world.run(steps, every)
        stepping += time.perf_counter() - t0
        for k in range(len(ids)):
            out_runs.append({"final_score": float(final[k]), "scores": [float(v) for v in scores[k]]})
    return {"runs": out_runs, "steps_per_s": (steps * n_batches) / stepping if stepping > 0 else 0.0}


def summary(result):
    """(median, q1, q3) of the runs' final scores."""
    finals = np.array([r["final_score"] for r in result["runs"]], dtype=np.float64)
    q1, med, q3 = np.percentile(finals, [25, 50, 75])
    return float(med), float(q1), float(q3)
