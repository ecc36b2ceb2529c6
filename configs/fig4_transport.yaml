# yaml-language-server: $schema=../docs/config.schema.json
# Figure 4 of the paper, transport: evolved against hand-coded over the test.
# gebt batch configs/fig4_transport.yaml --runs 8 --workers 2 && gebt plot results/fig4_transport
task: transport
preset: paper
seed: 0
record_every: 250
