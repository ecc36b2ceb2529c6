# yaml-language-server: $schema=../docs/config.schema.json
# Nest maintenance (SPEC section 3): carry the debris scattered around the hub beyond the
# boundary, 40 units from the hub's centre; obstacles on the borders accept drops.
task: maintenance
preset: paper        # or geese2019: the authors' 2019 code (grammar, triggers, fitness formula)
seed: 0
record_every: 100

world:
  size: [200, 200]
  cell_size: 10
  hubs:
    - {position: [0, 0], radius: 10}
  sites: []
  obstacles:
    - {position: [100, 0], radius: 20}
    - {position: [-100, 0], radius: 20}
    - {position: [0, 100], radius: 20}
    - {position: [0, -100], radius: 20}
    - {position: [100, 100], radius: 20}
    - {position: [100, -100], radius: 20}
    - {position: [-100, 100], radius: 20}
    - {position: [-100, -100], radius: 20}
  items:
    # As many debris as agents, around the hub with normal(0, 10) offsets, weight 2.
    - {type: debris, count: null, weight: 2, placement: hub, spread: 10}
  boundary: 40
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
  start: hub

test:
  steps: 2000
  runs: 50
  start: hub
