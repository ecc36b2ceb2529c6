task: maintenance
preset: geese2019
seed: 19001225
threads: 1
arch: cpu
record_every: 500
arenas: 64
debug: false
world:
  size:
  - 200.0
  - 200.0
  tiles:
  - 1
  - 1
  cell_size: 10.0
  hubs:
  - position:
    - 0.0
    - 0.0
    radius: 10.0
  sites: []
  obstacles:
  - position:
    - 100.0
    - 0.0
    radius: 20.0
  - position:
    - -100.0
    - 0.0
    radius: 20.0
  - position:
    - 0.0
    - 100.0
    radius: 20.0
  - position:
    - 0.0
    - -100.0
    radius: 20.0
  - position:
    - 100.0
    - 100.0
    radius: 20.0
  - position:
    - 100.0
    - -100.0
    radius: 20.0
  - position:
    - -100.0
    - 100.0
    radius: 20.0
  - position:
    - -100.0
    - -100.0
    radius: 20.0
  solid_obstacles: false
  traps: []
  items:
  - type: debris
    count: null
    weight: 2.0
    placement: hub
    spread: 10.0
    site: null
  boundary: 40.0
  sensing_radius: 0
  ppa_moves: false
  exchange_range: 0
  exact_senders: true
  explore_bits: 2048
  explore_estimate: count
agents:
  count: 100
  radius: 3.0
  weight: 5.0
  force: 10.0
  capacity: 10.0
  start: hub
test:
  steps: 2000
  runs: 50
  start: hub
  agents: null
evolution:
  steps: 8000
  start: hub
  agents: 200
ge:
  grammar: nm
  codon_max: 2000
  max_genome_length: 100
  max_depth: 16
  max_wraps: 0
  trigger: null
  exchange: repository
  trigger_rule: geese2019
  stall_steps: 100
  stall_genomes: 10
  min_generation_steps: 0
  lifetime: 0
  mutation_p: 0.1
  crossover_p: 0.9
  crossover_within_used: true
  mutation_within_used: false
  children: 24
  elite_size: 1
  parent_fraction: 0.5
  genome_selection: diversity
  keep_fittest: true
  adoption: breed
fitness:
  beta: 0.0
  task_weight: 8.0
  exploration_weight: 1.0
  prospective_weight: 4.0
  feedback_weight: 0.0
  progress_weight: 0.0
  credit: all
  prospective: carried
  delivery: first
  feedback: selectors
sampling:
  method: top
  fraction: 0.1
  rank: fitness
  combine: deal
compat:
  truncate_positions: false
  always_true_conditions: false
  adoption_2019: false
  exchange_2019: false
  sample_food_stamps: false
  task_credit_state: false
  pickup_needs_sense: false
  details_2019: false
  handcoded_world_2019: false
sweep: {}
