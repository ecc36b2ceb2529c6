"""Run by tests/test_determinism.py in a fresh process:
``python _determinism_run.py THREADS BINNING[,BINNING]``.

Prints one JSON object of SHA-256 digests of the whole world state after busy runs of the lab
world (every behaviour, claims, heavy objects, cues, signals), for both cell-sort
implementations, plus the checks that need no second process.
"""

import hashlib
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from gebt.sim.runtime import init_taichi  # noqa: E402
from gebt.sim.world import World

init_taichi("cpu", int(sys.argv[1]))

from _worlds import lab_config, pair_counter, stress_trees  # noqa: E402

STEPS = 120
FIELDS_AGENT = ("agent_x", "agent_y", "agent_hx", "agent_hy", "agent_ncarry", "agent_carry", "agent_carried_fx",
                "agent_attached", "agent_memory", "agent_signal")
FIELDS_ITEM = ("item_x", "item_y", "item_carrier", "item_attached", "item_credited")


def state_arrays(w):
    s, f = w.state, w.field
    out = {n: getattr(s, n).to_numpy() for n in FIELDS_AGENT + FIELDS_ITEM}
    out["cue"] = f.cell_cue.to_numpy()
    out["task"], out["explore"], out["prospective"] = w.fitness_numpy()
    out["status"] = w.programs.status.to_numpy()
    out["scores"] = w.scores()
    if getattr(w, "counter", None) is not None:
        out["pairs"] = w.counter.total.to_numpy()
    return out


def digest(w):
    h = hashlib.sha256()
    for name, arr in sorted(state_arrays(w).items()):
        h.update(name.encode())
        h.update(arr.tobytes())
    return h.hexdigest()


def arena_view(w, k):
    """Arena k's state with ids made arena-local (to compare runs across worlds)."""
    A, I = w.dims.agents_per_arena, w.dims.items_per_arena
    a = state_arrays(w)
    out = {}
    for n in FIELDS_AGENT:
        out[n] = a[n][k * A:(k + 1) * A]
    for n in FIELDS_ITEM:
        out[n] = a[n][k * I:(k + 1) * I]
    out["item_carrier"] = [c - k * A if c >= 0 else c for c in out["item_carrier"]]
    out["agent_carry"] = [[c - k * I if c >= 0 else c for c in row] for row in out["agent_carry"].tolist()]
    out["agent_attached"] = [c - k * I if c >= 0 else c for c in out["agent_attached"]]
    for n in ("task", "explore", "prospective", "status"):
        out[n] = a[n][k * A:(k + 1) * A]
    return {n: (v.tolist() if hasattr(v, "tolist") else list(v)) for n, v in out.items()}


result = {}
trees = stress_trees()
for binning in sys.argv[2].split(","):
    # serial=False: small as it is, this world must run its loops in parallel here.
    w = World(lab_config(), runs=[0, 1, 2], binning=binning, serial=False)
    w.counter = pair_counter(w, r=1)  # an exchange-like neighbour query fused into the step
    w.set_extra(w.counter)
    w.set_trees(trees)
    w.step(STEPS)
    first = digest(w)
    result[binning + "_pairs_match"] = int(w.counter.pairs.to_numpy().sum()) == w.field.count_pairs(1)
    result[binning + "_pairs_seen"] = int(w.counter.total.to_numpy().sum())
    w.reseed([0, 1, 2])
    w.counter.total.fill(0)
    w.set_trees(trees)
    w.step(STEPS)
    result[binning] = first
    result[binning + "_repeat_equal"] = digest(w) == first
    w.reseed([0, 1, 2], seed=99)
    w.counter.total.fill(0)
    w.set_trees(trees)
    w.step(STEPS)
    result[binning + "_other_seed_differs"] = digest(w) != first
    if binning == "arena":
        w.reseed([0, 1, 2], seed=lab_config().seed)
        w.counter.total.fill(0)
        w.set_trees(trees)
        w.step(STEPS)
        batched = arena_view(w, 1)
        # Alone, one thread's worth of loops (serial) and the other sort: still the same run.
        alone = World(lab_config(), runs=[1], binning="atomic", serial=True)
        alone.set_trees(trees)
        alone.step(STEPS)
        result["run_alone_equals_batched"] = arena_view(alone, 0) == batched
print(json.dumps(result))
