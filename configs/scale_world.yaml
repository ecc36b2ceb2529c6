# yaml-language-server: $schema=../docs/config.schema.json
# Scaling by one large world: a grid of foraging tiles (each with its hub, site, food and
# 100 agents) that agents can cross: gebt scale configs/scale_world.yaml --mode world
task: foraging
preset: paper
seed: 0
record_every: 1000
world: {tiles: [4, 4]}
evolution: {steps: 200}
test: {steps: 200, runs: 1}
