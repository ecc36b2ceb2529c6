"""The paper's protocol (docs/MODEL.md §6): evolve, sample behaviours, test against hand-coded.

1. Evolution: ``evolution.steps`` steps of GEESE in ``arenas`` independent arenas.
2. Sampling, per arena: the best agent's tree (``sampling.method: best``) or the trees of the
   best ceil(f N) agents by fitness (``top``), dealt out to the test agents in turn.
3. Test: ``test.runs`` fresh worlds (seeds derived from the config seed, unlike any used in
   evolution), ``test.agents`` agents starting at the hub, ``test.steps`` steps, with the task
   score recorded every ``record_every`` steps. Every arena's sampled trees run in the *same*
   test worlds, and so does the hand-coded tree: the comparison is paired by world.
"""

import sys
import time

from gebt.evolution.geese import Evolution
from gebt.kernels.rng import derive_seed
from gebt.sim.simulate import simulate
from gebt.tasks import handcoded_tree

TEST_SEED_RUN = 1 << 24  # the "run" index the test seed is derived from (no arena has it)
# A learning trial (one arena's evolution) succeeds when the evolving swarm's task score at the
# end of evolution is above 5 % (the BeTr-GEESE authors' criterion, ../shared/BETR.md).
LEARNING_SUCCESS_PERCENT = 5.0


def learning_summary(record):
    """The ``evolution`` entries of summary.json judged from the history row at the end of
    evolution: ``task_score`` (percent, the mean over arenas), ``learning_success`` (that
    mean above 5 %) and, per arena, ``arenas``: ``[{arena, task_score, learning_success}]``;
    each arena is one learning trial.

    Rows that carry the weight delivered so far (``delivered``, ``World.delivered``) add it
    beside each score, with ``delivered_success`` (above 5 %): the measure BeTr-GEESE's
    scripts apply, in whose world a delivered item vanishes, so that their score at the end
    counts every delivery of the evolution."""
    mean = float(record["task_score"])
    scores = [float(s) for s in record.get("arena_task_scores", [mean])]
    out = {"task_score": mean, "learning_success": mean > LEARNING_SUCCESS_PERCENT,
           "arenas": [{"arena": k, "task_score": s, "learning_success": s > LEARNING_SUCCESS_PERCENT}
                      for k, s in enumerate(scores)]}
    if record.get("delivered") is not None:
        total = float(record["delivered"])
        out.update(delivered=total, delivered_success=total > LEARNING_SUCCESS_PERCENT)
        for a, v in zip(out["arenas"], record.get("arena_delivered", [total])):
            a.update(delivered=float(v), delivered_success=float(v) > LEARNING_SUCCESS_PERCENT)
    return out


def seed_for_tests(cfg):
    """The seed of the test phase's worlds, derived from the run's seed (none used in evolution)."""
    return int(derive_seed(cfg.seed, TEST_SEED_RUN))


class StepLines:
    """Progress of a long phase in a log file (no terminal: a run under nohup or a scheduler):
    one line each tenth of ``total`` steps, instead of a progress bar."""

    def __init__(self, total, desc, stream=None, parts=10):
        self.stream = sys.stderr if stream is None else stream
        self.total, self.desc, self.parts = max(1, int(total)), desc, parts
        self.n, self.said = 0, 0
        self.t0 = time.monotonic()

    def update(self, k=1):
        """``k`` more steps done (as tqdm's ``update``)."""
        self.n += k
        part = self.n * self.parts // self.total
        if part > self.said:
            self.said = part
            minutes = (time.monotonic() - self.t0) / 60
            print(f"gebt: {self.desc}: step {self.n}/{self.total} ({100 * self.n // self.total} %) after "
                  f"{minutes:.1f} min", file=self.stream, flush=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        pass


def _progress(total, desc, enabled):
    if enabled and not sys.stderr.isatty():
        return StepLines(total, desc)
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="step", disable=not enabled, file=sys.stderr, mininterval=0.5)


def evolve(cfg, steps=None, arenas=None, progress=False, checkpointer=None):
    """Run the evolution phase; returns the Evolution (history, population, sampling).

    ``checkpointer`` (a :class:`gebt.evolution.checkpoint.Checkpointer`): resume from its
    checkpoint if it holds one of this evolution, and save one every so often."""
    from gebt.evolution.checkpoint import run_in_chunks

    steps = cfg.evolution.steps if steps is None else int(steps)
    evo = Evolution(cfg, arenas=arenas)
    start = checkpointer.resume(evo) if checkpointer is not None else 0
    with _progress(steps, f"evolve {cfg.task}", progress) as bar:
        if start:
            bar.update(min(start, steps))
        run_in_chunks(evo, steps, progress=bar, checkpointer=checkpointer)
    if evo.history[-1]["step"] != evo.world.step_index:
        evo.record()  # the end of evolution is always a row: learning success is judged there
    return evo


def parallel_trees(cfg, trees, arena):
    """``sampling.combine: parallel``: one tree per test agent of a tile set, each a Parallel
    root over all of ``trees`` in its own shuffled order (BeTr-GEESE's static test); the
    shuffles are drawn from the run's seed and the arena."""
    import numpy as np

    agents = cfg.agents_in_test() * cfg.world.tiles[0] * cfg.world.tiles[1]
    rng = np.random.default_rng([int(derive_seed(cfg.seed, TEST_SEED_RUN + 1 + arena)), 0xBE7])
    return [{"type": "parallel", "children": [trees[i] for i in rng.permutation(len(trees))]} for _ in range(agents)]


def run_test_phase(cfg, sampled):
    """Test runs of every arena's sampled trees and of the hand-coded tree, in the same worlds.

    The sampled trees are dealt out to the test agents in turn, or (``sampling.combine:
    parallel``) every agent runs them all under one Parallel root (:func:`parallel_trees`).
    Returns ``{"evolved": {...}, "handcoded": {...}}``, each shaped as ``gebt simulate --json``
    prints it; evolved runs carry the ``arena`` they were sampled from.
    """
    seed = seed_for_tests(cfg)
    evolved = {"runs": [], "steps_per_s": 0.0}
    rates = []
    for k, s in enumerate(sampled):
        if cfg.sampling.combine == "parallel":
            res = simulate(cfg, None, trees=parallel_trees(cfg, s["trees"], k), seed=seed,
                           parallel_slots=len(s["trees"]))
        else:
            res = simulate(cfg, None, trees=s["trees"], seed=seed)
        for i, r in enumerate(res["runs"]):
            evolved["runs"].append({"arena": k, "run": i, **r})
        rates.append(res["steps_per_s"])
    evolved["steps_per_s"] = sum(rates) / len(rates) if rates else 0.0
    handcoded = simulate(handcoded_test_config(cfg), handcoded_tree(cfg.task), seed=seed)
    handcoded["runs"] = [{"run": i, **r} for i, r in enumerate(handcoded["runs"])]
    return {"evolved": evolved, "handcoded": handcoded}


def handcoded_test_config(cfg):
    """The config the hand-coded baseline is tested with: the task's own, or (compat
    handcoded_world_2019, foraging) the world the 2019 hand-coded script used."""
    import json

    from gebt.config import apply_overrides
    from gebt.tasks import HANDCODED_WORLD_2019

    world = HANDCODED_WORLD_2019.get(cfg.task) if cfg.compat.handcoded_world_2019 else None
    if world is None:
        return cfg
    return apply_overrides(cfg, [f"world.{k}={json.dumps(v)}" for k, v in world.items()])


def run_all(cfg, steps=None, arenas=None, progress=False, checkpointer=None):
    """Evolution, sampling and the test phase: the ``gebt evolve --json`` object, plus timings
    (``checkpointer``: see :func:`evolve`; the evolution's time then includes the time spent
    on it before a resume)."""
    t0 = time.perf_counter()
    evo = evolve(cfg, steps, arenas, progress, checkpointer)
    t1 = time.perf_counter()
    if checkpointer is not None:
        t0 -= checkpointer.before_s
    sampled = evo.sample()
    test = run_test_phase(cfg, sampled)
    t2 = time.perf_counter()
    return {
        "history": evo.history,
        "sampled": [{"arena": k, **s} for k, s in enumerate(sampled)],
        "test": test,
        "timings": {
            "evolution_s": t1 - t0,
            "test_s": t2 - t1,
            "evolution_agent_steps_per_s": evo.world.step_index * evo.n_agents / max(t1 - t0, 1e-9),
            "host_share": evo.host_seconds / max(evo.host_seconds + evo.device_seconds, 1e-9),
            "genetic_steps": evo.genetic_steps,
            "bytes_per_agent": evo.bytes_per_agent(),
        },
    }


# -- run folders -------------------------------------------------------------------------------


def _threads(cfg):
    import os

    from gebt.sim.runtime import taichi_init_args

    args = taichi_init_args()
    return int(args.get("cpu_max_num_threads") or cfg.threads or os.cpu_count() or 1)


def arena_rows(history):
    """Each arena's course in long form (arena_history.csv): step, arena, task score and weight
    delivered so far, at every history row. history.csv keeps only their means over arenas."""
    return [{"step": h["step"], "arena": k, "task_score": score, "delivered": moved}
            for h in history for k, (score, moved) in enumerate(zip(h["arena_task_scores"], h["arena_delivered"]))]


def score_rows(test, every):
    """The test scores in long form: team, arena, run, step, score."""
    return [{"team": team, "arena": r.get("arena", ""), "run": r["run"], "step": (k + 1) * every, "score": v}
            for team, res in test.items() for r in res["runs"] for k, v in enumerate(r["scores"])]


def run_protocol(cfg, out, progress=False, checkpoint_minutes=None):
    """The whole protocol into run folder ``out``; returns its summary (also summary.json).

    The evolution is saved into the folder (``evolution.ckpt.npz``) every
    ``checkpoint_minutes`` minutes of wall time (default
    :data:`gebt.evolution.checkpoint.DEFAULT_MINUTES`; 0: never), and a folder that holds such
    a checkpoint of the same config and code goes on from it: a run interrupted after hours
    loses at most those minutes, and ends exactly as it would have. The checkpoint is removed
    once the run is done."""
    import pathlib

    from gebt.analysis.stats import compare
    from gebt.config import dump_yaml
    from gebt.evolution.checkpoint import DEFAULT_MINUTES, FILE, Checkpointer
    from gebt.provenance import git_revision, provenance, versions
    from gebt.runfolder import atomic_write, mark_done, write_csv, write_json

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(out / "config.yaml", dump_yaml(cfg))
    t0 = time.time()
    git = git_revision()  # the code that runs: read before, as a checkout may move meanwhile
    checkpointer = Checkpointer(out / FILE, DEFAULT_MINUTES if checkpoint_minutes is None else checkpoint_minutes)
    result = run_all(cfg, progress=progress, checkpointer=checkpointer)
    hist_fields = ["step", "task_score", "mean_fitness", "best_fitness", "genetic_steps", "exchanges",
                   "distinct_phenotypes", "mean_tree_size"]
    write_csv(out / "history.csv", result["history"], hist_fields)
    if "arena_task_scores" in result["history"][-1]:
        write_csv(out / "arena_history.csv", arena_rows(result["history"]), ["step", "arena", "task_score", "delivered"])
    write_csv(out / "test_scores.csv", score_rows(result["test"], cfg.record_every),
              ["team", "arena", "run", "step", "score"])
    from gebt.bt.tree import from_json

    for s in result["sampled"]:
        for i, tree in enumerate(s["trees"]):
            stem = f"arena{s['arena']:03d}_rank{i:03d}"
            write_json(out / "sampled" / f"{stem}.json", {"tree": tree, "fitness": s["fitness"][i],
                                                          "genome": s["genomes"][i], "arena": s["arena"], "rank": i})
            atomic_write(out / "sampled" / f"{stem}.dot", from_json(tree).to_dot())
    finals = {team: [r["final_score"] for r in res["runs"]] for team, res in result["test"].items()}
    summary = {
        "task": cfg.task,
        "preset": cfg.preset,
        "seed": cfg.seed,
        "final_scores": compare(finals["evolved"], finals["handcoded"]),
        "evolution": {**{k: result["history"][-1][k] for k in hist_fields},
                      **learning_summary(result["history"][-1])},
        "timings": result["timings"],
    }
    write_json(out / "summary.json", summary)

    write_json(out / "meta.json", {
        "seed": cfg.seed, "task": cfg.task, "preset": cfg.preset, "versions": versions(), "git": git,
        "threads": _threads(cfg), "arch": cfg.arch, "started": t0, "wall_s": time.time() - t0 + checkpointer.before_s,
        "resumed_at_step": checkpointer.resumed_step,
        "timings": result["timings"], **provenance(cfg),
    })
    mark_done(out)
    checkpointer.discard()
    return summary
