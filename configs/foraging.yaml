# yaml-language-server: $schema=../docs/config.schema.json
# Single-source foraging (SPEC section 3): bring the food from the site to the hub.
# Every key has a default (docs/CONFIG.md); the task's defaults are spelled out here.
task: foraging
preset: paper        # or geese2019: the authors' 2019 code (grammar, triggers, fitness formula)
seed: 0
record_every: 100

world:
  size: [100, 100]
  cell_size: 10
  hubs:
    - {position: [0, 0], radius: 10}
  sites:
    - {position: [30, -30], radius: 10}
  obstacles: []
  items:
    # As many food items as agents, at the site, weight 5.
    - {type: food, count: null, weight: 5, placement: site, spread: 0}
  sensing_radius: 0
  exchange_range: 0

agents:
  count: 100
  radius: 3
  weight: 5
  force: 10
  capacity: 10

evolution:
  steps: 12000
  start: uniform

test:
  steps: 5000
  runs: 50
  start: hub
