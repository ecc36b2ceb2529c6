"""``gebt profile CONFIG``: the cost of every kernel and host phase of an evolution step."""


from gebt.cli.commands import add_set_argument, add_threads_argument, print_json, write_result_folder

NAME = "profile"
HELP = "profile an evolution step: Taichi kernels and host phases per step, with the profiler's overhead"


def add_arguments(parser):
    parser.add_argument("config", metavar="CONFIG", help="YAML config file")
    parser.add_argument("--steps", type=int, default=100, metavar="N", help="profiled steps (default 100)")
    parser.add_argument("--warmup", type=int, default=20, metavar="N", help="steps before profiling (default 20)")
    add_threads_argument(parser)
    parser.add_argument("--repeats", type=int, default=2, metavar="R",
                        help="plain and profiled runs, alternating (medians; default 2)")
    add_set_argument(parser)
    parser.add_argument("-o", "--out", metavar="DIR",
                        help="write a result folder: profile.csv (kernels, tasks, host phases, the rest of the device "
                             "time and the profiler's own cost per kernel), profile.json, "
                             "meta.json (command, machine, versions) and profile.png (default: only print)")
    parser.add_argument("--plot", metavar="FILE", help="also draw the stacked-bar plot to FILE")
    parser.add_argument("--json", action="store_true", help="print one JSON object: kernels, host, overhead")


def run(args):
    from gebt.config import load_config
    from gebt.errors import GebtError
    from gebt.experiments.profiling import plot, profile

    load_config(args.config, args.set)  # check the config and overrides here, not in a worker
    if args.steps < 1 or args.warmup < 0:
        raise GebtError("--steps must be >= 1 and --warmup >= 0")
    res = profile(args.config, args.set, args.steps, args.warmup, args.threads, args.repeats)
    written = []
    if args.out:
        rows = [{"kind": kind, "name": r["name"], "seconds_per_step": r["seconds_per_step"]}
                for kind in ("kernels", "tasks", "host") for r in res[kind]]
        rows.append({"kind": "device", "name": "other", "seconds_per_step": res["device_other_seconds_per_step"]})
        rows += [{"kind": "profiler", "name": r["name"], "seconds_per_step": r["seconds_per_step"]}
                 for r in res["profiler"]["kernels"]]
        written += write_result_folder(args.out, "profile", rows, ["kind", "name", "seconds_per_step"],
                                       lambda path: plot(res, path), args.config, args.set,
                                       extra_files={"profile.json": res}, steps=args.steps, warmup=args.warmup,
                                       repeats=args.repeats)
    if args.plot:
        plot(res, args.plot)
        written.append(args.plot)
    if args.json:
        print_json(res)
        return 0
    ms = 1e3
    prof = res["profiler"]
    print(f"{res['agents']:,} agents, {res['steps']} steps after {args.warmup} warm-up steps: "
          f"{res['seconds_per_step_unprofiled'] * ms:.3f} ms a step unprofiled "
          f"({res['seconds_per_step'] * ms:.3f} ms profiled: the profiler costs {prof['seconds_per_step'] * ms:+.3f} ms, "
          f"{100 * res['overhead']:+.1f} %, {prof['records_per_step']:.1f} task records a step; subtracted below)")
    print(f"{'kernel (grouped by Python name)':<44}{'ms/step':>10}{'profiler':>10}")
    own = {r["name"]: r["seconds_per_step"] for r in prof["kernels"]}
    for r in res["kernels"]:
        print(f"  {r['name']:<42}{r['seconds_per_step'] * ms:>10.3f}{own.get(r['name'], 0.0) * ms:>10.3f}")
    print(f"{'  tasks of the kernels':<44}")
    for r in res["tasks"][:12]:
        print(f"    {r['name']:<40}{r['seconds_per_step'] * ms:>10.3f}")
    print(f"  {'device other (launches, Python)':<42}{res['device_other_seconds_per_step'] * ms:>10.3f}")
    print(f"{'host phase (unprofiled runs)':<44}{'ms/step':>10}")
    for r in res["host"]:
        print(f"  {r['name']:<42}{r['seconds_per_step'] * ms:>10.3f}")
    for path in written:
        print(f"wrote {path}")
    return 0
