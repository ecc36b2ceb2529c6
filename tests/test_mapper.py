import json
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import DATA
from hypothesis import given, settings
from hypothesis import strategies as st

from gebt.ge.grammar import load_grammar, parse_grammar
from gebt.ge.mapper import Mapper, map_batch, map_genome, render

VECTOR_FILES = sorted(DATA.glob("ponyge2_map_*.json"))


def _vectors():
    for path in VECTOR_FILES:
        doc = json.loads(path.read_text())
        for i, v in enumerate(doc["vectors"]):
            yield pytest.param(doc, v, id=f"{path.stem}-{i}")


def _check(result, v):
    # The vectors keep PonyGE2's counts for invalid genomes too, where wrapping shows most.
    assert (result.invalid, result.used_codons, result.depth, result.nodes) == (
        v["invalid"], v["used_codons"], v["depth"], v["nodes"])
    assert result.phenotype == v["phenotype"]
    if not v["invalid"]:
        assert result.tree == v["tree"]


def test_vector_files_are_present():
    assert {p.stem for p in VECTOR_FILES} >= {f"ponyge2_map_{g}" for g in
                                              ("bt", "sf", "ct", "nm", "bt_depth17", "bt_wraps1", "bt_wraps3")}


@pytest.mark.parametrize("path", VECTOR_FILES, ids=lambda p: p.stem)
def test_vector_files_say_which_ponyge2_made_them(path):
    doc = json.loads(path.read_text())
    assert re.fullmatch(r"[0-9a-f]{40}", doc["ponyge2_commit"])
    assert doc["ponyge2_functions"] == ["representation.grammar.Grammar", "algorithm.mapper.map_ind_from_genome"]
    assert (doc["ponyge2_params"]["MAX_TREE_DEPTH"], doc["ponyge2_params"]["MAX_WRAPS"]) == (
        doc["max_tree_depth"], doc["max_wraps"])
    for v in doc["vectors"]:
        assert (v["phenotype"] is None) == v["invalid"]


@pytest.mark.parametrize("wraps", [1, 3])
def test_wrap_vectors_cover_wrapping(wraps):
    # Judged on PonyGE2's numbers in the file, not on gebt's mapper: the file must exercise
    # wrapping, or the vector tests above would pass with wrapping broken.
    doc = json.loads((DATA / f"ponyge2_map_bt_wraps{wraps}.json").read_text())
    assert doc["max_wraps"] == wraps
    vs = doc["vectors"]
    wrapped = [v for v in vs if v["used_codons"] > len(v["genome"])]
    assert len(wrapped) >= 12
    assert sum(not v["invalid"] for v in wrapped) >= 6 and sum(v["invalid"] for v in wrapped) >= 4
    assert sum(not v["invalid"] and v["used_codons"] <= len(v["genome"]) for v in vs) >= 3
    if wraps > 1:
        assert any(not v["invalid"] and v["used_codons"] > 2 * len(v["genome"]) for v in vs)
    # PonyGE2 counts a wrap for each terminal it pops while at the genome's end, so some
    # genomes are invalid although they would fit in max_wraps + 1 passes (the generator
    # found these with PonyGE2 at 50 wraps; gebt must agree on both counts).
    quirk = [v for v in vs if v["case"].startswith("fits within the passes")]
    assert len(quirk) >= 3
    for v in quirk:
        assert v["invalid"]
        roomy = map_genome("bt", v["genome"], doc["max_tree_depth"], 50)
        assert not roomy.invalid and roomy.used_codons <= len(v["genome"]) * (wraps + 1)


@pytest.mark.parametrize("wraps", [1, 3])
def test_wrap_vectors_need_wrapping(wraps):
    # The valid genomes that wrapped are invalid without wrapping: the wraps limit is honoured.
    doc = json.loads((DATA / f"ponyge2_map_bt_wraps{wraps}.json").read_text())
    wrapped = [v for v in doc["vectors"] if not v["invalid"] and v["used_codons"] > len(v["genome"])]
    assert wrapped
    for v in wrapped:
        assert map_genome("bt", v["genome"], doc["max_tree_depth"], 0).invalid
        assert map_batch("bt", [v["genome"]], max_depth=doc["max_tree_depth"], max_wraps=0).invalid[0]
        if wraps > 1 and v["used_codons"] > 2 * len(v["genome"]):
            assert map_genome("bt", v["genome"], doc["max_tree_depth"], 1).invalid


def test_vector_generator_refuses_a_folder_that_is_not_ponyge2(tmp_path):
    r = subprocess.run([sys.executable, str(DATA / "make_ponyge2_vectors.py"), "--ponyge2", str(tmp_path),
                        "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 1 and "not PonyGE2's src folder" in r.stderr


@pytest.mark.parametrize("doc, vector", list(_vectors()))
def test_ponyge2_vector_single(doc, vector):
    _check(map_genome(doc["grammar"], vector["genome"], doc["max_tree_depth"], doc["max_wraps"]), vector)


@pytest.mark.parametrize("path", VECTOR_FILES, ids=lambda p: p.stem)
def test_ponyge2_vectors_batched(path):
    doc = json.loads(path.read_text())
    genomes = [v["genome"] for v in doc["vectors"]]
    batch = map_batch(doc["grammar"], genomes, max_depth=doc["max_tree_depth"], max_wraps=doc["max_wraps"])
    for i, v in enumerate(doc["vectors"]):
        _check(batch.result(i), v)
    # And as one padded 2-D array with lengths, through the cached mapper twice.
    width = max(len(g) for g in genomes)
    arr = np.zeros((len(genomes), width), np.int64)
    for i, g in enumerate(genomes):
        arr[i, : len(g)] = g
    mapper = Mapper(doc["grammar"], doc["max_tree_depth"], doc["max_wraps"])
    for _ in range(2):
        again = mapper.map_batch(arr, [len(g) for g in genomes])
        for i, v in enumerate(doc["vectors"]):
            _check(again.result(i), v)
    assert mapper.cache.hits == len(genomes)


def test_running_out_of_codons_reads_one_wrapped_codon():
    # Hand trace of PonyGE2's loop for genome [0] with max_wraps=0: <s> reads codon 0;
    # next iteration used % 1 == 0 with <cf> unexpanded, so wraps -1 -> 0 and <cf> still
    # reads genome[0]; then wraps < 0 fails and the genome is invalid with 2 codons used.
    r = map_genome("bt", [0])
    assert r.invalid and r.used_codons == 2
    assert map_batch("bt", [[0]]).used_codons[0] == 2


def test_depth_limit_quirk_of_the_last_symbol():
    # PonyGE2 checks the depth before popping the next symbol, so a too-deep terminal that
    # is the very last symbol does not make the genome invalid; any symbol after it does.
    last = parse_grammar("<s> ::= <a>\n<a> ::= x\n")
    r = map_genome(last, [0, 0], max_depth=2)
    assert (r.invalid, r.depth, r.phenotype) == (False, 3, "x")
    more = parse_grammar("<s> ::= <a>y\n<a> ::= x\n")
    r2 = map_genome(more, [0, 0], max_depth=2)
    assert r2.invalid and r2.depth == 3
    for g, expect in ((last, False), (more, True)):
        assert bool(map_batch(g, [[0, 0]], max_depth=2).invalid[0]) is expect


def test_empty_genome_is_invalid():
    assert map_genome("bt", []).invalid
    assert map_batch("bt", [[]]).invalid[0]


def test_render_and_tree_agree():
    r = map_genome("bt", [0, 0, 0, 0, 1, 6, 0, 0, 0])
    assert not r.invalid
    assert render("bt", r.derivation) == r.phenotype
    assert r.tree["type"] == "sequence"
    assert r.behaviours == {"IsCarrying", "MoveTowards"}


GRAMMARS = {name: load_grammar(name) for name in ("bt", "sf", "ct", "nm")}
GRAMMARS["wrappy"] = parse_grammar("<e> ::= <e>+<e> | x | (<e>) | <v>\n<v> ::= a | GE_RANGE:3\n")

genome_st = st.lists(st.integers(min_value=-(2**62), max_value=2**62), max_size=60)


@settings(max_examples=300, deadline=None)
@given(
    name=st.sampled_from(sorted(GRAMMARS)),
    genome=st.lists(st.integers(), max_size=80),
    max_depth=st.sampled_from([0, 4, 10, 17]),
    max_wraps=st.sampled_from([0, 1, 3]),
)
def test_any_integer_genome_maps_or_is_invalid(name, genome, max_depth, max_wraps):
    r = map_genome(GRAMMARS[name], genome, max_depth, max_wraps)
    if r.invalid:
        assert r.tree is None and r.phenotype is None
    else:
        assert isinstance(r.phenotype, str)
        if name != "wrappy":  # the BT grammars always give trees
            assert r.tree is not None and r.tree["type"] in ("sequence", "selector")
        if max_depth:
            assert r.depth <= max_depth + 1
    assert 0 <= r.used_codons <= len(genome) * (max_wraps + 1) + 1
    b = map_batch(GRAMMARS[name], [genome], max_depth=max_depth, max_wraps=max_wraps).result(0)
    assert (b.invalid, b.used_codons, b.depth, b.nodes, b.phenotype, b.tree) == (
        r.invalid, r.used_codons, r.depth, r.nodes, r.phenotype, r.tree)


@settings(max_examples=60, deadline=None)
@given(
    name=st.sampled_from(sorted(GRAMMARS)),
    genomes=st.lists(genome_st, min_size=1, max_size=25),
    max_depth=st.sampled_from([0, 3, 10]),
    max_wraps=st.sampled_from([0, 2]),
)
def test_batched_equals_single(name, genomes, max_depth, max_wraps):
    g = GRAMMARS[name]
    batch = map_batch(g, genomes, max_depth=max_depth, max_wraps=max_wraps)
    cached = Mapper(g, max_depth, max_wraps).map_batch(genomes)
    for i, genome in enumerate(genomes):
        r = map_genome(g, genome, max_depth, max_wraps)
        for res in (batch.result(i), cached.result(i)):
            assert (res.invalid, res.used_codons, res.depth, res.nodes, res.phenotype, res.tree) == (
                r.invalid, r.used_codons, r.depth, r.nodes, r.phenotype, r.tree)
        if not r.invalid:
            assert batch.derivation(i) == r.derivation


def test_large_random_batch_equals_single():
    rng = np.random.default_rng(7)
    codons = rng.integers(0, 1001, size=(3000, 40))
    lengths = rng.integers(1, 41, size=3000)
    batch = map_batch("bt", codons, lengths)
    for i in range(0, 3000, 7):
        r = map_genome("bt", codons[i, : lengths[i]])
        assert (batch.invalid[i], batch.used_codons[i], batch.depth[i], batch.nodes[i]) == (
            r.invalid, r.used_codons, r.depth, r.nodes)
    div = batch.diversity()
    assert np.all(div[batch.invalid] == 0) and np.all((div >= 0) & (div <= 1))


def test_cache_survives_generations_and_never_lies():
    rng = np.random.default_rng(3)
    mapper = Mapper("bt", cache_size=64)  # tiny: forces clears
    pool = rng.integers(0, 1001, size=(40, 30))
    for _ in range(8):
        pick = rng.integers(0, 40, size=20)
        got = mapper.map_batch(pool[pick])
        ref = map_batch("bt", pool[pick])
        assert np.array_equal(got.invalid, ref.invalid)
        assert np.array_equal(got.used_codons, ref.used_codons)
        assert np.array_equal(got.derivations[:, : ref.derivations.shape[1]], ref.derivations)
    assert mapper.cache.hits > 0


def test_a_length_beyond_the_codon_array_is_refused():
    # The compiled loop reads codons[i, :lengths[i]]: a longer length would read past the row.
    with pytest.raises(ValueError, match="exceeds the codon array's width"):
        map_batch("bt", np.zeros((2, 5), np.int64), np.array([5, 6]))
    genome = [3, 1, 4, 1, 5]
    ok = map_batch("bt", np.array([genome]), np.array([5]))
    assert ok.used_codons[0] == map_genome("bt", genome).used_codons
