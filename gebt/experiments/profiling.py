"""Where the evolution's step time goes: Taichi kernels and host phases (``gebt profile``).

The measurement runs twice in fresh spawned processes with the same config and seed (the
same work): once with Taichi's kernel profiler on, once without, so the profiler's own
overhead is measured, not guessed. Warm-up steps (kernel compilation, the first burst of
exchanges) run before the profiler's records are cleared.

Kernels are grouped by their Python kernel name (Taichi names the offloaded tasks of a kernel
``<name>_c<id>_<n>_kernel_<k>_<kind>``); the tasks of each kernel are kept as detail. The
world's step is one fused kernel (``step``: tick, resolve, account, bin and the genome
exchange). Host phases are timed in :class:`gebt.evolution.geese.Evolution` (``HOST_PHASES``); the
remainder of the host's time is reported as ``other``.
"""

import re
import time

_TASK = re.compile(r"^(?P<base>.+?)_c\d+_\d+_kernel_(?P<task>\d+)_(?P<kind>\w+)$")


def _records():
    from taichi.lang import impl

    prog = impl.get_runtime().prog
    prog.sync_kernel_profiler()
    prog.update_kernel_profiler()
    return [(r.name, r.kernel_time / 1e3) for r in prog.get_kernel_profiler_records()]


def _worker(config, overrides, steps, warmup, profiler, threads):
    from gebt.config import config_from_dict, load_config
    from gebt.evolution.geese import HOST_PHASES, Evolution
    from gebt.sim.runtime import init_taichi

    cfg = load_config(config, overrides) if config else config_from_dict({"task": "foraging"}, overrides)
    init_taichi(cfg.arch, threads or cfg.threads, profiler=profiler)
    import taichi as ti

    evo = Evolution(cfg)
    evo.run(warmup, record_every=10**9)
    if profiler:
        ti.profiler.clear_kernel_profiler_info()
    before = dict(evo.clock.seconds)
    host0, dev0 = evo.host_seconds, evo.device_seconds
    t0 = time.perf_counter()
    evo.run(steps, record_every=10**9)
    ti.sync()
    wall = time.perf_counter() - t0
    host = {p: evo.clock.seconds[p] - before.get(p, 0.0) for p in HOST_PHASES}
    host_total = evo.host_seconds - host0
    out = {"wall_s": wall, "steps": steps, "agents": evo.n_agents, "host": host, "host_total_s": host_total,
           "device_s": evo.device_seconds - dev0, "genetic_steps": evo.genetic_steps}
    if profiler:
        out["records"] = _records()
    return out


def profile(config=None, overrides=(), steps=100, warmup=20, threads=None, repeats=2):
    """Profile ``steps`` evolution steps; returns ``{"kernels", "tasks", "host", "overhead", ...}``.

    Plain and profiled runs alternate ``repeats`` times (medians: other load on the machine
    moves single runs by more than the profiler does). What is reported comes from the run
    that is not distorted: kernel times from the profiler's records (timed inside each task),
    host phases and the step time from the plain runs. The profiler's own cost, the profiled
    wall time less the plain one, is reported apart (``profiler``), shared out over the
    kernels by their number of task records, and subtracted: ``host`` + ``kernels`` +
    ``device_other`` add up to the plain step (``seconds_per_step_unprofiled``).
    """
    import statistics

    from gebt.sim.runtime import in_fresh_process

    plains, profs = [], []
    for _ in range(max(1, repeats)):
        plains.append(in_fresh_process(_worker, config, list(overrides), steps, warmup, False, threads))
        profs.append(in_fresh_process(_worker, config, list(overrides), steps, warmup, True, threads))
    median = statistics.median
    plain_wall, prof_wall = median(p["wall_s"] for p in plains), median(p["wall_s"] for p in profs)
    prof = sorted(profs, key=lambda p: p["wall_s"])[len(profs) // 2]
    per_kernel, per_task, records = {}, {}, {}
    for name, seconds in prof["records"]:
        m = _TASK.match(name)
        base = m.group("base") if m else name
        per_kernel[base] = per_kernel.get(base, 0.0) + seconds
        records[base] = records.get(base, 0) + 1
        label = f"{base}[{m.group('task')}:{m.group('kind')}]" if m else name
        per_task[label] = per_task.get(label, 0.0) + seconds
    n = prof["steps"]

    def rows(d):
        return sorted(({"name": k, "seconds_per_step": v / n} for k, v in d.items()),
                      key=lambda r: -r["seconds_per_step"])

    host = {p: median(run["host"][p] for run in plains) for p in prof["host"]}
    host_total = median(run["host_total_s"] for run in plains)
    host["other"] = max(0.0, host_total - sum(host.values()))
    # The rest of the plain step: kernel launches, the world's Python and the records' reads.
    device_other = max(0.0, plain_wall - host_total - sum(per_kernel.values()))
    cost = prof_wall - plain_wall
    per_record = max(cost, 0.0) / max(1, len(prof["records"]))
    return {
        "kernels": rows(per_kernel),
        "tasks": rows(per_task),
        "host": rows(host),
        "device_other_seconds_per_step": device_other / n,
        "profiler": {"seconds_per_step": cost / n, "records_per_step": len(prof["records"]) / n,
                     "kernels": rows({k: c * per_record for k, c in records.items()})},
        "overhead": cost / plain_wall,
        "agents": prof["agents"],
        "steps": n,
        "seconds_per_step": prof_wall / n,
        "seconds_per_step_unprofiled": plain_wall / n,
        "genetic_steps": prof["genetic_steps"],
        "repeats": len(profs),
    }


def plot(result, path):
    """A stacked bar: the step's time split into kernels and host phases."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    bottom = 0.0
    parts = [("kernel " + r["name"], r["seconds_per_step"]) for r in result["kernels"]]
    parts += [("host " + r["name"], r["seconds_per_step"]) for r in result["host"]]
    parts.append(("device other (launches, Python)", result.get("device_other_seconds_per_step", 0.0)))
    cmap = plt.get_cmap("tab20")
    for i, (label, sec) in enumerate(p for p in parts if p[1] > 0):
        ms = sec * 1e3
        ax.bar([0], [ms], bottom=bottom, color=cmap(i % 20), label=f"{label} ({ms:.2f} ms)", width=0.5)
        bottom += ms
    ax.set_xticks([0])
    ax.set_xticklabels([f"{result['agents']:,} agents"])
    ax.set_ylabel("ms per step")
    ax.set_title(f"Evolution step time, unprofiled\n(profiler overhead {100 * result['overhead']:+.1f} %, subtracted)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1))
    ax.set_xlim(-0.6, 0.6)
    fig.tight_layout()
    # the legend sits outside the axes; "tight" keeps it and the title inside the image
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path
