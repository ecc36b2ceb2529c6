"""``gebt evolve CONFIG``: evolution, behaviour sampling and the test phase."""


import numpy as np

from gebt.cli.commands import add_set_argument, add_threads_argument, print_json

NAME = "evolve"
HELP = "evolve a swarm with GEESE, sample its behaviours and test them against the hand-coded tree"


def add_arguments(parser):
    parser.add_argument("config", metavar="CONFIG", help="YAML config file")
    parser.add_argument("--steps", type=int, metavar="S", help="evolution steps (default: evolution.steps)")
    parser.add_argument("--seed", type=int, metavar="X", help="master seed (default: seed)")
    parser.add_argument("--arenas", type=int, metavar="A", help="independent evolutions stepped together (default: arenas)")
    add_threads_argument(parser)
    add_set_argument(parser)
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object: history, sampled (trees) and test (evolved, handcoded)")


def overrides_from(args, keys):
    out = list(getattr(args, "set", []) or [])
    for key, attr in keys:
        value = getattr(args, attr, None)
        if value is not None:
            out.append(f"{key}={value}")
    return out


def note_preset_shadows(path, overrides):
    """Tell the user (on stderr) which keys of the config file replace its preset's values:
    a task config spells out its defaults, so ``--set preset=betr`` on it keeps the file's
    world."""
    import sys

    from gebt.config import preset_shadows

    keys = preset_shadows(path, overrides)
    if keys:
        print(f"gebt: note: {path} sets {', '.join(keys)} to other values than its preset does; the "
              "file's values are used (explicit keys override a preset, docs/CONFIG.md)", file=sys.stderr)


def run(args):
    from gebt.config import load_config
    from gebt.experiments.protocol import run_all

    overrides = overrides_from(
        args, (("evolution.steps", "steps"), ("seed", "seed"), ("arenas", "arenas"), ("threads", "threads")))
    cfg = load_config(args.config, overrides)
    note_preset_shadows(args.config, overrides)
    result = run_all(cfg, progress=not args.json)
    if args.json:
        out = {k: result[k] for k in ("history", "sampled", "test")}
        print_json(out)
        return 0
    last = result["history"][-1]
    t = result["timings"]
    print(f"{cfg.task}: {cfg.evolution.steps} evolution steps, {cfg.arenas} arena(s), preset {cfg.preset}")
    print(f"  evolution: task score {last['task_score']:.1f} %, best fitness {last['best_fitness']:.1f}, "
          f"{last['genetic_steps']} genetic steps, {last['exchanges']} exchanges, "
          f"{last['distinct_phenotypes']} distinct trees alive ({t['evolution_agent_steps_per_s']:,.0f} agent-steps/s)")
    for team in ("evolved", "handcoded"):
        finals = np.array([r["final_score"] for r in result["test"][team]["runs"]])
        q1, med, q3 = np.percentile(finals, [25, 50, 75])
        print(f"  test, {team:9s}: final score median {med:6.2f} %  IQR {q1:.2f}-{q3:.2f} %  ({len(finals)} runs)")
    return 0
