"""``gebt map``: genomes to phenotypes and trees, one JSON object per genome per line."""

import json

from gebt.ge.genome_io import parse_genome, read_genomes
from gebt.ge.grammar import load_grammar
from gebt.ge.mapper import DEFAULT_MAX_DEPTH, DEFAULT_MAX_WRAPS, Mapper

NAME = "map"
HELP = "map genomes to behaviour trees with PonyGE2's linear mapper"


def add_arguments(p):
    p.add_argument("--grammar", required=True, metavar="NAME_OR_PATH", help="bt, sf, ct, nm, ppa_foraging or a BNF file")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--genome", metavar="CSV", help="one genome, e.g. 3,14,15")
    src.add_argument("--genomes", metavar="FILE_OR_-", help="a file (or - for stdin), one genome a line")
    p.add_argument("--max-depth", type=int, default=DEFAULT_MAX_DEPTH, help="derivation depth limit (0: none)")
    p.add_argument("--max-wraps", type=int, default=DEFAULT_MAX_WRAPS, help="genome wraps allowed")


def run(args):
    from gebt.errors import GebtError

    if args.max_depth < 0 or args.max_wraps < 0:
        raise GebtError("--max-depth and --max-wraps must be >= 0")
    grammar = load_grammar(args.grammar)
    genomes = [parse_genome(args.genome)] if args.genome is not None else read_genomes(args.genomes)
    if not genomes:
        return 0
    batch = Mapper(grammar, args.max_depth, args.max_wraps).map_batch(genomes)
    for i in range(len(batch)):
        print(json.dumps(batch.result(i).to_json()))
    return 0
