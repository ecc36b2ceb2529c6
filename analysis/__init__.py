"""Plots, statistics and reports that read result folders (``gebt.analysis``); never the
simulator's state: nothing here imports ``gebt.sim``, ``gebt.evolution`` or ``gebt.kernels``
(tests/test_layering.py). Replays come recorded (``gebt.sim.replay``) and are only drawn here."""
