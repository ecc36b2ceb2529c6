"""``gebt grammar``: what a grammar holds (rules, recursion, minimum depths, behaviours, and the most
actions a tree can hold within each depth limit)."""

import json

from gebt.ge.grammar import load_grammar

NAME = "grammar"
HELP = "load and analyse a grammar (shipped name or BNF file)"


def add_arguments(p):
    p.add_argument("grammar", metavar="NAME_OR_PATH", help="bt, sf, ct, nm, ppa_foraging or a BNF file")
    p.add_argument("--json", action="store_true", help="print the analysis as JSON")


def run(args):
    info = load_grammar(args.grammar).analysis()
    if args.json:
        print(json.dumps(info, indent=1))
        return 0
    print(f"grammar {info['name']} ({info['source']}), start {info['start']}, "
          f"minimum derivation depth {info['min_start_depth']}")
    print(f"{'rule':<16}{'alternatives':>13}{'min depth':>11}  flags")
    for name, r in info["rules"].items():
        flags = ", ".join(f for f, on in (("recursive", r["recursive"]), ("unreachable", not r["reachable"])) if on)
        print(f"{name:<16}{r['alternatives']:>13}{r['min_depth']:>11}  {flags}")
    print(f"recursive rules: {', '.join(info['recursive']) or 'none'}")
    print(f"behaviours ({len(info['behaviours'])}): {', '.join(info['behaviours'])}")
    most = ", ".join(f"{d}: {n}" for d, n in info["most_actions"].items() if n >= 0)
    print(f"most actions a tree holds, by max_depth (ge.max_depth; the mapper rejects deeper trees, but for their last leaf): {most}")
    for w in info["warnings"]:
        print(f"warning: {w}")
    return 0
