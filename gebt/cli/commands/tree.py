"""``gebt tree (FILE.json | --grammar G --genome CSV) --format ...``: view and export a tree."""

import json
import sys

from gebt.errors import GebtError

NAME = "tree"
HELP = "show or export a behaviour tree (ascii, json, dot, svg, png, btcpp) from a JSON file or a genome"

FORMATS = ("ascii", "json", "dot", "svg", "png", "btcpp")


def add_arguments(p):
    p.add_argument("file", nargs="?", metavar="FILE.json|FILE.xml",
                   help="a canonical JSON tree (or a mapper result with a \"tree\"), or BehaviorTree.CPP v4 XML "
                        "(.xml, as exported or saved by Groot2); - for stdin (JSON)")
    p.add_argument("--grammar", metavar="NAME_OR_PATH", help="with --genome: bt, sf, ct, nm, ppa_foraging or a BNF file")
    p.add_argument("--genome", metavar="CSV", help="with --grammar: a genome, e.g. 3,14,15")
    p.add_argument("--max-depth", type=int, default=None, help="derivation depth limit (default: the mapper's, 10)")
    p.add_argument("--max-wraps", type=int, default=None, help="genome wraps allowed (default: the mapper's, 0)")
    p.add_argument("--format", "-f", choices=FORMATS, default="ascii", help="output format (default ascii)")
    p.add_argument("-o", "--out", "--output", dest="output", metavar="FILE",
                   help="write to FILE instead of standard output")


def load_tree(args):
    """The :class:`~gebt.bt.tree.Tree` the arguments name."""
    from gebt.bt.tree import from_phenotype, read_tree_file

    if args.file is not None:
        if args.grammar or args.genome:
            raise GebtError("give either FILE.json or --grammar and --genome, not both")
        return read_tree_file(args.file)
    if not (args.grammar and args.genome):
        raise GebtError("give FILE.json (or a BehaviorTree.CPP FILE.xml), or both --grammar and --genome")
    from gebt.ge.genome_io import parse_genome
    from gebt.ge.grammar import load_grammar
    from gebt.ge.mapper import DEFAULT_MAX_DEPTH, DEFAULT_MAX_WRAPS, map_genome

    max_depth = DEFAULT_MAX_DEPTH if args.max_depth is None else args.max_depth
    max_wraps = DEFAULT_MAX_WRAPS if args.max_wraps is None else args.max_wraps
    if max_depth < 0 or max_wraps < 0:
        raise GebtError("--max-depth and --max-wraps must be >= 0")
    result = map_genome(load_grammar(args.grammar), parse_genome(args.genome), max_depth, max_wraps)
    if result.invalid:
        raise GebtError(f"the genome is invalid under grammar {args.grammar}: it maps to no tree "
                        f"(codons run out or the derivation is deeper than {max_depth})")
    return from_phenotype(result)


def render(tree, fmt):
    """The tree in format ``fmt``: text (str) or, for svg/png, bytes."""
    if fmt == "ascii":
        return tree.to_ascii()
    if fmt == "json":
        return json.dumps(tree.to_json(), indent=2) + "\n"
    if fmt == "dot":
        return tree.to_dot()
    if fmt == "btcpp":
        return tree.to_btcpp_xml()
    if fmt == "svg":
        return tree.to_svg()
    return tree.to_png()


def run(args):
    out = render(load_tree(args), args.format)
    if args.output:
        try:
            mode = "wb" if isinstance(out, bytes) else "w"
            with open(args.output, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as fh:
                fh.write(out)
        except OSError as exc:
            raise GebtError(f"cannot write {args.output}: {exc.strerror}") from None
    elif isinstance(out, bytes):
        if sys.stdout.isatty():
            raise GebtError(f"--format {args.format} is binary: give -o FILE or redirect standard output")
        sys.stdout.flush()
        sys.stdout.buffer.write(out)
    else:
        sys.stdout.write(out)
    return 0
