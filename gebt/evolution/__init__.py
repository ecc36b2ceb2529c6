"""GEESE: the swarm's evolution loop, its genetic steps (the paper's and the 2019 code's) and
the genome pool."""
