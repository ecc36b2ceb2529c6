"""The process's Taichi runtime: counting field trees and refusing a world near Taichi's limit."""

import os
import platform

import pytest

from gebt.errors import GebtError
from gebt.sim import runtime


def test_field_trees_counts_one_per_batch_of_fields_between_launches(ti_cpu):
    ti = ti_cpu
    before = runtime.field_trees()
    a, b = ti.field(ti.i32, shape=4), ti.field(ti.i32, shape=4)
    a.fill(1)  # the launch puts a and b in one new tree
    b.fill(2)
    c = ti.field(ti.i32, shape=4)
    c.fill(3)  # c was allocated after a launch: a tree of its own
    tree = [f.snode.ptr.get_snode_tree_id() for f in (a, b, c)]
    assert tree[0] == tree[1] != tree[2]
    # The count is a high-water mark: a slot freed earlier in this process (a grown program
    # buffer's old code tree) is taken again before a new one, so the two trees add 0 to 2.
    assert before <= runtime.field_trees() <= before + 2 and runtime.field_trees() > max(tree[:2] + tree[2:])
    assert (a.to_numpy() + b.to_numpy() + c.to_numpy()).tolist() == [6] * 4


def test_a_world_near_the_limit_is_refused_before_it_allocates_anything(ti_cpu, monkeypatch):
    from _worlds import lab_config

    from gebt.sim.world import World

    used = runtime.field_trees()
    # Exactly at the edge: room for one more world is still there ...
    monkeypatch.setattr(runtime, "TAICHI_MAX_FIELD_TREES", used + runtime.FIELD_TREE_MARGIN)
    runtime.check_field_room()
    # ... one tree fewer, and the world is refused with an error that says why and what to do.
    monkeypatch.setattr(runtime, "TAICHI_MAX_FIELD_TREES", used + runtime.FIELD_TREE_MARGIN - 1)
    with pytest.raises(GebtError, match=rf"allocated {used} Taichi field trees.*limit of {used + runtime.FIELD_TREE_MARGIN - 1}.*gebt batch"):
        World(lab_config(), phase="test")
    assert runtime.field_trees() == used



def test_a_world_grows_its_code_to_a_power_of_two(ti_cpu):
    # The code field's size is compiled into the step's kernels: sizes that repeat across
    # seeds let later runs load those kernels from Taichi's offline cache (an exact fit made
    # nearly every test phase of a batch compile afresh, 2026-12-22).
    from _worlds import lab_world, stress_trees

    from gebt.bt.compiler import compile_many

    w = lab_world()
    trees = stress_trees()
    words = len(compile_many(trees)[0])
    w.set_trees(trees)
    cap = w.programs.capacity_words
    assert words > 64 and cap & (cap - 1) == 0 and words <= cap < 2 * words
    w.set_trees(trees[:1])  # smaller: no new field
    assert w.programs.capacity_words == cap


_WHERE = """
import numpy as np
from gebt.sim.runtime import keep_freed_memory
applied = keep_freed_memory()
a = np.empty(200 * 2**20, np.uint8)
a.fill(1)
addr = a.ctypes.data
heap = [line.split()[0] for line in open("/proc/self/maps") if line.rstrip().endswith("[heap]")]
lo, hi = (int(x, 16) for x in heap[0].split("-")) if heap else (0, 0)
print(int(applied), int(lo <= addr < hi))
"""


def _served_from_heap(env):
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _WHERE], env=env, capture_output=True, text=True, check=True).stdout
    applied, in_heap = map(int, out.split())
    return bool(applied), bool(in_heap)


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="mallopt is glibc's")
def test_large_arrays_come_from_the_kept_heap_unless_gebt_malloc_is_system():
    """After keep_freed_memory a 200 MB array is served from the C heap (where a freed one is
    reused without the kernel mapping and zeroing it again); with GEBT_MALLOC=system glibc
    maps it on its own, outside the heap."""
    env = {k: v for k, v in os.environ.items() if k != "GEBT_MALLOC"}
    assert _served_from_heap(env) == (True, True)
    assert _served_from_heap({**env, "GEBT_MALLOC": "system"}) == (False, False)
