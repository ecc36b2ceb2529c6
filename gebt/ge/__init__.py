"""Grammatical evolution: PonyGE2 grammars, the genotype-to-phenotype mapper, GE operators,
the phenotype language and derivations to behaviour trees."""
