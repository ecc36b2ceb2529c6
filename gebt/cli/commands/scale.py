"""``gebt scale CONFIG --agents 1e3,1e4,...``: cost against swarm size, both phases."""


from gebt.cli.commands import (
    add_agents_argument,
    add_set_argument,
    add_threads_argument,
    agents_of,
    print_json,
    write_result_folder,
)

NAME = "scale"
HELP = "measure how steps/s, memory and compile time grow with the swarm (arenas or one large world)"


def add_arguments(parser):
    parser.add_argument("config", metavar="CONFIG", help="YAML config file")
    add_agents_argument(parser, (1_000, 10_000, 100_000, 1_000_000), "swarm sizes (default 1e3,1e4,1e5,1e6)")
    parser.add_argument("--mode", choices=("arenas", "world"), default="arenas",
                        help="grow by independent arenas or as one large world of tiles")
    parser.add_argument("--phase", choices=("both", "evolve", "test"), default="both")
    add_threads_argument(parser)
    add_set_argument(parser)
    parser.add_argument("-o", "--out", metavar="DIR",
                        help="write a result folder: scale.csv, meta.json (command, machine, versions) and "
                             "scale.png (default: write nothing, only print)")
    parser.add_argument("--plot", metavar="FILE", help="also draw the log-log plot to FILE")
    parser.add_argument("--json", action="store_true", help="print one JSON list of points")


def run(args):
    from gebt.config import load_config
    from gebt.experiments.scaling import fitted_slope, plot, scale

    load_config(args.config, args.set)
    sizes = agents_of(args)
    phases = ("evolve", "test") if args.phase == "both" else (args.phase,)

    def show(r):
        if not args.json:
            print(f"{r['phase']:>7} {r['agents']:>11,} {r['steps_per_s']:>10.1f} {r['agent_steps_per_s']:>14,.0f} "
                  f"{r['peak_bytes'] / 2**30:>9.2f} {r['bytes_per_agent']:>9.0f} {r['compile_s']:>8.2f} "
                  f"{r['step_over_memcopy']:>9.1f}", flush=True)

    if not args.json:
        print(f"{'phase':>7} {'agents':>11} {'steps/s':>10} {'agent-steps/s':>14} {'peak GiB':>9} "
              f"{'B/agent':>9} {'compile':>8} {'x memcpy':>9}")
    rows = scale(args.config, args.set, sizes, args.mode, phases, args.threads, progress=show)
    written = []
    if args.out:
        fields = list(dict.fromkeys(k for r in rows for k in r))
        written += write_result_folder(args.out, "scale", rows, fields, lambda path: plot(rows, path), args.config,
                                       args.set, mode=args.mode, phases=list(phases))
    if args.plot:
        plot(rows, args.plot)
        written.append(args.plot)
    if args.json:
        print_json(rows)
        return 0
    for phase in phases:
        s = fitted_slope(rows, phase)
        if s is not None:
            print(f"{phase}: fitted log-log slope of time per step, 1e4 to 1e6 agents: {s:.3f} (target <= 1.1)")
    for path in written:
        print(f"wrote {path}")
    return 0
