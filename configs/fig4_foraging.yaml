# yaml-language-server: $schema=../docs/config.schema.json
# Figure 4 of the paper, foraging: evolved against hand-coded over the test.
# gebt batch configs/fig4_foraging.yaml --runs 8 --workers 2 && gebt plot results/fig4_foraging
task: foraging
preset: paper
seed: 0
record_every: 250
