"""How cost grows with the swarm (``gebt scale``).

Every (size, phase) point runs in a fresh spawned process, so its peak memory is its own:
the test phase (fixed hand-coded trees, every kernel of a step) and the evolution phase (host
genetic steps included). Sizes grow either by arenas (independent copies of the task world)
or as one large world (a grid of task tiles, ``world.tiles``, that agents can cross).

Per point: steps/s, agent-steps/s, peak resident memory, bytes per agent (every Taichi field
and host array of the phase), compile time (the first step's time beyond a steady step), and a
memory-copy pass over as many bytes as the phase's state, timed in the same process: the
step's cost in memory-copy passes says how far it is from the memory-bandwidth limit.
"""

import math
import statistics
import time

import numpy as np


def _shape(cfg_agents, n, mode):
    if mode == "arenas":
        return {"arenas": max(1, round(n / cfg_agents)), "tiles": None}
    side = max(1, round(math.sqrt(n / cfg_agents)))
    return {"arenas": 1, "tiles": [side, side]}


def memcopy_seconds(nbytes, repeats=5):
    """Median seconds of one ``np.copyto`` pass over ``nbytes`` bytes: the yardstick that the
    scaling table and the benchmarks divide a step by (how many passes over memory it costs)."""
    src = np.ones(max(1, int(nbytes)), np.uint8)
    dst = np.empty_like(src)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        np.copyto(dst, src)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def against_memcopy(nbytes, seconds, name="step"):
    """``{"state_bytes", "memcopy_s", "<name>_over_memcopy"}``: ``seconds`` (one step or tick)
    over one copy pass over ``nbytes``, the copy timed here, in the caller's process."""
    copy_s = memcopy_seconds(nbytes)
    return {"state_bytes": nbytes, "memcopy_s": copy_s, f"{name}_over_memcopy": seconds / copy_s if copy_s > 0 else None}


def _point(config, overrides, n, mode, phase, threads):
    import resource

    from gebt.config import config_from_dict, load_config
    from gebt.sim.runtime import init_taichi

    base = load_config(config, overrides) if config else config_from_dict({"task": "foraging"}, overrides)
    per = base.evolution_agents() if phase == "evolve" else base.agents_in_test()
    shape = _shape(per, n, mode)
    extra = [f"arenas={shape['arenas']}"] + ([f"world.tiles={shape['tiles']}"] if shape["tiles"] else [])
    cfg = load_config(config, list(overrides) + extra) if config else config_from_dict({"task": "foraging"},
                                                                                       list(overrides) + extra)
    init_taichi(cfg.arch, threads or cfg.threads)
    import taichi as ti

    t_build = time.perf_counter()
    if phase == "evolve":
        from gebt.evolution.geese import Evolution

        evo = Evolution(cfg)
        world, agents = evo.world, evo.n_agents

        def step():
            evo.step()

        holder = evo
    else:
        from gebt.sim.world import World
        from gebt.tasks import handcoded_tree

        world = World(cfg, phase="test", agent_fitness=False)  # as the protocol's test phase
        world.set_trees([handcoded_tree(cfg.task)])
        agents = world.n_agents

        def step():
            world.step()

        holder = WorldHolder(world)
    build = time.perf_counter() - t_build
    t = time.perf_counter()
    step()
    ti.sync()
    first = time.perf_counter() - t
    steps = int(max(5, min(200, 4e6 // agents)))
    blocks = []
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(max(1, steps // 3)):
            step()
        ti.sync()
        blocks.append((time.perf_counter() - t) / max(1, steps // 3))
    per_step = statistics.median(blocks)
    from gebt.evolution.geese import memory_bytes

    nbytes = memory_bytes(holder)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # kilobytes on Linux
    return {
        "agents": int(agents),
        "phase": phase,
        "mode": mode,
        "arenas": shape["arenas"],
        "tiles": shape["tiles"],
        "steps_per_s": 1.0 / per_step,
        "agent_steps_per_s": agents / per_step,
        "seconds_per_step": per_step,
        "peak_bytes": int(peak),
        "bytes_per_agent": nbytes / agents,
        "compile_s": max(0.0, first - per_step),
        "build_s": build,
        **{k: v for k, v in against_memcopy(nbytes, per_step).items() if k != "state_bytes"},
    }


class WorldHolder:
    """Gives memory_bytes the same view of a test-phase world as of an Evolution."""

    def __init__(self, world):
        self.world = world
        self.geese = None
        self.store = None
        self.pool = None


def run_point(config, overrides, n, mode, phase, threads=None):
    from gebt.sim.runtime import in_fresh_process

    return in_fresh_process(_point, config, list(overrides), n, mode, phase, threads)


def scale(config, overrides, sizes, mode="arenas", phases=("evolve", "test"), threads=None, progress=None):
    rows = []
    for phase in phases:
        for n in sizes:
            rows.append(run_point(config, overrides, n, mode, phase, threads))
            if progress:
                progress(rows[-1])
    return rows


def fitted_slope(rows, phase, lo=1e4, hi=1e6):
    """Least-squares slope of log(time per step) against log(agents) between lo and hi."""
    pts = [(r["agents"], r["seconds_per_step"]) for r in rows if r["phase"] == phase and lo * 0.9 <= r["agents"] <= hi * 1.1]
    if len(pts) < 2:
        return None
    x = np.log10([p[0] for p in pts])
    y = np.log10([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for phase, marker in (("evolve", "o"), ("test", "s")):
        pts = sorted((r["agents"], r["seconds_per_step"]) for r in rows if r["phase"] == phase)
        if not pts:
            continue
        xs, ys = zip(*pts)
        slope = fitted_slope(rows, phase)
        label = f"{phase} phase" + (f" (slope {slope:.2f}, 1e4-1e6)" if slope is not None else "")
        ax.loglog(xs, ys, marker=marker, label=label)
    ax.set_xlabel("agents")
    ax.set_ylabel("seconds per step")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title("Time per step against swarm size")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
