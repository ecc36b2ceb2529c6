"""Device code: Taichi fields, kernels, behaviour functions and the BT interpreter.

Never imports ``gebt``. Modules here must not use ``from __future__ import annotations``
(it breaks Taichi kernel signatures) and must not allocate fields at import time.
"""
