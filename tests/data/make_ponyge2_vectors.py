"""Regenerate the PonyGE2 mapping test vectors (tests/data/ponyge2_map_*.json) with PonyGE2 itself.

    python tests/data/make_ponyge2_vectors.py --ponyge2 /path/to/PonyGE2/src --out tests/data

PonyGE2 (GPL) is not part of this project: this script only imports it from the path given,
and the vectors record which commit produced them. Every genome is mapped by PonyGE2's
``algorithm.mapper.map_ind_from_genome`` over a ``representation.grammar.Grammar`` read from
the project's shipped grammar files, with PonyGE2's global ``params`` set for each file.
``phenotype`` is PonyGE2's string as it returned it; ``tree`` is that phenotype parsed by the
project's ``gebt.ge.phenotype.parse_phenotype`` (the canonical form of docs/MODEL.md §1), so the
vectors test the project's mapper against PonyGE2 and its parser on PonyGE2's output.

The genomes of a file that already exists are read back from it, so regenerating changes
nothing but what PonyGE2 computes. The wrap files are made from a fixed seed when absent:
short random genomes, picked by what PonyGE2 did with them (see ``_wrap_case``).
"""

import argparse
import contextlib
import io
import json
import pathlib
import random
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
GRAMMARS = ROOT / "gebt" / "grammars"
FUNCTIONS = ["representation.grammar.Grammar", "algorithm.mapper.map_ind_from_genome"]

# name -> (grammar, MAX_TREE_DEPTH, MAX_WRAPS); the genomes of the first six come from the files.
FILES = {
    "ponyge2_map_bt": ("bt", 10, 0),
    "ponyge2_map_bt_depth17": ("bt", 17, 0),
    "ponyge2_map_sf": ("sf", 10, 0),
    "ponyge2_map_ct": ("ct", 10, 0),
    "ponyge2_map_nm": ("nm", 10, 0),
    "ponyge2_map_bt_wraps1": ("bt", 10, 1),
    "ponyge2_map_bt_wraps3": ("bt", 10, 3),
}

# How many genomes of each case a new wrap file gets, in the order the cases are tried (the
# second only where more than one wrap is allowed).
WRAP_QUOTAS = {
    "fits within the passes PonyGE2 allows but is invalid: a wrap is counted per terminal popped at the genome's end": 3,
    "wraps more than once, valid": 3,
    "valid only because of wrapping": 8,
    "wraps and is still invalid": 6,
    "does not wrap: uses exactly all its codons": 1,
    "does not wrap, valid": 4,
    "does not wrap, too deep": 1,
}
CODON_SIZE = 2000  # the 2019 code's codon range; PonyGE2 uses it only to initialise genomes


class PonyGE2:
    """PonyGE2 imported from ``src`` and driven through its global ``params``."""

    def __init__(self, src):
        src = pathlib.Path(src).resolve()
        if not (src / "algorithm" / "mapper.py").is_file():
            sys.exit(f"{src}: not PonyGE2's src folder (no algorithm/mapper.py)")
        sys.path.insert(0, str(src))
        from algorithm.mapper import map_ind_from_genome
        from algorithm.parameters import params
        from representation.grammar import Grammar

        self.params, self._grammar, self._map = params, Grammar, map_ind_from_genome
        self.commit = _git(src, "rev-parse", "HEAD")
        if _git(src, "status", "--porcelain", "--untracked-files=no"):
            sys.exit(f"{src}: PonyGE2's work tree has local changes; vectors must come from a clean commit")
        self._grammars = {}

    def use(self, grammar, max_tree_depth, max_wraps):
        """Set every param map_ind_from_genome reads (params is global: all of them, each time)."""
        self.params["CODON_SIZE"] = CODON_SIZE
        if grammar not in self._grammars:
            # Grammar() prints warnings (unit productions) on stdout; keep stdout for the summary.
            with contextlib.redirect_stdout(io.StringIO()) as out:
                self._grammars[grammar] = self._grammar(str(GRAMMARS / f"{grammar}.bnf"))
            sys.stderr.write(out.getvalue())
        self.params.update(BNF_GRAMMAR=self._grammars[grammar], MAX_TREE_DEPTH=max_tree_depth,
                           MAX_WRAPS=max_wraps, GENOME_OPERATIONS=True)

    def map(self, genome):
        """(phenotype, invalid, used_codons, depth, nodes) as map_ind_from_genome returns them."""
        phenotype, _, _, nodes, invalid, depth, used = self._map(list(genome))
        return phenotype, bool(invalid), int(used), int(depth), int(nodes)

    def params_used(self):
        return {k: self.params[k] for k in ("MAX_TREE_DEPTH", "MAX_WRAPS", "CODON_SIZE", "GENOME_OPERATIONS")}


def _git(path, *args):
    return subprocess.run(["git", "-C", str(path), *args], check=True, capture_output=True, text=True).stdout.strip()


def _vector(pony, genome):
    from gebt.ge.phenotype import parse_phenotype

    phenotype, invalid, used, depth, nodes = pony.map(genome)
    v = {"genome": list(genome), "invalid": invalid, "used_codons": used, "depth": depth, "nodes": nodes,
         "phenotype": phenotype}
    if not invalid:
        v["tree"] = parse_phenotype(phenotype)
    return v


def _wrap_case(pony, genome, grammar, max_tree_depth, max_wraps):
    """Which of WRAP_QUOTAS's cases a genome is, judged by PonyGE2 alone (None: none)."""
    n = len(genome)
    pony.use(grammar, max_tree_depth, max_wraps)
    _, invalid, used, _, _ = pony.map(genome)
    pony.use(grammar, max_tree_depth, 0)
    _, invalid_unwrapped, _, _, _ = pony.map(genome)
    pony.use(grammar, max_tree_depth, 50)
    _, invalid_roomy, used_roomy, _, _ = pony.map(genome)
    cases = list(WRAP_QUOTAS)
    if invalid and not invalid_roomy and used_roomy <= n * (max_wraps + 1):
        return cases[0]
    if not invalid and used > 2 * n and max_wraps > 1:
        return cases[1]
    if not invalid and invalid_unwrapped:
        return cases[2]
    if invalid and used > n:
        return cases[3]
    if not invalid and used == n:
        return cases[4]
    if not invalid and used < n:
        return cases[5]
    if invalid and used < n:
        return cases[6]
    return None


def _wrap_genomes(pony, grammar, max_tree_depth, max_wraps, seed):
    """Genomes for a new wrap file: short random ones, filling WRAP_QUOTAS in a fixed order."""
    rnd = random.Random(seed)
    quotas = dict(WRAP_QUOTAS)
    if max_wraps < 2:
        del quotas["wraps more than once, valid"]
    picked = {case: [] for case in quotas}
    for _ in range(200000):
        if all(len(picked[c]) >= q for c, q in quotas.items()):
            break
        genome = [rnd.randrange(CODON_SIZE + 1) for _ in range(rnd.randrange(1, 13))]
        case = _wrap_case(pony, genome, grammar, max_tree_depth, max_wraps)
        if case in picked and len(picked[case]) < quotas[case]:
            picked[case].append(genome)
    missing = {c: q - len(picked[c]) for c, q in quotas.items() if len(picked[c]) < q}
    if missing:
        sys.exit(f"seed {seed}: found too few genomes for {missing}")
    return [g for case in quotas for g in picked[case]]


def make(pony, name, out):
    grammar, max_tree_depth, max_wraps = FILES[name]
    path = out / f"{name}.json"
    wraps = max_wraps > 0
    if path.is_file():
        genomes = [v["genome"] for v in json.loads(path.read_text())["vectors"]]
    elif wraps:
        genomes = _wrap_genomes(pony, grammar, max_tree_depth, max_wraps, seed=1000 + max_wraps)
    else:
        sys.exit(f"{path}: missing; its genomes are read from it")
    vectors = []
    for genome in genomes:
        if wraps:
            case = _wrap_case(pony, genome, grammar, max_tree_depth, max_wraps)
        pony.use(grammar, max_tree_depth, max_wraps)
        v = _vector(pony, genome)
        if wraps:
            v["case"] = case
        vectors.append(v)
    doc = {
        "grammar": grammar,
        "mapper": f"PonyGE2 {pony.commit[:7]} map_ind_from_genome (every non-terminal consumes a codon, "
                  f"codon % choices, depth-first leftmost, {f'up to {max_wraps} wraps' if wraps else 'no wraps'})",
        "max_tree_depth": max_tree_depth,
        "max_wraps": max_wraps,
        "ponyge2_commit": pony.commit,
        "ponyge2_functions": FUNCTIONS,
        "ponyge2_params": pony.params_used(),
        "generated_by": "python tests/data/make_ponyge2_vectors.py --ponyge2 PonyGE2/src --out tests/data",
        "fields": "phenotype, invalid, used_codons, depth, nodes: map_ind_from_genome's return values, also "
                  "for invalid genomes (PonyGE2's mapper() would set those to NaN); tree: the phenotype "
                  "parsed by gebt.ge.phenotype.parse_phenotype",
        "vectors": vectors,
    }
    path.write_text(json.dumps(doc, indent=1))
    print(f"{path}: {len(vectors)} vectors, {sum(v['invalid'] for v in vectors)} invalid")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ponyge2", required=True, help="PonyGE2's src folder (a git work tree)")
    ap.add_argument("--out", default=str(ROOT / "tests" / "data"), help="where the vector files are")
    ap.add_argument("files", nargs="*", metavar="NAME", help=f"only these of {', '.join(FILES)} (default: all)")
    args = ap.parse_args(argv)
    unknown = sorted(set(args.files) - set(FILES))
    if unknown:
        ap.error(f"unknown vector files: {', '.join(unknown)}")
    sys.path.insert(0, str(ROOT))
    pony = PonyGE2(args.ponyge2)
    for name in args.files or FILES:
        make(pony, name, pathlib.Path(args.out))


if __name__ == "__main__":
    main()
