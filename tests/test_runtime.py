"""The process's Taichi runtime: counting field trees and refusing a world near Taichi's limit."""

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
    assert runtime.field_trees() == before + 2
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

