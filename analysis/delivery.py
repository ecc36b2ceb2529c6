"""Whether a sampled tree holds the actions that a delivery needs.

A tree run alone (the static test) delivers only if it has both halves of a delivery: it
picks the task's item up and lets go of it in the goal (foraging: food, nest maintenance:
debris, with CompositeSingleCarry and CompositeDrop), or, in transport, attaches to a heavy
food item (CompositeMultipleCarry) and moves toward the hub with it (MoveTowards Hub). Where
the actions stand in the tree is not judged: the test is necessary, not sufficient. In an
evolving swarm the halves may come from two genomes of one agent, one after the other, which
a static test of either tree cannot show.
"""

from gebt.bt.tree import from_json

TASK_ITEM = {"foraging": "Food", "maintenance": "Debris", "transport": "Food"}


def can_deliver(tree, task):
    """Whether ``tree`` (canonical JSON) has both halves of a delivery of ``task``'s item
    (module docstring)."""
    item = TASK_ITEM[task]
    have = {(leaf.behaviour, leaf.object) for leaf in from_json(tree).leaves() if leaf.kind == "action"}
    if task == "transport":
        return ("CompositeMultipleCarry", item) in have and ("MoveTowards", "Hub") in have
    return ("CompositeSingleCarry", item) in have and ("CompositeDrop", item) in have


def delivery_trees(runs, task):
    """Over the runs' sampled trees (``load_run``'s ``sampled``): how many there are and how
    many :func:`can_deliver`."""
    trees = [s["tree"] for r in runs for s in r.get("sampled", [])]
    return len(trees), sum(can_deliver(t, task) for t in trees)
