# yaml-language-server: $schema=../docs/config.schema.json
# Figure 2 of the paper: which fitness types are needed (foraging). Task only, task +
# exploration, task + prospective, all three (paper Eq. 1 with the weights of O, E, P).
task: foraging
preset: paper
seed: 0
record_every: 250
sweep:
  fitness:
    - {task_weight: 1, exploration_weight: 0, prospective_weight: 0}
    - {task_weight: 1, exploration_weight: 1, prospective_weight: 0}
    - {task_weight: 1, exploration_weight: 0, prospective_weight: 1}
    - {task_weight: 1, exploration_weight: 1, prospective_weight: 1}
