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
the host, vectorised; it lives in :mod:`gebt.kernels.rng_host` (pure numpy, no Taichi: world
placement uses it without Taichi), re-exported here, and tests check the two against each other.
"""

import taichi as ti

from gebt.kernels import fastmath
from gebt.kernels.rng_host import (  # noqa: F401 - the purposes and the numpy mirror, re-exported
    GOLDEN,
    M1,
    M2,
    PURPOSE_CHOICE,
    PURPOSE_EXPLORE,
    PURPOSE_HEADING,
    PURPOSE_PLACE_X,
    PURPOSE_PLACE_Y,
    PURPOSE_PRIORITY,
    PURPOSE_SPREAD_X,
    PURPOSE_SPREAD_Y,
    PURPOSE_STRIDE,
    PURPOSE_WEIGHT,
    STEP_SETUP,
    derive_seed,
    hash5_np,
    mix32_np,
    normal16_np,
    normal_np,
    uniform_np,
)


@ti.func
def mul32(a, b):
    """``a * b`` modulo 2**32. The product is formed in 64 bits: the wrap is intended, and
    Taichi's debug mode, which the bounds-checked tests run in, reports every u32 product that
    wraps."""
    return ti.cast((ti.cast(a, ti.u64) * ti.cast(b, ti.u64)) & ti.u64(0xFFFFFFFF), ti.u32)


@ti.func
def mix32(x):
    """lowbias32: a 32-bit avalanche finaliser."""
    h = ti.cast(x, ti.u32)
    h ^= h >> ti.u32(16)
    h = mul32(h, ti.u32(M1))
    h ^= h >> ti.u32(15)
    h = mul32(h, ti.u32(M2))
    h ^= h >> ti.u32(16)
    return h


@ti.func
def hash5(seed, arena, step, agent, purpose):
    """A 32-bit hash of the five key words (each taken modulo 2**32)."""
    h = mix32(ti.cast(seed, ti.u32) ^ ti.u32(GOLDEN))
    h = mix32(h ^ ti.cast(arena, ti.u32))
    h = mix32(h ^ ti.cast(step, ti.u32))
    h = mix32(h ^ ti.cast(agent, ti.u32))
    h = mix32(h ^ ti.cast(purpose, ti.u32))
    return h


@ti.func
def hash_prefix(seed, arena, step):
    """The first three rounds of :func:`hash5` (shared by every agent of an arena in a step)."""
    h = mix32(ti.cast(seed, ti.u32) ^ ti.u32(GOLDEN))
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
    h2 = mix32(h1 + ti.u32(GOLDEN))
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
