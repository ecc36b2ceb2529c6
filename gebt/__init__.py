"""gebt: GEESE-BT, evolving swarm behaviour trees with grammatical evolution.

The host side, by concern: ``gebt.ge`` (grammars, mapper, GE operators), ``gebt.bt`` (the
tree model, compiler, program store), ``gebt.sim`` (worlds, test runs, replay recording),
``gebt.evolution`` (the GEESE loop), ``gebt.experiments`` (the protocol, batches, cost
studies) and ``gebt.cli``. Device code is ``gebt.kernels`` (the folder kernels/), the
analysis of result folders ``gebt.analysis`` (analysis/); docs/ARCHITECTURE.md has the
layers and tests/test_layering.py keeps them.
"""

__version__ = "0.1.0"
