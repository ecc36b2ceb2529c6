"""Device code (``gebt.kernels``): Taichi fields, kernels, behaviour functions and the BT interpreter.

Imports nothing else of ``gebt`` (tests/test_layering.py). Modules here must not use
``from __future__ import annotations`` (it breaks Taichi kernel signatures) and must not
allocate fields at import time.
"""
