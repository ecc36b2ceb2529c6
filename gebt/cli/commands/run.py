"""``gebt run CONFIG [-o DIR]``: the whole protocol into a run folder, with a summary and plots."""

import pathlib
import time

from gebt.cli.commands import add_checkpoint_argument, add_set_argument, add_threads_argument

NAME = "run"
HELP = "run the protocol (evolution, sampling, test, hand-coded baseline) into a run folder"


def add_arguments(parser):
    parser.add_argument("config", metavar="CONFIG", help="YAML config file")
    parser.add_argument("-o", "--out", metavar="DIR", help="run folder (default: results/<config name>-seed<seed>)")
    parser.add_argument("--seed", type=int, metavar="X", help="master seed (default: seed)")
    add_threads_argument(parser)
    add_checkpoint_argument(parser)
    add_set_argument(parser)
    parser.add_argument("--no-plots", action="store_true", help="do not draw the figures")


def run(args):
    from gebt.cli.commands.evolve import note_preset_shadows, overrides_from
    from gebt.config import load_config
    from gebt.errors import GebtError
    from gebt.experiments.protocol import run_protocol
    from gebt.runfolder import is_done

    overrides = overrides_from(args, (("seed", "seed"), ("threads", "threads")))
    cfg = load_config(args.config, overrides)
    note_preset_shadows(args.config, overrides)
    out = pathlib.Path(args.out or f"results/{pathlib.Path(args.config).stem}-seed{cfg.seed}")
    if is_done(out):
        raise GebtError(f"{out} already holds a finished run (remove it or choose another -o)")
    t0 = time.time()
    summary = run_protocol(cfg, out, progress=True, checkpoint_minutes=args.checkpoint_minutes)
    f = summary["final_scores"]
    print(f"run folder: {out}  ({time.time() - t0:.0f} s)")
    print(f"{cfg.task}, preset {cfg.preset}, seed {cfg.seed}: final task score over {f['evolved']['n']} test runs")
    for team in ("evolved", "handcoded"):
        s = f[team]
        print(f"  {team:9s}: median {s['median']:6.2f} %  IQR {s['q1']:.2f}-{s['q3']:.2f} %")
    from gebt.analysis.stats import p_text

    p = f["mann_whitney"]["p"]
    print(f"  Mann-Whitney U (evolved vs hand-coded): U = {f['mann_whitney']['u']}, {p_text(p)}" if p is not None else "")
    if not args.no_plots:
        from gebt.analysis.plots import run_figures

        for path in run_figures(out):
            print(f"plot: {path}")
    return 0
