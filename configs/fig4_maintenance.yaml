# yaml-language-server: $schema=../docs/config.schema.json
# Figure 4 of the paper, maintenance: evolved against hand-coded over the test.
# gebt batch configs/fig4_maintenance.yaml --runs 8 --workers 2 && gebt plot results/fig4_maintenance
task: maintenance
preset: paper
seed: 0
record_every: 250
