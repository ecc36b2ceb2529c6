# yaml-language-server: $schema=../docs/config.schema.json
# Figure 3 of the paper: behaviour sampling, the best agent against top fractions (foraging).
task: foraging
preset: paper
seed: 0
record_every: 250
sweep:
  sampling:
    - {method: best}
    - {method: top, fraction: 0.05}
    - {method: top, fraction: 0.1}
    - {method: top, fraction: 0.2}
    - {method: top, fraction: 0.5}
