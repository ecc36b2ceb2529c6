"""``gebt selfcheck --arch cuda``: does a GPU backend give the CPU's results, and how fast is it?

Runs a test-phase world for N steps with the same seed on the CPU and on the given backend,
each in a fresh spawned process, and compares the integer state (items' carriers and credit,
agents' loads, memories and cells). Then it measures the backend's throughput at 1e6 and 1e7
agents. Without such a device it says so in one line. ``--arch cpu`` compares one CPU thread
with all of them (a check that runs anywhere).
"""

import hashlib
import multiprocessing
import time

from gebt.cli.commands import add_agents_argument, agents_of, print_json

NAME = "selfcheck"
HELP = "check a Taichi backend against the CPU (same seed, integer state) and measure its throughput"

INT_FIELDS = ("agent_ncarry", "agent_carry", "agent_carried_fx", "agent_attached", "agent_memory", "item_carrier",
              "item_attached", "item_credited")


def add_arguments(parser):
    parser.add_argument("--arch", choices=("cuda", "vulkan", "cpu"), default="cuda")
    parser.add_argument("--steps", type=int, default=300, metavar="N", help="steps compared (default 300)")
    add_agents_argument(parser, (1_000_000, 10_000_000), "throughput sizes (default 1e6,1e7)")
    parser.add_argument("--json", action="store_true")


def _probe(arch):
    """Whether Taichi really runs on ``arch`` here (it falls back to the CPU otherwise)."""
    import os

    os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
    os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)  # Taichi's start-up lines: the verdict is the caller's one line
    os.dup2(devnull, 2)
    import taichi as ti
    from taichi.lang import impl

    try:
        ti.init(arch=getattr(ti, arch), log_level=ti.ERROR)
    except Exception as exc:  # noqa: BLE001 - any failure means: not available
        return False, str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    got = impl.current_cfg().arch
    return got == getattr(ti, arch), str(got)


def _state(arch, threads, steps, arenas):
    import os

    os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
    from gebt.config import config_from_dict
    from gebt.sim.world import World, init_taichi
    from gebt.tasks import handcoded_tree

    init_taichi(arch, threads)
    cfg = config_from_dict({"task": "foraging"}, [f"arenas={arenas}"])
    w = World(cfg, phase="test")
    w.set_trees([handcoded_tree("foraging")])
    w.step(steps)
    s = w.state
    digest = {name: hashlib.sha256(getattr(s, name).to_numpy().tobytes()).hexdigest()[:16] for name in INT_FIELDS}
    digest["agent_cell"] = hashlib.sha256(w.field.agent_cell.to_numpy().tobytes()).hexdigest()[:16]
    return digest


def _throughput(arch, n, steps=20):
    import os

    os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
    import taichi as ti

    from gebt.config import config_from_dict
    from gebt.sim.world import World, init_taichi
    from gebt.tasks import handcoded_tree

    init_taichi(arch, 0)
    cfg = config_from_dict({"task": "foraging"}, [f"arenas={max(1, n // 100)}"])
    w = World(cfg, phase="test")
    w.set_trees([handcoded_tree("foraging")])
    w.step(2)
    ti.sync()
    t = time.perf_counter()
    w.step(steps)
    ti.sync()
    return {"agents": w.n_agents, "agent_steps_per_s": w.n_agents * steps / (time.perf_counter() - t)}


def _spawn(fn, *args):
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        return pool.apply(fn, args)


def run(args):
    from gebt.errors import GebtError

    if args.arch != "cpu":
        ok, what = _spawn(_probe, args.arch)
        if not ok:
            raise GebtError(f"no {args.arch} device here (Taichi reports: {what}); nothing to check")
    t0 = time.perf_counter()
    arenas = 20
    reference = _spawn(_state, "cpu", 1, args.steps, arenas)
    other = _spawn(_state, args.arch, 0, args.steps, arenas)
    same = reference == other
    sizes = agents_of(args)
    speed = [_spawn(_throughput, args.arch, n) for n in sizes]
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
