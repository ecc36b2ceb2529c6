"""The three swarm tasks (docs/MODEL.md §3): world layout, scoring and hand-coded trees.

Each task is a set of config defaults (``TASK_DEFAULTS[task]``, shaped like the config file)
plus a hand-coded behaviour tree in canonical JSON (``<task>.json`` beside this file).
The config schema (``gebt.config``) layers these defaults under the user's keys, so
``task: transport`` alone gives the transport world of the docs/MODEL.md §3 table and every value
can still be set explicitly.

Scoring is the same formula for every task, driven by item type: the task score of an arena
is the percentage of its item weight that is in its goal state, where the goal of a Food item
(single or heavy) is to be inside a hub's footprint (dropped there, or carried by an agent
standing there) and the goal of a Debris item is to be farther than ``world.boundary`` from
its home hub's centre. Foraging (food at a site), cooperative transport (heavy food at a site)
and nest maintenance (debris around the hub) are then just different item layouts.
"""

import importlib.resources
import json

from gebt.errors import GebtError

TASKS = ("foraging", "transport", "maintenance")


def _disc(x, y, r):
    return {"position": [x, y], "radius": r}


# Defaults per task, shaped like the config (docs/MODEL.md §3 table).
TASK_DEFAULTS = {
    "foraging": {
        "world": {
            "size": [100, 100],
            "hubs": [_disc(0, 0, 10)],
            "sites": [_disc(30, -30, 10)],
            "obstacles": [],
            "items": [{"type": "food", "count": None, "weight": 5, "placement": "site", "spread": 0}],
        },
        "evolution": {"steps": 12000, "start": "uniform"},
        "test": {"steps": 5000, "start": "hub"},
    },
    "transport": {
        "world": {
            "size": [200, 200],
            "hubs": [_disc(0, 0, 10)],
            "sites": [_disc(-40, -40, 20)],
            "obstacles": [],
            "items": [{"type": "food", "count": None, "weight": [11, 14], "placement": "site", "spread": 0}],
        },
        "evolution": {"steps": 8000, "start": "uniform"},
        "test": {"steps": 5000, "start": "hub"},
    },
    "maintenance": {
        "world": {
            "size": [200, 200],
            "hubs": [_disc(0, 0, 10)],
            "sites": [],
            "obstacles": [
                _disc(x, y, 20)
                for x, y in ((100, 0), (-100, 0), (0, 100), (0, -100), (100, 100), (100, -100), (-100, 100), (-100, -100))
            ],
            "items": [{"type": "debris", "count": None, "weight": 2, "placement": "hub", "spread": 10}],
            "boundary": 40,
        },
        "evolution": {"steps": 8000, "start": "hub"},
        "test": {"steps": 2000, "start": "hub"},
    },
}

# The reduced grammar each task used in the 2019 code (preset geese2019).
GRAMMAR_2019 = {"foraging": "sf", "transport": "ct", "maintenance": "nm"}

# The world of the 2019 hand-coded foraging script (examples/handcoded/experiment.py
# simulate_forg, world swarms/utils/world.json): four sites, all the food at the first; the
# debris item of that file is left out (foraging scores food only).
HANDCODED_WORLD_2019 = {
    "foraging": {
        "sites": [_disc(-35, -35, 8), _disc(45, -45, 12), _disc(-20, -25, 8), _disc(20, -25, 8)],
        "obstacles": [_disc(45, 45, 2)],
        "items": [{"type": "food", "count": None, "weight": 5, "placement": "site", "site": 0, "spread": 0}],
    },
}


def handcoded_tree(task):
    """The hand-coded tree of ``task`` (docs/MODEL.md §6) as canonical JSON (nested dicts)."""
    if task not in TASKS:
        raise GebtError(f"unknown task {task!r}: expected one of {', '.join(TASKS)}")
    text = importlib.resources.files("gebt").joinpath("tasks", f"{task}.json").read_text()
    return json.loads(text)
