"""Run by the tests in a fresh process: ``python _evolution_run.py THREADS BINNING [KEY=VALUE ...]``
(the overrides go after the defaults below). A THREADS of ``1d`` runs one thread in Taichi's
bounds-checked debug mode: an index out of any field's range raises instead of reading or
writing a neighbour's memory.

Evolves a small foraging swarm (2019 triggers, so genetic steps happen early) and prints one
JSON object of digests of everything the evolution produced.
"""

import hashlib
import json
import sys

from gebt.config import config_from_dict
from gebt.evolution.geese import Evolution
from gebt.sim.runtime import init_taichi

init_taichi("cpu", int(sys.argv[1].rstrip("d")), debug=sys.argv[1].endswith("d"))
cfg = config_from_dict({"task": "foraging"}, ["preset=geese2019", "arenas=3", "evolution.agents=30", "record_every=50",
                         "ge.stall_steps=20", "ge.min_generation_steps=20", "seed=7", *sys.argv[3:]])
evo = Evolution(cfg, binning=sys.argv[2])
evo.run(150)


def h(a):
    return hashlib.sha256(a.tobytes()).hexdigest()[:16]


codons = [evo.pool.genome(int(i)) for i in evo.genomes()]
print(json.dumps({
    "genetic_steps": evo.genetic_steps,
    "history": hashlib.sha256(json.dumps(evo.history).encode()).hexdigest()[:16],
    "genomes": hashlib.sha256(json.dumps(codons).encode()).hexdigest()[:16],
    "fitness": h(evo.fitness()),
    "repo": h(evo.geese.repo_id.to_numpy()) + h(evo.geese.repo_n.to_numpy()),
}))
