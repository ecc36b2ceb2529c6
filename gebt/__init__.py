"""gebt: GEESE-BT, evolving swarm behaviour trees with grammatical evolution.

The host side: grammar, mapper, GE operators, BT compiler, world setup, the GEESE loop,
experiments and the command line. Device code lives in the ``kernels`` package.
"""

__version__ = "0.1.0"
