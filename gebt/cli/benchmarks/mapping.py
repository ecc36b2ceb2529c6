"""``gebt bench mapping``: genomes mapped per second by the batched numpy mapper."""

import statistics
import time

import numpy as np

from gebt.cli.commands import print_json
from gebt.ge.grammar import load_grammar
from gebt.ge.mapper import Mapper, map_batch, map_genome
from gebt.ge.operators import random_genomes, uniform_tree

HELP = "genomes per second of the batched mapper (full grammar, 1e4 and 1e5 random genomes)"


def add_arguments(p):
    p.add_argument("--repeats", type=int, default=5, help="timed repeats per size (median reported)")
    p.add_argument("--length", type=int, default=50, help="codons per random genome")
    p.add_argument("--seed", type=int, default=0)


def _median_rate(fn, count, repeats):
    fn()  # warm-up (allocations, caches)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return count / statistics.median(times)


def measure(repeats=5, length=50, seed=0):
    grammar = load_grammar("bt")
    rng = np.random.default_rng(seed)
    rows = []
    for n in (10_000, 100_000):
        codons, lengths = random_genomes(rng, n, length)
        rate = _median_rate(lambda codons=codons, lengths=lengths: map_batch(grammar, codons, lengths), n, repeats)
        valid = float(np.mean(~map_batch(grammar, codons, lengths).invalid))
        rows.append({"genomes": n, "kind": "random", "genomes_per_s": rate, "valid_fraction": valid})
    # Genomes that map to trees (PonyGE2 uniform_tree initialisation, as evolution starts).
    init, init_len, _ = uniform_tree(rng, grammar, 100_000)
    rate = _median_rate(lambda: map_batch(grammar, init, init_len), len(init), repeats)
    rows.append({"genomes": len(init), "kind": "uniform_tree (all valid)", "genomes_per_s": rate, "valid_fraction": 1.0})
    # The same 1e5 random genomes through the cached mapper: all misses, then all hits.
    codons, lengths = random_genomes(rng, 100_000, length)
    cold = []
    for _ in range(repeats):
        mapper = Mapper(grammar, cache_size=1 << 18)
        t = time.perf_counter()
        mapper.map_batch(codons, lengths)
        cold.append(time.perf_counter() - t)
    hit_rate = _median_rate(lambda: mapper.map_batch(codons, lengths), len(codons), repeats)
    # The reference port of PonyGE2's loop (pure Python, one genome at a time).
    sample = codons[:3000].tolist()
    single = _median_rate(lambda: [map_genome(grammar, g) for g in sample], len(sample), max(1, repeats // 2))
    batch = map_batch(grammar, init[:3000], init_len[:3000])
    render = _median_rate(lambda: [batch.result(i) for i in range(len(batch))], len(batch), max(1, repeats // 2))
    return {
        "genomes_per_s": rows[1]["genomes_per_s"],
        "runs": rows,
        "cached_miss_genomes_per_s": len(codons) / statistics.median(cold),
        "cached_hit_genomes_per_s": hit_rate,
        "single_genome_port_per_s": single,
        "tree_render_per_s": render,
        "repeats": repeats,
        "genome_length": length,
    }


def run(args):
    result = measure(args.repeats, args.length, args.seed)
    if args.json:
        print_json(result)
        return 0
    print(f"batched mapping, full grammar (bt), median of {args.repeats} runs")
    for r in result["runs"]:
        print(f"  {r['genomes']:>7,} {r['kind']:<26} {r['genomes_per_s']:>12,.0f} genomes/s"
              f"  ({100 * r['valid_fraction']:.0f}% valid)")
    print(f"  cached mapper, 1e5 misses      {result['cached_miss_genomes_per_s']:>12,.0f} genomes/s")
    print(f"  cached mapper, 1e5 hits        {result['cached_hit_genomes_per_s']:>12,.0f} genomes/s")
    print(f"  single-genome reference port   {result['single_genome_port_per_s']:>12,.0f} genomes/s")
    print(f"  phenotype + tree rendering     {result['tree_render_per_s']:>12,.0f} trees/s")
    print(f"genomes_per_s (1e5 random): {result['genomes_per_s']:,.0f}  (target >= 500,000)")
    return 0
