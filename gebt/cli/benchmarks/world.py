"""``gebt bench world``: agent-steps per second of the test phase, every kernel of a step.

For each swarm size N the world is N / 100 arenas of the task's test world (100 agents starting
at the hub, the hand-coded tree), stepped together: tick, claims, heavy objects, accounting and
binning, one kernel launch per step. Each repetition places the world afresh (a new seed), runs
``--warmup`` steps (the first call also compiles), then times ``--steps`` steps; the figure is
the median over the repetitions of ``N * steps / seconds``.
"""

import statistics
import time

from gebt.cli.commands import add_agents_argument, agents_of

HELP = "world steps of the test phase: agent-steps/s at 1e3..1e6 agents (hand-coded trees, every kernel)"

DEFAULT_SIZES = (1_000, 10_000, 100_000, 1_000_000)


def add_arguments(parser):
    add_agents_argument(parser, DEFAULT_SIZES, "swarm sizes (agents in all arenas together; default 1e3,1e4,1e5,1e6)")
    parser.add_argument("--task", choices=("foraging", "transport", "maintenance"), default="foraging")
    parser.add_argument("--steps", type=int, default=100, help="timed steps per repetition (default 100)")
    parser.add_argument("--warmup", type=int, default=20, help="untimed steps before timing (default 20)")
    parser.add_argument("--repeats", type=int, default=3, help="repetitions per size (default 3)")
    parser.add_argument("--threads", type=int, default=0, help="CPU threads (default: all cores)")


def measure(task="foraging", sizes=DEFAULT_SIZES, steps=100, warmup=20, repeats=3, threads=0):
    """``[{"agents": N, "agent_steps_per_s": v, "step_over_memcopy": r, ...}, ...]`` (medians
    over ``repeats``; ``r``: a step's time over one memory-copy pass over the world's state,
    timed in the same process)."""
    from gebt.config import default_config
    from gebt.errors import GebtError
    from gebt.evolution.geese import memory_bytes
    from gebt.experiments.scaling import WorldHolder, against_memcopy
    from gebt.sim.runtime import init_taichi
    from gebt.sim.world import World
    from gebt.tasks import handcoded_tree

    ti = init_taichi("cpu", threads)
    cfg = default_config(task)
    per_arena = cfg.agents_in_test()
    out = []
    for n in sizes:
        if n < per_arena or n % per_arena:
            raise GebtError(f"swarm size {n} is not a multiple of {per_arena} agents per arena")
        arenas = n // per_arena
        world = World(cfg, runs=range(arenas), phase="test", agent_fitness=False)  # as the protocol's test phase
        tree = handcoded_tree(task)
        rates = []
        for r in range(repeats):
            world.reseed(range(arenas), seed=1000 + r)
            world.set_trees([tree])
            world.step(warmup)
            ti.sync()
            t0 = time.perf_counter()
            world.step(steps)
            ti.sync()
            rates.append(world.n_agents * steps / (time.perf_counter() - t0))
        rate = statistics.median(rates)
        out.append({"agents": world.n_agents, "agent_steps_per_s": rate,
                    **against_memcopy(memory_bytes(WorldHolder(world)), world.n_agents / rate)})
        del world
    return out


def run(args):
    from gebt.cli.commands import print_json

    rows = measure(args.task, agents_of(args), args.steps, args.warmup, args.repeats, args.threads)
    if args.json:
        print_json(rows)
        return 0
    print(f"world, test phase ({args.task}, hand-coded tree, 100 agents per arena at the hub; "
          f"steps {args.warmup}-{args.warmup + args.steps}, median of {args.repeats})")
    print(f"{'agents':>10}  {'agent-steps/s':>14}  {'steps/s':>9}  {'x memcpy':>8}")
    for row in rows:
        print(f"{row['agents']:>10}  {row['agent_steps_per_s']:>14.3g}  {row['agent_steps_per_s'] / row['agents']:>9.1f}"
              f"  {row['step_over_memcopy']:>8.2f}")
    print("x memcpy: a step's time over one np.copyto pass over the world's state, timed in the same process")
    return 0
