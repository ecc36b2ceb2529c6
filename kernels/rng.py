"""Counter-based random numbers keyed by (seed, arena, step, agent, purpose).

``ti.random`` depends on which thread draws, so it cannot give results that are the same for
1 and 2 threads. Here a draw is a pure function of its key: a 32-bit hash chain over the key's
five words (the "lowbias32" finaliser of Chris Wellons' hash prospector, applied after each word
is folded in). The same key always gives the same number, on any thread, in any order.

Keys as this project uses them:

``seed``     the arena's seed (the host derives one per run from the config seed and the run
             index, so a run gives the same result alone or batched with others)
``arena``    0 for per-run draws (the seed already tells runs apart); free for other uses
``step``     the simulation step; host-side placement uses ``STEP_SETUP``
``agent``    the agent's index *within its arena* (or an item's, for placement)
``purpose``  one of the ``PURPOSE_*`` constants below, plus a leaf ordinal where one tree may
             draw several times per tick (two Explore leaves get different draws)

The numpy mirror (``hash5_np``, ``uniform_np``, ``normal_np``) computes bit-identical values on
the host, vectorised; world placement uses it and tests check the two against each other.
"""

import math

import numpy as np
import taichi as ti

from gebt.kernels import fastmath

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

_GOLDEN = 0x9E3779B9
_M1 = 0x7FEB352D
_M2 = 0x846CA68B
_MASK = 0xFFFFFFFF


@ti.func
def mix32(x):
    """lowbias32: a 32-bit avalanche finaliser."""
    h = ti.cast(x, ti.u32)
    h ^= h >> ti.u32(16)
    h *= ti.u32(_M1)
    h ^= h >> ti.u32(15)
    h *= ti.u32(_M2)
    h ^= h >> ti.u32(16)
    return h


@ti.func
def hash5(seed, arena, step, agent, purpose):
    """A 32-bit hash of the five key words (each taken modulo 2**32)."""
    h = mix32(ti.cast(seed, ti.u32) ^ ti.u32(_GOLDEN))
    h = mix32(h ^ ti.cast(arena, ti.u32))
    h = mix32(h ^ ti.cast(step, ti.u32))
    h = mix32(h ^ ti.cast(agent, ti.u32))
    h = mix32(h ^ ti.cast(purpose, ti.u32))
    return h


@ti.func
def hash_prefix(seed, arena, step):
    """The first three rounds of :func:`hash5` (shared by every agent of an arena in a step)."""
    h = mix32(ti.cast(seed, ti.u32) ^ ti.u32(_GOLDEN))
    h = mix32(h ^ ti.cast(arena, ti.u32))
    return mix32(h ^ ti.cast(step, ti.u32))


@ti.func
def hash_suffix(prefix, agent, purpose):
    """The last two rounds: ``hash_suffix(hash_prefix(s, r, t), a, p) == hash5(s, r, t, a, p)``."""
    h = mix32(prefix ^ ti.cast(agent, ti.u32))
    return mix32(h ^ ti.cast(purpose, ti.u32))


@ti.func
def normal_from(h1):
    """Standard normal by Box-Muller from a hash and one more round of it (polynomial log and
    cos, see ``gebt.kernels.fastmath``); |z| <= 5.8 since the uniforms have 24 bits."""
    h2 = mix32(h1 + ti.u32(_GOLDEN))
    u1 = 1.0 - to_unit(h1)  # (0, 1]: log is finite
    _s, c = fastmath.sincos(fastmath.TWO_PI * to_unit(h2))
    return ti.sqrt(-2.0 * fastmath.log(u1)) * c


@ti.func
def normal16(h):
    """A standard normal from one 32-bit hash: Box-Muller on its two 16-bit halves (cheaper
    than :func:`normal_from`; |z| <= 4.71, the normal's mass beyond that is 2.5e-6)."""
    u1 = ti.cast((h >> ti.u32(16)) + ti.u32(1), ti.f32) * (1.0 / 65536.0)  # (0, 1]
    u2 = ti.cast(h & ti.u32(0xFFFF), ti.f32) * (1.0 / 65536.0)
    _s, c = fastmath.sincos(fastmath.TWO_PI * u2)
    return ti.sqrt(-2.0 * fastmath.log(u1)) * c


@ti.func
def to_unit(h):
    """A hash to a float in [0, 1) with 24 random bits (exact in f32)."""
    return ti.cast(h >> ti.u32(8), ti.f32) * (1.0 / 16777216.0)


@ti.func
def uniform(seed, arena, step, agent, purpose):
    """Uniform on [0, 1)."""
    return to_unit(hash5(seed, arena, step, agent, purpose))


@ti.func
def normal(seed, arena, step, agent, purpose):
    """Standard normal keyed like :func:`uniform` (see :func:`normal_from`)."""
    return normal_from(hash5(seed, arena, step, agent, purpose))


# ---- numpy mirror ---------------------------------------------------------------------------


def _mix32_np(h):
    h = h ^ (h >> np.uint32(16))
    h = h * np.uint32(_M1)
    h = h ^ (h >> np.uint32(15))
    h = h * np.uint32(_M2)
    h = h ^ (h >> np.uint32(16))
    return h


def _u32(x):
    return (np.asarray(x, dtype=np.int64) & _MASK).astype(np.uint32)


def hash5_np(seed, arena, step, agent, purpose):
    """The same hash as :func:`hash5`, elementwise over broadcast numpy arrays."""
    with np.errstate(over="ignore"):
        h = _mix32_np(_u32(seed) ^ np.uint32(_GOLDEN))
        h = _mix32_np(h ^ _u32(arena))
        h = _mix32_np(h ^ _u32(step))
        h = _mix32_np(h ^ _u32(agent))
        h = _mix32_np(h ^ _u32(purpose))
    return h


def uniform_np(seed, arena, step, agent, purpose):
    """Uniform on [0, 1) as float32, bit-identical to :func:`uniform`."""
    h = hash5_np(seed, arena, step, agent, purpose)
    return (h >> np.uint32(8)).astype(np.float32) * np.float32(1.0 / 16777216.0)


def normal_np(seed, arena, step, agent, purpose):
    """Standard normal from the same two uniforms as :func:`normal` (float64 arithmetic, so
    close to, not bit-identical with, the device's value)."""
    h1 = hash5_np(seed, arena, step, agent, purpose)
    with np.errstate(over="ignore"):
        h2 = _mix32_np(h1 + np.uint32(_GOLDEN))
    u1 = 1.0 - (h1 >> np.uint32(8)).astype(np.float64) / 16777216.0
    u2 = (h2 >> np.uint32(8)).astype(np.float64) / 16777216.0
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * math.pi * u2)


def normal16_np(h):
    """The numpy mirror of :func:`normal16` (float64 arithmetic)."""
    h = np.asarray(h, np.uint32)
    u1 = ((h >> np.uint32(16)).astype(np.float64) + 1.0) / 65536.0
    u2 = (h & np.uint32(0xFFFF)).astype(np.float64) / 65536.0
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * math.pi * u2)


def derive_seed(seed, run):
    """The seed of run ``run`` under master seed ``seed``: an int in [0, 2**31) (an int64
    array for an array of runs)."""
    h = hash5_np(seed, run, 0x5EED, 0, 0).astype(np.int64) & 0x7FFFFFFF
    return int(h) if np.ndim(h) == 0 else h
