# yaml-language-server: $schema=../docs/config.schema.json
# Issue 14: the preset that matches the 2019 code's outcomes, geese2019-exact (every compat
# switch on, docs/WORLD.md), as the 2019 scripts ran it: 50 evolving agents (foraging), one
# 5000-step test of 100 agents per evolution. Every arena is one evolution, tested on its own.
#   gebt batch configs/geese2019_exact.yaml -o results/geese2019_exact && gebt plot results/geese2019_exact
# The hand-coded baseline in the 2019 hand-coded script's world, ten runs:
#   gebt simulate configs/geese2019_exact.yaml --bt handcoded --runs 10
# The seed is fixed here, before any run.
task: foraging
preset: geese2019-exact
seed: 2019
record_every: 500
sweep:
  - name: foraging
    title: "geese2019-exact, foraging: 32 evolutions"
    set: {task: foraging, arenas: 32}
    vary: {preset: [geese2019-exact]}
    runs: 1
  - name: transport_maintenance
    title: "geese2019-exact, cooperative transport and nest maintenance: 16 evolutions each"
    set: {arenas: 16}
    vary: {task: [transport, maintenance]}
    runs: 1
