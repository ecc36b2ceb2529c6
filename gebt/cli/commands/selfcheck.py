"""``gebt selfcheck --arch cuda``: does a GPU backend give the CPU's results, and how fast is it?

Runs a test-phase world for N steps with the same seed on the CPU and on the given backend,
each in a fresh spawned process, and compares the integer state (items' carriers and credit,
agents' loads, memories and cells). Then it measures the backend's throughput at 1e6 and 1e7
agents. Without such a device it says so in one line. ``--arch cpu`` compares one CPU thread
with all of them (a check that runs anywhere).
"""

import hashlib
import time

from gebt.cli.commands import add_agents_argument, agents_of, print_json
from gebt.sim.runtime import in_fresh_process, probe_arch

NAME = "selfcheck"
HELP = "check a Taichi backend against the CPU (same seed, integer state) and measure its throughput"

INT_FIELDS = ("agent_ncarry", "agent_carry", "agent_carried_fx", "agent_attached", "agent_memory", "item_carrier",
              "item_attached", "item_credited")


def add_arguments(parser):
    parser.add_argument("--arch", choices=("cuda", "vulkan", "cpu"), default="cuda")
    parser.add_argument("--steps", type=int, default=300, metavar="N", help="steps compared (default 300)")
    add_agents_argument(parser, (1_000_000, 10_000_000), "throughput sizes (default 1e6,1e7)")
    parser.add_argument("--json", action="store_true")


def _state(arch, threads, steps, arenas):
    from gebt.config import config_from_dict
    from gebt.sim.runtime import init_taichi
    from gebt.sim.world import World
    from gebt.tasks import handcoded_tree

    init_taichi(arch, threads)
    cfg = config_from_dict({"task": "foraging"}, [f"arenas={arenas}"])
    w = World(cfg, phase="test", agent_fitness=False)
    w.set_trees([handcoded_tree("foraging")])
    w.step(steps)
    s = w.state
    digest = {name: hashlib.sha256(getattr(s, name).to_numpy().tobytes()).hexdigest()[:16] for name in INT_FIELDS}
    digest["agent_cell"] = hashlib.sha256(w.field.agent_cell.to_numpy().tobytes()).hexdigest()[:16]
    return digest


def _throughput(arch, n, steps=20):
    from gebt.config import config_from_dict
    from gebt.sim.runtime import init_taichi
    from gebt.sim.world import World
    from gebt.tasks import handcoded_tree

    ti = init_taichi(arch, 0)
    cfg = config_from_dict({"task": "foraging"}, [f"arenas={max(1, n // 100)}"])
    w = World(cfg, phase="test", agent_fitness=False)
    w.set_trees([handcoded_tree("foraging")])
    w.step(2)
    ti.sync()
    t = time.perf_counter()
    w.step(steps)
    ti.sync()
    return {"agents": w.n_agents, "agent_steps_per_s": w.n_agents * steps / (time.perf_counter() - t)}


def run(args):
    from gebt.errors import GebtError

    if args.arch != "cpu":
        ok, what = in_fresh_process(probe_arch, args.arch)
        if not ok:
            raise GebtError(f"no {args.arch} device here (Taichi reports: {what}); nothing to check")
    t0 = time.perf_counter()
    arenas = 20
    reference = in_fresh_process(_state, "cpu", 1, args.steps, arenas)
    other = in_fresh_process(_state, args.arch, 0, args.steps, arenas)
    same = reference == other
    sizes = agents_of(args)
    speed = [in_fresh_process(_throughput, args.arch, n) for n in sizes]
    result = {"arch": args.arch, "steps": args.steps, "agents_compared": arenas * 100, "identical": same,
              "mismatched": sorted(k for k in reference if reference[k] != other.get(k)), "throughput": speed,
              "seconds": time.perf_counter() - t0}
    if args.json:
        print_json(result)
    else:
        verdict = "identical" if same else f"DIFFERENT ({', '.join(result['mismatched'])})"
        base = "CPU, one thread" if args.arch == "cpu" else "CPU"
        print(f"{args.arch} vs {base}: integer state after {args.steps} steps ({arenas * 100} agents): {verdict}")
        for s in speed:
            print(f"  {args.arch} throughput at {s['agents']:,} agents: {s['agent_steps_per_s']:,.0f} agent-steps/s")
        print(f"  ({result['seconds']:.0f} s)")
    return 0 if same else 1
