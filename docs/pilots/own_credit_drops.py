"""Pilot (not a study figure): how often a carrier bred between picking food up and dropping it.

Under the 2019 triggers an agent breeds when its storage is full and it has delivered nothing
this generation (O <= 0), and under ``fitness.credit: own`` a drop earns O only if the genome
that picked the item up is still the carrier's. This counts, over a short foraging evolution
(``geese2019`` without its minimum lifetime, 4 arenas of 50 agents, seed 1), the drops whose
carrier started a new generation at a later step than the pick-up, under the paper's credit
and under own credit.

    python docs/pilots/own_credit_drops.py all 2000
    python docs/pilots/own_credit_drops.py own 2000
"""

import sys

import numpy as np
from pilot import pilot_evolution


def main(credit, steps):
    cfg, evo = pilot_evolution(f"fitness.credit={credit}")
    state, exchange = evo.world.state, evo.geese
    prev = state.item_carrier.to_numpy()
    picked = np.full(prev.shape, -1)
    (hx, hy), hr = cfg.world.hubs[0].position, cfg.world.hubs[0].radius
    counts = np.zeros((2, 2), np.int64)  # [anywhere, in the hub] x [drops, after the carrier bred]
    for s in range(steps):
        evo.step()
        carrier = state.item_carrier.to_numpy()
        gen_start = exchange.gen_start.to_numpy()
        picked[(carrier >= 0) & (prev != carrier)] = s
        dropped = np.nonzero((prev >= 0) & (carrier != prev))[0]
        if len(dropped):
            x, y = state.item_x.to_numpy()[dropped], state.item_y.to_numpy()[dropped]
            in_hub = (x - hx) ** 2 + (y - hy) ** 2 <= hr ** 2
            # A genetic step after world step t sets gen_start to t + 1: this counts breeding
            # at a later step than the pick-up (a lower bound: not at the pick-up's own step).
            bred = (picked[dropped] >= 0) & (gen_start[prev[dropped]] > picked[dropped] + 1)
            counts[0] += len(dropped), bred.sum()
            counts[1] += in_hub.sum(), (bred & in_hub).sum()
        prev = carrier
        if (s + 1) % 500 == 0:
            (d, b), (dh, bh) = counts
            print(f"credit {credit}, step {s + 1}: {d} drops, {b} after the carrier bred; in the hub {dh}, "
                  f"{bh} after the carrier bred; task scores {np.round(evo.world.scores(), 1).tolist()}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
