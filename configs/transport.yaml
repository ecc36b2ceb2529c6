# yaml-language-server: $schema=../docs/config.schema.json
# Cooperative transport (SPEC section 3): heavy objects (11-14, one value per run; an agent
# carries 10) must be moved by two or more agents from the site to the hub.
task: transport
preset: paper        # or geese2019: the authors' 2019 code (grammar, triggers, fitness formula)
seed: 0
record_every: 100

world:
  size: [200, 200]
  cell_size: 10
  hubs:
    - {position: [0, 0], radius: 10}
  sites:
    - {position: [-40, -40], radius: 20}
  obstacles: []
  items:
    # As many heavy objects as agents, at the site.
    - {type: food, count: null, weight: [11, 14], placement: site, spread: 0}
  sensing_radius: 0
  exchange_range: 0

agents:
  count: 100
  radius: 3
  weight: 5
  force: 10
  capacity: 10

evolution:
  steps: 8000
  start: uniform

test:
  steps: 5000
  runs: 50
  start: hub
