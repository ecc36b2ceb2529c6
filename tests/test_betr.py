"""BeTr-GEESE as a clean option: the storage exchange, its triggers and the ``betr`` preset
(../shared/BETR.md; the authors' examples/resilience_goal/agent.py)."""

import numpy as np
import pytest
from _worlds import lone_row, place_agents

from gebt.config import config_from_dict
from gebt.errors import GebtError


def _evo(*overrides):
    from gebt.evolution.geese import Evolution

    return Evolution(config_from_dict({"task": "foraging"}, ["arenas=1", "evolution.agents=10", "ge.exchange=storage",
                                                             "ge.trigger_rule=betr", *overrides]))


def _flagged(g, n):
    ids, kinds = np.empty(max(n, 1), np.int32), np.empty(max(n, 1), np.int32)
    g.flagged_list(ids, kinds, n)
    return dict(zip(ids[:n].tolist(), kinds[:n].tolist()))


def test_betr_breeds_as_soon_as_enough_genomes_are_stored(ti_cpu):
    # trigger 3: two cellmates store each other and themselves (2 a step): the second step
    # reaches 4 >= 3 and both breed, at any age and whatever they delivered (unlike 2019).
    e = _evo("ge.trigger=3", "ge.stall_steps=1000")
    g = e.geese
    assert e.storage_slots > 0
    g.start(e.genomes(), 0)
    xy = lone_row(together=range(2))
    place_agents(e, xy)
    task = np.zeros(10, np.float32)
    task[0] = 7.0  # a delivery does not hold BeTr's trigger back
    e.world.fitness.task.from_numpy(task)
    assert g.exchange(0) == 0
    assert g.exchange(1) == 2
    assert _flagged(g, 2) == {0: 1, 1: 1}


def test_betr_under_the_paper_repositories_breeds_in_the_step_that_fills_them(ti_cpu):
    # trigger 2, three cellmates: each receives the other two in the first exchange, which
    # fills its repository (0 held + 2 received >= 2): all three breed at once; lone agents not.
    e = _evo("ge.exchange=repository", "ge.trigger=2", "ge.stall_steps=1000")
    g = e.geese
    assert e.storage_slots == 0 and e.trigger == 2
    g.start(e.genomes(), 0)
    place_agents(e, lone_row(together=range(3)))
    n = g.exchange(0)
    assert _flagged(g, n) == {0: 1, 1: 1, 2: 1}


@pytest.mark.parametrize("exchange", ["storage", "repository"])
def test_betr_stalls_after_the_steps_with_fewer_than_three_cells(ti_cpu, exchange):
    # Lone agents store nothing; after more than stall_steps (here 5) those that visited fewer
    # than 3 cells (E < 2 as BeTr counts it) stall and breed from random genomes: with its own
    # storage exchange and with the paper's repositories alike.
    e = _evo("ge.stall_steps=5", f"ge.exchange={exchange}")
    assert (e.storage_slots > 0) == (exchange == "storage")
    g, fit = e.geese, e.world.fitness
    g.start(e.genomes(), 0)
    place_agents(e, lone_row())
    explore = np.array([1, 2, 3, 1, 4, 2, 1, 1, 1, 9], np.int32)
    for step in range(5):
        fit.explore.from_numpy(explore)
        assert g.exchange(step) == 0  # age 1..5: not more than 5
    fit.explore.from_numpy(explore)
    n = g.exchange(5)
    assert _flagged(g, n) == {a: 2 for a in np.flatnonzero(explore < 3).tolist()}


def test_the_storage_exchange_under_the_paper_trigger_breeds_at_trigger_genomes_only(ti_cpu):
    # ge.exchange: storage with ge.trigger_rule: repository: an agent breeds once its storage
    # holds `trigger` genomes (duplicates counted), whatever it delivered, and never stalls.
    e = _evo("ge.trigger=4", "ge.trigger_rule=repository", "ge.stall_steps=1")
    g = e.geese
    g.start(e.genomes(), 0)
    xy = lone_row(together=range(2))
    place_agents(e, xy)
    task = np.zeros(10, np.float32)
    task[1] = 3.0
    e.world.fitness.task.from_numpy(task)
    assert g.exchange(0) == 0  # 2 stored each (the cellmate and itself); lone agents never stall
    n = g.exchange(1)  # 4 >= 4, at step 2 of a generation
    assert _flagged(g, n) == {0: 1, 1: 1}


def test_the_storage_exchange_stores_cellmates_only():
    with pytest.raises(GebtError, match="exchange_range must be 0"):
        _evo("world.exchange_range=1")


def test_the_betr_preset_sets_beTr_parameters():
    cfg = config_from_dict({"task": "foraging", "preset": "betr"})
    ge, f = cfg.ge, cfg.fitness
    assert (ge.grammar, ge.exchange, ge.trigger_rule, ge.trigger) == ("ppa_foraging", "storage", "betr", None)
    assert (ge.codon_max, ge.max_genome_length, ge.mutation_p, ge.crossover_p, ge.children) == (2000, 100, 0.1, 0.9, 24)
    assert (ge.stall_steps, ge.stall_genomes, ge.elite_size, ge.parent_fraction) == (200, 10, 1, 0.5)
    assert (f.beta, f.task_weight, f.exploration_weight, f.prospective_weight, f.feedback_weight) == (0.1, 0, 1, 0, 1)
    assert cfg.sampling.combine == "parallel" and cfg.evolution_agents() == 50 and not cfg.compat.any()
    assert cfg.world.ppa_moves and not config_from_dict({"task": "foraging"}).world.ppa_moves
    # BeTr's world: a solid obstacle at (45, 45) r 5 and a trap at (-45, -45) r 5.
    assert cfg.world.solid_obstacles and [(d.position, d.radius) for d in cfg.world.obstacles] == [((45, 45), 5)]
    assert [(d.position, d.radius) for d in cfg.world.traps] == [((-45, -45), 5)]
    # Explicit keys override the preset.
    assert config_from_dict({"task": "foraging", "preset": "betr", "ge": {"mutation_p": 0.2}}).ge.mutation_p == 0.2
    # Transport, designed by analogy: its PPA grammar, and the trap clear of its site.
    tr = config_from_dict({"task": "transport", "preset": "betr"})
    assert tr.ge.grammar == "ppa_transport" and [d.position for d in tr.world.traps] == [(45, -45)]
    # Nest maintenance: the nest grammar, and its Boundary as a site wholly beyond the boundary.
    nest = config_from_dict({"task": "maintenance", "preset": "betr"})
    assert nest.ge.grammar == "ppa_nest" and len(nest.world.sites) == 1
    (site,) = nest.world.sites
    assert (site.position[0] ** 2 + site.position[1] ** 2) ** 0.5 - site.radius > nest.world.boundary
    # Its obstacle moves to the free quadrant (BeTr's (45, 45) would overlap the site); the trap stays.
    assert [d.position for d in nest.world.obstacles] == [(-45, 45)] and nest.world.traps == cfg.world.traps


@pytest.mark.parametrize("grammar, objects, carry", [
    ("ppa_nest", {"Hub", "Sites", "Debris"}, {"CompositeSingleCarry", "CompositeDrop", "IsCarrying", "IsCarryable"}),
    ("ppa_transport", {"Hub", "Sites", "Food"}, {"CompositeMultipleCarry", "CompositeDropPartial", "IsInPartialAttached"}),
])
def test_the_nest_and_transport_grammars_derive_ppa_trees_with_their_objects_and_carries(grammar, objects, carry):
    from gebt.ge.mapper import map_batch

    rng = np.random.default_rng(5)
    genomes = [list(rng.integers(0, 2000, int(rng.integers(20, 100)))) for _ in range(2000)]
    trees = [r.tree for r in map_batch(grammar, genomes, max_depth=12).results() if not r.invalid]
    assert len(trees) > 300
    seen, behaviours, roles = set(), set(), set()

    def walk(node):
        if node["type"] in ("sequence", "selector"):
            for c in node["children"]:
                walk(c)
            return
        behaviours.add(node["behavior"])
        roles.add((node["behavior"], node.get("role")))
        if node.get("object"):
            seen.add(node["object"])

    for tree in trees:
        walk(tree)
    assert seen == objects and carry <= behaviours
    other = {"CompositeMultipleCarry", "CompositeDropPartial", "IsInPartialAttached", "CompositeSingleCarry",
             "CompositeDrop", "IsCarrying", "IsCarryable"} - carry
    assert not behaviours & other
    # Roles as the grammar's tags: CanMove only ever a constraint, DummyNode a postcondition,
    # actions none.
    assert {r for b, r in roles if b == "CanMove"} == {"constraint"} and {r for b, r in roles if b == "DummyNode"} == {"postcondition"}
    assert {r for b, r in roles if b in ("Explore", "MoveTowards", "MoveAway")} == {None}
    assert sum(_count_ppa(tree) for tree in trees) >= len(trees)


def test_a_betr_evolution_breeds_and_its_trees_are_ppa_trees(ti_cpu):
    # Foraging only: a maintenance evolution compiles another world (CI time); its preset and
    # grammar are tested above.
    from gebt.evolution.geese import Evolution

    e = Evolution(config_from_dict({"task": "foraging", "preset": "betr"}, ["arenas=2", "ge.stall_steps=20"]))
    e.run(60, record_every=30)
    assert e.genetic_steps > 0 and e.history[-1]["exchanges"] > 0
    ppa = 0
    for arena in e.sample("top", fraction=1.0):
        for tree in arena["trees"]:
            ppa += _count_ppa(tree)
    assert ppa >= 2 * 50  # every tree holds at least one PPA node


def _count_ppa(node):
    """PPA nodes: Selector(postconditions, Sequence(..., action))."""
    kids = node.get("children", [])
    here = int(node["type"] == "selector" and len(kids) == 2 and kids[1]["type"] == "sequence"
               and kids[1]["children"][-1]["type"] == "action")
    return here + sum(_count_ppa(k) for k in kids)
