"""The paper's protocol (SPEC section 6): evolve, sample behaviours, test against hand-coded.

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

from gebt.geese import Evolution
from gebt.simulate import simulate
from gebt.tasks import handcoded_tree
from kernels.rng import derive_seed

TEST_SEED_RUN = 1 << 24  # the "run" index the test seed is derived from (no arena has it)


def test_seed(cfg):
    return int(derive_seed(cfg.seed, TEST_SEED_RUN))


def _progress(total, desc, enabled):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="step", disable=not (enabled and sys.stderr.isatty()),
                file=sys.stderr, mininterval=0.5)


def evolve(cfg, steps=None, arenas=None, progress=False):
    """Run the evolution phase; returns the Evolution (history, population, sampling)."""
    steps = cfg.evolution.steps if steps is None else int(steps)
    evo = Evolution(cfg, arenas=arenas)
    with _progress(steps, f"evolve {cfg.task}", progress) as bar:
        evo.run(steps, progress=bar)
    return evo


def test_phase(cfg, sampled):
    """Test runs of every arena's sampled trees and of the hand-coded tree, in the same worlds.

    Returns ``{"evolved": {...}, "handcoded": {...}}``, each shaped as ``gebt simulate --json``
    prints it; evolved runs carry the ``arena`` they were sampled from.
    """
    seed = test_seed(cfg)
    evolved = {"runs": [], "steps_per_s": 0.0}
    rates = []
    for k, s in enumerate(sampled):
        res = simulate(cfg, None, trees=s["trees"], seed=seed)
        for r in res["runs"]:
            evolved["runs"].append({"arena": k, **r})
        rates.append(res["steps_per_s"])
    evolved["steps_per_s"] = sum(rates) / len(rates) if rates else 0.0
    handcoded = simulate(cfg, handcoded_tree(cfg.task), seed=seed)
    return {"evolved": evolved, "handcoded": handcoded}


def run_all(cfg, steps=None, arenas=None, progress=False):
    """Evolution, sampling and the test phase: the ``gebt evolve --json`` object, plus timings."""
    t0 = time.perf_counter()
    evo = evolve(cfg, steps, arenas, progress)
    t1 = time.perf_counter()
    sampled = evo.sample()
    test = test_phase(cfg, sampled)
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
