import numpy as np
import pytest

from gebt.bt.tree import Forest
from gebt.ge import operators as ops
from gebt.ge.derivation import forest_from_batch
from gebt.ge.grammar import parse_grammar
from gebt.ge.mapper import map_batch


@pytest.mark.parametrize("grammar", ["bt", "sf", "ct", "nm", "ppa_foraging", "ppa_nest", "ppa_transport"])
def test_vectorised_trees_equal_the_parsed_phenotypes(grammar):
    rng = np.random.default_rng(17)
    codons, lengths, _ = ops.uniform_tree(rng, grammar, 1500)
    batch = map_batch(grammar, codons, lengths)
    forest, ok = forest_from_batch(batch)
    assert ok.all()
    ref = Forest.from_trees([batch.result(i).tree for i in range(len(batch))])
    for name in Forest.__slots__:
        assert np.array_equal(getattr(forest, name), getattr(ref, name)), name
    forest.validate()


def test_rows_that_are_not_a_tree_are_flagged():
    g = parse_grammar(
        "<s> ::= <t> | Sequence(Explore) Explore | Foo | IsCarrying Food | Explore invert\n"
        "<t> ::= Selector(<t>) | IsCarrying Food invert\n"
    )
    genomes = [[0, 1], [0, 0, 1], [1], [2], [3], [4]]
    batch = map_batch(g, genomes)
    assert not batch.invalid.any()
    forest, ok = forest_from_batch(batch)
    # a leaf root, a selector root, two roots, an unknown word, a leaf, invert on an action
    assert ok.tolist() == [True, True, False, False, True, False]
    assert forest.n_trees == 3 and forest.sizes.tolist() == [1, 2, 1]
    forest.validate()
    for i in np.flatnonzero(~ok):
        assert batch.result(int(i)).tree is None


def test_a_role_follows_its_leaf_and_nothing_else():
    from gebt.kernels import bytecode as bc

    g = parse_grammar(
        "<s> ::= Sequence(IsCarrying Food invert postcondition CanMove constraint Explore)"
        " | Sequence(constraint Explore) | Sequence(CanMove constraint invert Explore)"
        " | Sequence(CanMove constraint constraint Explore) | Selector(IsDropable Hub postcondition)\n"
    )
    batch = map_batch(g, [[0], [1], [2], [3], [4]])
    forest, ok = forest_from_batch(batch)
    # a role without its leaf, invert after a role, two roles: not a tree
    assert ok.tolist() == [True, False, False, False, True]
    P, C = bc.ROLE_POSTCONDITION, bc.ROLE_CONSTRAINT
    assert forest.role.tolist() == [0, P, C, 0, 0, P]
    assert forest.invert.tolist() == [0, 1, 0, 0, 0, 0]
    # The phenotype parser reads them the same way, and refuses the same rows.
    assert Forest.from_trees([batch.result(0).tree, batch.result(4).tree]).role.tolist() == forest.role.tolist()
    assert [batch.result(i).tree is None for i in range(5)] == [False, True, True, True, False]


def test_an_incomplete_derivation_is_refused():
    from gebt.ge.derivation import tokens

    batch = map_batch("bt", np.random.default_rng(3).integers(0, 1001, size=(40, 30)))
    row = int(np.flatnonzero(~batch.invalid & (batch.used_codons > 2))[0])
    whole = tokens(batch.grammar, batch.derivations[[row]], batch.used_codons[[row]])
    assert (whole > 0).sum() > 1
    with pytest.raises(ValueError, match="row 1 is not complete"):
        tokens(batch.grammar, batch.derivations[[row, row]], np.array([batch.used_codons[row], 1]))
