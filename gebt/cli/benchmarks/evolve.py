"""``gebt bench evolve``: agent-steps per second of the evolution phase, genetic steps included.

Foraging with the paper preset, 100 agents an arena, swarms of 1e3, 1e5 and 1e6 agents as
arenas of one world. Each size: build, warm up (kernel compilation and the first steps'
burst of exchanges happen there), then time ``blocks`` consecutive blocks of steps; the
figure is the median block. The host share is the genetic steps' fraction of the step time.
"""

import statistics
import time

from gebt.cli.commands import add_agents_argument, agents_of

HELP = "agent-steps/s of the evolution phase (host genetic steps included) at 1e3, 1e5, 1e6 agents"
SIZES = (1_000, 100_000, 1_000_000)


def add_arguments(p):
    add_agents_argument(p, SIZES, "swarm sizes (default 1e3,1e5,1e6)")
    p.add_argument("--blocks", type=int, default=3, help="timed blocks per size (median reported)")
    p.add_argument("--config", default=None, help="config file (default: the foraging task, paper preset)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")


def _steps_for(n):
    return max(20, min(400, int(4e6 // n)))


def measure(n, blocks=3, config=None, overrides=()):
    from gebt.config import config_from_dict, load_config
    from gebt.evolution.geese import Evolution, memory_bytes
    from gebt.experiments.scaling import against_memcopy

    base = load_config(config, list(overrides)) if config else config_from_dict({"task": "foraging"}, list(overrides))
    per_arena = base.evolution_agents()
    arenas = max(1, round(n / per_arena))
    cfg = config_from_dict({"task": base.task}, list(overrides) + [f"arenas={arenas}"]) if not config else \
        load_config(config, list(overrides) + [f"arenas={arenas}"])
    t = time.perf_counter()
    evo = Evolution(cfg)
    evo.run(10, record_every=10**9)
    build = time.perf_counter() - t
    steps = _steps_for(evo.n_agents)
    rates, shares = [], []
    for _ in range(blocks):
        h0, d0 = evo.host_seconds, evo.device_seconds
        t = time.perf_counter()
        evo.run(steps, record_every=10**9)
        dt = time.perf_counter() - t
        rates.append(steps * evo.n_agents / dt)
        host, dev = evo.host_seconds - h0, evo.device_seconds - d0
        shares.append(host / max(host + dev, 1e-12))
    rate = statistics.median(rates)
    return {
        "agents": evo.n_agents,
        "arenas": arenas,
        "agent_steps_per_s": rate,
        **against_memcopy(memory_bytes(evo), evo.n_agents / rate),
        "block_rates": rates,
        "host_share": statistics.median(shares),
        "bytes_per_agent": evo.bytes_per_agent(),
        "genetic_steps": evo.genetic_steps,
        "steps_per_block": steps,
        "build_s": build,
    }


def run(args):
    from gebt.cli.commands import print_json
    from gebt.sim.runtime import init_taichi

    init_taichi("cpu", 0)
    sizes = agents_of(args)
    rows = [measure(n, args.blocks, args.config, args.set) for n in sizes]
    if args.json:
        print_json(rows)
        return 0
    print(f"evolution phase (foraging, paper preset unless --set), median of {args.blocks} blocks")
    print(f"{'agents':>10} {'agent-steps/s':>15} {'host share':>11} {'bytes/agent':>12} {'genetic steps':>14} {'x memcpy':>9}")
    for r in rows:
        print(f"{r['agents']:>10,} {r['agent_steps_per_s']:>15,.0f} {100 * r['host_share']:>10.1f}% "
              f"{r['bytes_per_agent']:>12,.0f} {r['genetic_steps']:>14,} {r['step_over_memcopy']:>9.2f}")
    print("x memcpy: a step's time over one np.copyto pass over the evolution's state, timed in the same process")
    print("targets: >= 2e7 agent-steps/s at 1e6 agents and <= 512 B/agent (issue 18), >= 1e6 at 1e3 (the 2019 code: about 6,000)")
    return 0
