"""``gebt simulate CONFIG --bt (FILE.json | handcoded)``: fixed-tree test runs."""


from gebt.cli.commands import add_set_argument, add_threads_argument, print_json

NAME = "simulate"
HELP = "run fixed-tree test runs of a task world (hand-coded baseline or a tree file)"


def add_arguments(parser):
    parser.add_argument("config", metavar="CONFIG", help="YAML config file")
    parser.add_argument("--bt", required=True, metavar="FILE.json|FILE.xml|handcoded",
                        help="the tree every agent runs: a canonical JSON tree file, a BehaviorTree.CPP v4 XML file, "
                             "- for JSON on standard input, or 'handcoded' for the task's")
    parser.add_argument("--runs", type=int, metavar="R", help="test runs (default: test.runs)")
    parser.add_argument("--steps", type=int, metavar="S", help="steps per run (default: test.steps)")
    parser.add_argument("--seed", type=int, metavar="X", help="master seed (default: seed)")
    add_threads_argument(parser)
    add_set_argument(parser)
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object: runs (final_score, scores per run) and steps_per_s")


def run(args):
    from gebt.cli.commands.evolve import note_preset_shadows
    from gebt.config import load_config
    from gebt.sim.simulate import load_tree, simulate, summary

    overrides = list(args.set)
    # The command-line options are overrides too, so they get the schema's checks.
    for key, value in (("test.runs", args.runs), ("test.steps", args.steps), ("seed", args.seed), ("threads", args.threads)):
        if value is not None:
            overrides.append(f"{key}={value}")
    cfg = load_config(args.config, overrides)
    note_preset_shadows(args.config, overrides)
    tree = load_tree(args.bt, cfg.task)
    if args.bt == "handcoded":
        from gebt.experiments.protocol import handcoded_test_config

        cfg = handcoded_test_config(cfg)  # compat.handcoded_world_2019: the 2019 script's world
    result = simulate(cfg, tree)
    if args.json:
        print_json(result)
        return 0
    every = cfg.record_every
    print(f"{cfg.task}: {len(result['runs'])} runs x {cfg.test.steps} steps, {cfg.agents_in_test()} agents per tile, tree {args.bt}")
    for i, r in enumerate(result["runs"]):
        tail = ", ".join(f"{v:.0f}" for v in r["scores"][-5:])
        print(f"  run {i:3d}: final {r['final_score']:6.2f} %   (last records, every {every} steps: {tail})")
    med, q1, q3 = summary(result)
    print(f"final score: median {med:.2f} %, IQR {q1:.2f}-{q3:.2f} %; {result['steps_per_s']:.1f} steps/s")
    return 0
