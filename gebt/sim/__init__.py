"""The simulator on the host: worlds built from a config and stepped on the device, fixed-tree
test runs, and replay recording.

Importing any of it sets Taichi's environment first (:mod:`gebt.sim.runtime`: no banner on
stdout), before a module here imports taichi.
"""

from gebt.sim import runtime  # noqa: F401 - for its environment, before any taichi import
