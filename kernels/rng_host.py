"""The counter-based hash's constants, key purposes and numpy mirror: pure numpy, no Taichi.

:mod:`gebt.kernels.rng` draws on the device (and re-exports everything here); these functions
compute the same hash on the host, vectorised over broadcast numpy arrays. World placement
(``gebt.sim.placement``) uses them without importing Taichi.
"""

import math

import numpy as np

# Purposes (keep distinct; leaf-dependent purposes add the leaf ordinal times PURPOSE_STRIDE).
PURPOSE_PRIORITY = 1  # the per-step claim priority rotation
PURPOSE_CHOICE = 2  # which of several free items a carrier picks
PURPOSE_PLACE_X = 3  # host placement
PURPOSE_PLACE_Y = 4
PURPOSE_HEADING = 5
PURPOSE_WEIGHT = 6
PURPOSE_SPREAD_X = 8
PURPOSE_SPREAD_Y = 9
PURPOSE_EXPLORE = 16  # + ordinal * PURPOSE_STRIDE
PURPOSE_STRIDE = 1
STEP_SETUP = 0x7FFFFFFF  # the "step" of draws made while building a world

GOLDEN = 0x9E3779B9
M1 = 0x7FEB352D
M2 = 0x846CA68B
MASK = 0xFFFFFFFF


def mix32_np(h):
    """The numpy mirror of :func:`gebt.kernels.rng.mix32` (on uint32 arrays)."""
    h = h ^ (h >> np.uint32(16))
    h = h * np.uint32(M1)
    h = h ^ (h >> np.uint32(15))
    h = h * np.uint32(M2)
    h = h ^ (h >> np.uint32(16))
    return h


def _u32(x):
    return (np.asarray(x, dtype=np.int64) & MASK).astype(np.uint32)


def hash5_np(seed, arena, step, agent, purpose):
    """The same hash as :func:`gebt.kernels.rng.hash5`, elementwise over broadcast numpy arrays."""
    with np.errstate(over="ignore"):
        h = mix32_np(_u32(seed) ^ np.uint32(GOLDEN))
        h = mix32_np(h ^ _u32(arena))
        h = mix32_np(h ^ _u32(step))
        h = mix32_np(h ^ _u32(agent))
        h = mix32_np(h ^ _u32(purpose))
    return h


def uniform_np(seed, arena, step, agent, purpose):
    """Uniform on [0, 1) as float32, bit-identical to :func:`gebt.kernels.rng.uniform`."""
    h = hash5_np(seed, arena, step, agent, purpose)
    return (h >> np.uint32(8)).astype(np.float32) * np.float32(1.0 / 16777216.0)


def normal_np(seed, arena, step, agent, purpose):
    """Standard normal from the same two uniforms as :func:`gebt.kernels.rng.normal` (float64 arithmetic, so
    close to, not bit-identical with, the device's value)."""
    h1 = hash5_np(seed, arena, step, agent, purpose)
    with np.errstate(over="ignore"):
        h2 = mix32_np(h1 + np.uint32(GOLDEN))
    u1 = 1.0 - (h1 >> np.uint32(8)).astype(np.float64) / 16777216.0
    u2 = (h2 >> np.uint32(8)).astype(np.float64) / 16777216.0
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * math.pi * u2)


def normal16_np(h):
    """The numpy mirror of :func:`gebt.kernels.rng.normal16` (float64 arithmetic)."""
    h = np.asarray(h, np.uint32)
    u1 = ((h >> np.uint32(16)).astype(np.float64) + 1.0) / 65536.0
    u2 = (h & np.uint32(0xFFFF)).astype(np.float64) / 65536.0
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * math.pi * u2)


def derive_seed(seed, run):
    """The seed of run ``run`` under master seed ``seed``: an int in [0, 2**31) (an int64
    array for an array of runs)."""
    h = hash5_np(seed, run, 0x5EED, 0, 0).astype(np.int64) & 0x7FFFFFFF
    return int(h) if np.ndim(h) == 0 else h
