"""``gebt bench replay``: what recording a replay costs the simulation.

A one-arena test world of the task (100 agents at the hub, the hand-coded tree) runs
``--steps`` steps without recording, then the same world with the recording of
``gebt.sim.replay.Recorder`` fused into its step (a frame every ``--every`` steps), in
alternating repetitions; the figures are the medians (both worlds compiled beforehand).
Overhead = recorded / plain - 1. Drawing and encoding the frames come after the run and are
not part of it.
"""

HELP = "the simulation's slowdown while a replay records frames (default frame interval and finer)"


def add_arguments(parser):
    from gebt.sim.replay import DEFAULT_EVERY

    parser.add_argument("--task", choices=("foraging", "transport", "maintenance"), default="foraging")
    parser.add_argument("--every", type=int, nargs="+", default=[DEFAULT_EVERY, 10, 1], metavar="K",
                        help=f"frame intervals to measure (default {DEFAULT_EVERY} 10 1)")
    parser.add_argument("--steps", type=int, default=5000, help="steps per repetition (default 5000)")
    parser.add_argument("--repeats", type=int, default=7, help="repetitions (default 7)")
    parser.add_argument("--threads", type=int, default=0, help="CPU threads (default: all cores)")


def run(args):
    from gebt.cli.commands import print_json
    from gebt.config import default_config
    from gebt.sim.replay import DEFAULT_EVERY, measure_overhead
    from gebt.tasks import handcoded_tree

    cfg = default_config(args.task)
    rows = measure_overhead(cfg, handcoded_tree(args.task), every=args.every, steps=args.steps, repeats=args.repeats,
                            threads=args.threads)
    if args.json:
        print_json(rows)
        return 0
    print(f"replay recording, {args.task} test world ({rows[0]['agents']} agents, {rows[0]['items']} items, one arena), "
          f"{args.steps} steps, median of {args.repeats}")
    print(f"{'every':>6}  {'frames':>6}  {'copies':>6}  {'plain us/step':>13}  {'recorded us/step':>16}  {'overhead':>8}")
    for r in rows:
        mark = "  (default)" if r["every"] == DEFAULT_EVERY else ""
        print(f"{r['every']:>6}  {r['frames']:>6}  {r['copies']:>6}  {r['plain_us_per_step']:>13.1f}  "
              f"{r['recorded_us_per_step']:>16.1f}  {100 * r['overhead']:>7.1f}%{mark}")
    return 0
