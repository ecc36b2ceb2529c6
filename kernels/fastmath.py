"""Fast, deterministic elementary functions for the behaviours (pure f32 arithmetic).

The CPU backend calls the C library for ``sin``, ``cos``, ``atan2`` and ``log`` one value at a
time; at a million agents those calls were most of a step. These polynomial versions are
made of multiplies and adds only, give the same bits on any thread (they are functions of
their argument alone) and are accurate to a few 1e-7 (absolute) over the ranges used here:
sin/cos for |x| <= 2 pi (the error grows with |x|: the reduction is in f32), log on (0, 1].
"""

import taichi as ti

_TWO_OVER_PI = 0.6366197723675814
_PIO2_HI = 1.5707963705062866  # float32(pi / 2)
_PIO2_LO = -4.371139000186243e-08  # pi / 2 - _PIO2_HI
_LN2 = 0.6931471805599453
_SQRT2 = 1.4142135623730951
TWO_PI = 6.283185307179586


@ti.func
def sincos_small(r):
    """(sin r, cos r) for |r| <= pi / 4: Taylor polynomials, errors below 2e-9."""
    r2 = r * r
    s = r + r * r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362880.0))))
    c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40320.0 + r2 * (-1.0 / 3628800.0)))))
    return s, c


@ti.func
def sincos(x):
    """(sin x, cos x): Cody-Waite reduction by pi / 2 (in f32, so the error grows with |x|:
    below 5e-7 for |x| <= 7, 3e-6 at 50), the small-angle polynomials, and a branch-free
    choice of quadrant (the arguments are random: a branch would mispredict half the time)."""
    v = x * _TWO_OVER_PI
    q = ti.cast(v + ti.select(v < 0.0, -0.5, 0.5), ti.i32)  # round half away from zero
    qf = ti.cast(q, ti.f32)
    r = (x - qf * _PIO2_HI) - qf * _PIO2_LO
    s, c = sincos_small(r)
    swap = (q & 1) != 0
    sn = ti.select(swap, c, s)
    cs = ti.select(swap, s, c)
    sn *= ti.cast(1 - 2 * ((q >> 1) & 1), ti.f32)
    cs *= ti.cast(1 - 2 * (((q + 1) >> 1) & 1), ti.f32)
    return sn, cs


@ti.func
def log(x):
    """Natural log of a positive, normal f32 (exponent split, then the atanh series)."""
    bits = ti.bit_cast(x, ti.i32)
    m = ti.bit_cast((bits & 0x7FFFFF) | 0x3F800000, ti.f32)  # mantissa in [1, 2)
    big = m > _SQRT2
    m = ti.select(big, m * 0.5, m)
    e = ((bits >> 23) & 0xFF) - 127 + ti.select(big, 1, 0)
    t = (m - 1.0) / (m + 1.0)  # |t| <= 0.1716
    t2 = t * t
    lnm = 2.0 * t * (1.0 + t2 * (1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (1.0 / 7.0 + t2 * (1.0 / 9.0)))))
    return ti.cast(e, ti.f32) * _LN2 + lnm
