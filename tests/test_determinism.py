"""Bitwise determinism: 1 and 2 threads give the same world; the same seed repeats it exactly.

Each thread count needs its own process (``cpu_max_num_threads`` is fixed at ``ti.init``),
so the runs are spawned Python processes running ``_determinism_run.py``. The 1-thread process
runs the atomic cell sort (where scheduling could leak into results if anything depended on the
order within a cell); the 2-thread process runs both sorts, which must agree.
"""

import json
import os
import pathlib
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def runs():
    env = dict(os.environ, TI_SKIP_VERSION_CHECK="ON", ENABLE_TAICHI_HEADER_PRINT="False")
    # Both processes at once: each is mostly single-threaded compilation.
    procs = {
        threads: subprocess.Popen([sys.executable, str(HERE / "_determinism_run.py"), str(threads), binnings],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=HERE.parent, env=env)
        for threads, binnings in ((1, "atomic"), (2, "arena,atomic"))
    }
    out = {}
    for threads, proc in procs.items():
        stdout, stderr = proc.communicate(timeout=900)
        assert proc.returncode == 0, stderr[-3000:]
        out[threads] = json.loads(stdout.strip().splitlines()[-1])
    return out


def test_one_and_two_threads_are_bitwise_identical(runs):
    assert runs[1]["atomic"] == runs[2]["atomic"]


def test_both_cell_sorts_give_the_same_world(runs):
    assert runs[2]["arena"] == runs[2]["atomic"]


def test_the_same_seed_repeats_exactly_and_another_seed_differs(runs):
    for threads, binnings in ((1, ("atomic",)), (2, ("arena", "atomic"))):
        for binning in binnings:
            assert runs[threads][binning + "_repeat_equal"]
            assert runs[threads][binning + "_other_seed_differs"]


def test_a_run_gives_the_same_result_alone_or_batched(runs):
    # Batched (3 arenas, parallel loops, per-arena sort) against alone (serial loops, atomic
    # sort): arenas are independent and the loop schedule does not matter.
    assert runs[2]["run_alone_equals_batched"]


def test_an_extra_neighbour_query_runs_in_the_step(runs):
    for threads, binnings in ((1, ("atomic",)), (2, ("arena", "atomic"))):
        for binning in binnings:
            assert runs[threads][binning + "_pairs_match"]
            assert runs[threads][binning + "_pairs_seen"] > 0


def test_rng_matches_its_numpy_mirror(ti_cpu):
    import numpy as np
    import taichi as ti

    from gebt.kernels import rng

    n = 4096
    seeds = np.random.default_rng(0).integers(0, 2**31 - 1, n).astype(np.int32)
    steps = np.arange(n, dtype=np.int32) * 7919
    h5 = ti.ndarray(ti.u32, n)
    split = ti.ndarray(ti.u32, n)
    uni = ti.ndarray(ti.f32, n)

    @ti.kernel
    def draw(seed: ti.types.ndarray(), step: ti.types.ndarray(), h5: ti.types.ndarray(), split: ti.types.ndarray(),
             uni: ti.types.ndarray()):
        for i in range(n):
            h5[i] = rng.hash5(seed[i], 3, step[i], i, 17)
            split[i] = rng.hash_suffix(rng.hash_prefix(seed[i], 3, step[i]), i, 17)
            uni[i] = rng.uniform(seed[i], 3, step[i], i, 17)

    draw(seeds, steps, h5, split, uni)
    expect = rng.hash5_np(seeds, 3, steps, np.arange(n), 17)
    assert np.array_equal(h5.to_numpy(), expect) and np.array_equal(split.to_numpy(), expect)
    assert np.array_equal(uni.to_numpy(), rng.uniform_np(seeds, 3, steps, np.arange(n), 17))
    u = uni.to_numpy()
    assert 0 <= u.min() and u.max() < 1 and abs(u.mean() - 0.5) < 0.02


def test_fast_math_is_accurate(ti_cpu):
    import numpy as np
    import taichi as ti

    from gebt.kernels import fastmath, rng

    xs = np.concatenate([np.linspace(-7, 7, 20001), [0.0, np.pi / 4, -np.pi / 2, np.pi]]).astype(np.float32)
    ls = np.geomspace(1e-7, 1.0, 5001).astype(np.float32)
    hs = rng.hash5_np(1, 2, 3, np.arange(20000), 4)
    out = ti.ndarray(ti.f32, (len(xs), 2))
    lout = ti.ndarray(ti.f32, len(ls))
    zout = ti.ndarray(ti.f32, len(hs))

    @ti.kernel
    def k(x: ti.types.ndarray(), out: ti.types.ndarray(), l: ti.types.ndarray(), lout: ti.types.ndarray(),
          h: ti.types.ndarray(), zout: ti.types.ndarray()):
        for i in range(x.shape[0]):
            s, c = fastmath.sincos(x[i])
            out[i, 0] = s
            out[i, 1] = c
        for i in range(l.shape[0]):
            lout[i] = fastmath.log(l[i])
        for i in range(h.shape[0]):
            zout[i] = rng.normal16(h[i])

    k(xs, out, ls, lout, hs, zout)
    got = out.to_numpy()
    assert np.abs(got[:, 0] - np.sin(xs.astype(np.float64))).max() < 5e-7
    assert np.abs(got[:, 1] - np.cos(xs.astype(np.float64))).max() < 5e-7
    assert np.abs(lout.to_numpy() - np.log(ls.astype(np.float64))).max() < 2e-6
    z = zout.to_numpy()
    assert np.allclose(z, rng.normal16_np(hs), atol=1e-4)
    assert abs(z.mean()) < 0.03 and abs(z.std() - 1) < 0.03
