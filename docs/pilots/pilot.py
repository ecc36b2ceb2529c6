"""What the pilots here share: a short foraging evolution under the 2019 triggers, one thread.

A pilot is not a figure of any study: seed 1, 4 arenas of the preset's 50 evolving agents,
``geese2019`` without its minimum generation lifetime, plus the pilot's own keys.
"""

from gebt.config import config_from_dict
from gebt.sim.runtime import init_taichi


def pilot_evolution(*overrides):
    """The pilots' Evolution with ``overrides`` (``key=value`` strings) on top; Taichi on one thread."""
    init_taichi("cpu", 1)
    from gebt.evolution.geese import Evolution

    cfg = config_from_dict({"task": "foraging"}, ["seed=1", "arenas=4", "preset=geese2019",
                                                  "ge.min_generation_steps=0", *overrides])
    return cfg, Evolution(cfg)
