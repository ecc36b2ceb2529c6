# yaml-language-server: $schema=../docs/config.schema.json
# Scaling by arenas: K independent copies of the foraging world stepped together.
# gebt scale configs/scale_arenas.yaml --agents 1e3,1e4,1e5,1e6 --mode arenas
task: foraging
preset: paper
seed: 0
record_every: 1000
evolution: {steps: 200}
test: {steps: 200, runs: 1}
