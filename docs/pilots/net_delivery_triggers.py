"""Pilot (not a study figure): why net delivery cuts the genetic steps of the 2019 triggers.

Under the 2019 triggers an agent whose storage is full breeds only while it has delivered
nothing this generation (O <= 0), so one guess was that net delivery leaves more agents with
O > 0. This counts, over a short foraging evolution (``geese2019`` without its minimum
lifetime, 4 arenas of 50 agents, seed 1), the share of agent-steps with O above, below and at
0, the genetic steps by trigger (storage full, or stalled), and from step 2,000 on the mean
number of agents in an agent's cell (the 2019 storage fills with cellmates) and of items
carried, for the paper's first delivery and for net delivery.

    python docs/pilots/net_delivery_triggers.py first 4000
    python docs/pilots/net_delivery_triggers.py net 4000
"""

import sys

import numpy as np
from pilot import pilot_evolution


def main(delivery, steps):
    _, evo = pilot_evolution(f"fitness.delivery={delivery}")
    fitness, exchange, field, state = evo.world.fitness, evo.geese, evo.world.field, evo.world.state
    crowd = carried = late = 0
    signs = np.zeros(3, np.int64)  # O > 0, O < 0, O == 0
    kinds = np.zeros(3, np.int64)  # by flag kind: 1 storage full, 2 stalled
    for s in range(steps):
        evo.step()
        o = fitness.task.to_numpy()
        signs += (o > 0).sum(), (o < 0).sum(), (o == 0).sum()
        n = exchange.n_flagged[None]
        if n:
            kinds += np.bincount(exchange.flag_kind.to_numpy()[:n].astype(np.int64), minlength=3)[:3]
        if s >= 2000:
            crowd += field.cell_agent_count.to_numpy()[field.agent_cell.to_numpy()].mean()
            carried += (state.item_carrier.to_numpy() >= 0).sum()
            late += 1
        if (s + 1) % 1000 == 0:
            share = signs / signs.sum()
            print(f"delivery {delivery}, step {s + 1}: agent-steps with O > 0 {share[0]:.3f}, O < 0 {share[1]:.3f}, "
                  f"O = 0 {share[2]:.3f}; genetic steps {kinds[1] + kinds[2]} ({kinds[1]} storage full, "
                  f"{kinds[2]} stalled)", flush=True)
    if late:
        print(f"steps 2,000-{steps}: {crowd / late:.2f} agents in an agent's cell, {carried / late:.1f} items carried")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
