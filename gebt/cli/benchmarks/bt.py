"""``gebt bench bt``: behaviour-tree interpreter throughput, against py_trees on the same trees.

What is measured:

- **agent_ticks_per_s**: ``N`` agents (1e4, 1e5, 1e6 by default), each with its own random
  tree of about 30 nodes (20-40; :data:`BENCH_TREES`), all compiled into one program store;
  leaves are :class:`gebt.kernels.scripted.HashLeaves` (SUCCESS or FAILURE, half and half, from a
  hash of agent, leaf and step: no memory traffic, a shift per leaf). One run is ``--ticks``
  launches of the tick kernel (each ticks all N agents once) and a sync; the figure is
  ``N * ticks / elapsed``, median over ``--runs`` runs, after one untimed warm-up tick (which
  also compiles); ``ticks`` is raised for small swarms so that a run ticks at least 2e6
  agents. Tree generation, compilation and upload are not timed.
- **py_trees_ticks_per_s**: py_trees 2.x ticking the first ``--py-trees-sample`` of the same
  trees (``Sequence(memory=True)``, ``Selector(memory=False)``, ``Inverter``), whose leaves
  compute the same hash in Python, one tree after another in this one Python process (one
  core), ``--py-trees-ticks`` ticks each: ticks / elapsed. Each of a row's runs times
  py_trees just before the interpreter, so both see the same machine; medians over the runs.
  The sample's trees are in every row's swarm. ``ratio`` is ``agent_ticks_per_s /
  py_trees_ticks_per_s`` (Taichi on all ``--threads`` cores against one Python thread, the
  way each is used).
- Before timing, the first ticks of the sample are checked: py_trees and the interpreter
  must agree on every root status and node count, or the benchmark stops.
"""

import os
import time

import numpy as np

from gebt.cli.commands import add_agents_argument, agents_of
from gebt.errors import GebtError, InternalError

HELP = "behaviour-tree interpreter: agent-ticks/s at 1e4-1e6 agents, and py_trees on the same trees"

# Random trees of "about 30 nodes": redrawn until 20..40 nodes (mean ~29), depth <= 6 levels.
BENCH_TREES = dict(max_depth=6, children=(2, 4), leaf_prob=(0.0, 0.3, 0.5, 0.7, 0.9), node_range=(20, 40))

# A timed run ticks at least this many agents (small swarms: more launches per run).
MIN_RUN_AGENT_TICKS = 2_000_000

# The host mirror of gebt.kernels.scripted.hash4 / HashLeaves (bit mode).
_M32 = 0xFFFFFFFF


def hash4(seed, agent, ordinal, step):
    """Python twin of :func:`gebt.kernels.scripted.hash4` (lowbias32 of the spread key words)."""
    from gebt.kernels import scripted as s

    h = (seed + agent * s.H_AGENT + ordinal * s.H_ORDINAL + step * s.H_STEP) & _M32
    h ^= h >> 16
    h = (h * 0x7FEB352D) & _M32
    h ^= h >> 15
    h = (h * 0x846CA68B) & _M32
    h ^= h >> 16
    return h


def hash_status(seed, agent, ordinal, step):
    """The status :class:`gebt.kernels.scripted.HashLeaves` (default mode) gives: 0 SUCCESS, 1 FAILURE."""
    return (hash4(seed, agent, ordinal >> 5, step) >> (ordinal & 31)) & 1


def add_arguments(parser):
    add_agents_argument(parser, (10_000, 100_000, 1_000_000), "swarm sizes to measure (default: 1e4,1e5,1e6)")
    parser.add_argument("--ticks", type=int, default=10,
                        help="tick launches per timed run, at least (default 10; more for small swarms, "
                             "so that a run ticks >= 2e6 agents)")
    parser.add_argument("--runs", type=int, default=5, help="timed runs per size; the median is reported (default 5)")
    parser.add_argument("--threads", type=int, default=None, help="CPU threads for Taichi (default: all cores)")
    parser.add_argument("--arch", choices=("cpu", "cuda"), default="cpu", help="Taichi backend (default cpu)")
    parser.add_argument("--py-trees-sample", type=int, default=200, help="trees py_trees ticks (default 200)")
    parser.add_argument("--py-trees-ticks", type=int, default=10, help="ticks per py_trees tree (default 10)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the trees and leaf statuses (default 1)")


def distinct_programs(code, offsets, lengths, chunk=100_000):
    """How many of the programs differ (two 64-bit position-weighted sums and the length
    per program; done in chunks of programs to bound memory)."""
    offsets, lengths = np.asarray(offsets, np.int64), np.asarray(lengths, np.int64)
    rng = np.random.default_rng(12345)
    w = rng.integers(1, 2**63, size=(2, 2 * int(lengths.max())), dtype=np.uint64) | np.uint64(1)
    keys = []
    for a in range(0, len(offsets), chunk):
        off, n_words = offsets[a:a + chunk], 2 * lengths[a:a + chunk]
        lo = int(off[0])
        words = np.asarray(code[lo:int(off[-1] + n_words[-1])]).astype(np.uint32).astype(np.uint64)
        starts = off - lo
        pos = np.arange(len(words)) - np.repeat(starts, n_words)
        with np.errstate(over="ignore"):
            k1 = np.add.reduceat(words * w[0][pos], starts)
            k2 = np.add.reduceat((words + np.uint64(7)) * w[1][pos], starts)
        keys.append(np.stack([k1, k2, lengths[a:a + chunk].astype(np.uint64)], axis=1))
    return int(len(np.unique(np.concatenate(keys), axis=0)))


def _py_trees_sample(forest, sample, seed, clock):
    import py_trees

    class HashLeaf(py_trees.behaviour.Behaviour):
        """A py_trees leaf with the interpreter's scripted status (same hash, in Python)."""

        def __init__(self, name, agent, ordinal):
            super().__init__(name)
            self.agent, self.ordinal = agent, ordinal

        def update(self):
            bit = hash_status(seed, self.agent, self.ordinal, clock[0])
            return py_trees.common.Status.FAILURE if bit else py_trees.common.Status.SUCCESS

    roots = []
    for a in range(sample):
        tree = forest.tree(a)
        roots.append(tree.to_py_trees(lambda leaf, k, a=a: HashLeaf(leaf.label, a, k)))
    return roots


def _count_ticked(root):
    """Tick a py_trees tree once; the number of nodes ticked, Inverters not counted (they are
    not nodes of the bytecode)."""
    import py_trees

    return sum(1 for node in root.tick() if not isinstance(node, py_trees.decorators.Inverter))


def run(args):
    from gebt.sim.runtime import init_taichi  # first: it keeps Taichi's banner off stdout (--json)

    try:
        import py_trees
    except ImportError:
        raise GebtError("gebt bench bt needs py_trees (pip install 'py_trees>=2,<3')") from None

    from gebt.bt.compiler import compile_many
    from gebt.bt.store import ProgramStore
    from gebt.bt.tree import random_forest
    from gebt.experiments.scaling import against_memcopy
    from gebt.kernels import bytecode as bc

    sizes = sorted(set(agents_of(args)))
    if min(sizes) < 1 or args.ticks < 1 or args.runs < 1:
        raise GebtError("--agents, --ticks and --runs must be positive")
    ti = init_taichi(args.arch, args.threads or 0)
    from gebt.kernels.interpreter import Interpreter
    from gebt.kernels.scripted import HashLeaves

    n_max = sizes[-1]
    sample = min(args.py_trees_sample, n_max)
    t0 = time.perf_counter()
    forest = random_forest(np.random.default_rng(args.seed), n_max, **BENCH_TREES)
    code, offsets, lengths = compile_many(forest)
    store = ProgramStore(n_max, capacity_words=int(1.1 * (2 * lengths.sum() + 16 * n_max)))
    store.set_programs(np.arange(n_max), (code, offsets, lengths))
    programs = store.programs
    interp = Interpreter(programs, HashLeaves(seed=args.seed))
    prep_s = time.perf_counter() - t0

    # The same first ticks in py_trees and in the interpreter: statuses and node counts agree.
    clock = [0]
    roots = _py_trees_sample(forest, sample, args.seed, clock)
    to_status = {py_trees.common.Status.SUCCESS: bc.SUCCESS, py_trees.common.Status.FAILURE: bc.FAILURE}
    for step in range(3):
        clock[0] = step
        before = programs.visited.to_numpy()[:sample]
        interp.tick(step, n_active=sample)
        counts = np.array([_count_ticked(r) for r in roots])
        status = np.array([to_status[r.status] for r in roots])
        if not (np.array_equal(status, programs.status.to_numpy()[:sample])
                and np.array_equal(counts, programs.visited.to_numpy()[:sample] - before)):
            raise InternalError("py_trees and the interpreter disagree on the benchmark trees")

    def py_trees_run(first_step):
        """py_trees ticks per second on one Python thread (the sample, --py-trees-ticks each)."""
        t = time.perf_counter()
        for k in range(args.py_trees_ticks):
            clock[0] = first_step + k
            for root in roots:
                root.tick_once()
        return sample * args.py_trees_ticks / (time.perf_counter() - t)

    # Each run times py_trees and then the interpreter, side by side, so that both see the
    # same machine (a shared machine's speed drifts); medians over the runs.
    rows = []
    step = 1000
    for n in sizes:
        interp.tick(step, n_active=n)  # warm-up (and compile)
        ti.sync()
        step += 1
        programs.reset_visited()
        ticks = max(args.ticks, -(-MIN_RUN_AGENT_TICKS // n))
        rates, py_rates = [], []
        for _ in range(args.runs):
            py_rates.append(py_trees_run(step))
            t = time.perf_counter()
            for _ in range(ticks):
                interp.tick(step, n_active=n)
                step += 1
            ti.sync()
            rates.append(n * ticks / (time.perf_counter() - t))
        visited = programs.visited.to_numpy()[:n].astype(np.int64).sum() / (n * ticks * args.runs)
        rate, py_rate = float(np.median(rates)), float(np.median(py_rates))
        rows.append(dict(
            agents=n,
            agent_ticks_per_s=rate,
            py_trees_ticks_per_s=py_rate,
            ratio=rate / py_rate,
            # the code and tick state of the n agents ticked
            **against_memcopy(int(programs.nbytes() * n / n_max), n / rate, name="tick"),
            runs=args.runs,
            ticks_per_run=ticks,
            min_agent_ticks_per_s=float(min(rates)),
            max_agent_ticks_per_s=float(max(rates)),
            mean_tree_nodes=float(lengths[:n].mean()),
            nodes_visited_per_tick=float(visited),
            distinct_programs=distinct_programs(code[: offsets[n - 1] + 2 * lengths[n - 1]],
                                                offsets[:n], lengths[:n]),
            py_trees_sample=sample,
            py_trees_ticks_per_run=sample * args.py_trees_ticks,
            threads=args.threads or os.cpu_count(),
            arch=args.arch,
        ))

    if args.json:
        import json

        print(json.dumps(rows, indent=2))
    else:
        print(f"trees: random, {BENCH_TREES['node_range'][0]}-{BENCH_TREES['node_range'][1]} nodes, "
              f"depth <= {BENCH_TREES['max_depth']}; setup {prep_s:.1f} s (not timed); "
              f"py_trees on {sample} of the same trees, one thread")
        print(f"{'agents':>9} {'agent-ticks/s':>14} {'py_trees/s':>11} {'ratio':>7} "
              f"{'nodes/tree':>10} {'visited/tick':>12} {'distinct':>9} {'x memcpy':>9}")
        for r in rows:
            print(f"{r['agents']:>9} {r['agent_ticks_per_s']:>14.3e} {r['py_trees_ticks_per_s']:>11.0f} "
                  f"{r['ratio']:>7.0f} {r['mean_tree_nodes']:>10.1f} {r['nodes_visited_per_tick']:>12.1f} "
                  f"{r['distinct_programs']:>9} {r['tick_over_memcopy']:>9.2f}")
        print("x memcpy: a tick's time over one np.copyto pass over the ticked agents' code and tick state")
    return 0
