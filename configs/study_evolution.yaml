# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, "What makes decentralised evolution work": how often a learning trial succeeds.
# Every arena is one learning trial with a seed of its own (derived from `seed`); a trial
# succeeds when its evolving swarm's task score at the end of evolution is above 5 %
# (summary.json evolution.arenas[*].learning_success). 64 trials a point on foraging and nest
# maintenance, 32 on transport; the static test compares the sampled trees with the
# hand-coded tree in the same worlds.
#   gebt batch configs/study_evolution.yaml -o results/study && gebt plot results/study
#
# The seed was fixed on 2026-12-22, before any run of this file. The whole batch ran in one go
# on 2026-12-24 in 6,513 s on a 2-core AMD EPYC VM (docs/RESULTS.md). Before it ran, a pilot on
# the 2-core VM (gebt evolve configs/foraging.yaml --steps 2000 --arenas 8 --set preset=betr
# --set test.runs=2 --set test.steps=100) takes 45 s for 176,231 genetic steps since the
# host's loops were compiled (67 s before, side by side; the 151 s first quoted here was most
# likely a cold kernel cache). If the cost grows with arenas and steps, one 64-arena betr point of
# 12,000 steps takes about 35 minutes, and the batch's five betr points (four of 64 arenas,
# one of 32) alone about 2.6 hours: still over issue 17's 2 hours, now on the device step as
# much as on the host (an estimate, not measured).
# Fitness for progress along the delivery chain (fitness.progress_weight, docs/MODEL.md §5) was
# built and added as the `progress` group on 2026-12-22 after the seed was fixed, before any
# run of it; the seed did not change. The `sample_by_task` group (sampling.rank: task) was
# added at 13:25 the same day, after 9 jobs had finished; see its title.
seed: 20261222
record_every: 500
sweep:
  - name: presets
    title: "The paper, the 2019 code, its exact replica and BeTr-GEESE (both feedback switches)"
    vary:
      task: [foraging, maintenance]
      preset: [paper, geese2019, geese2019-exact, betr]
    set: {arenas: 64}
    runs: 1
  - name: betr_intended
    title: "BeTr-GEESE with the feedback it intended (postconditions, constraints)"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: betr, fitness.feedback: intended}
    runs: 1
  - name: transport
    title: "Cooperative transport (betr: by analogy)"
    vary:
      preset: [paper, geese2019, geese2019-exact, betr]
    set: {task: transport, arenas: 32}
    runs: 1
  - name: fittest_met
    title: "Social learning: adopt the fittest genome met, mutated (ge.adoption: fittest; added after the seed was fixed, before any of its runs)"
    vary:
      task: [foraging, maintenance]
      ge.exchange: [repository, storage]
    set: {arenas: 64, ge.adoption: fittest}
    runs: 1
  - name: exchange_range
    title: "The paper's exchange within 1 or 2 cells"
    vary:
      task: [foraging, maintenance]
      world.exchange_range: [1, 2]
    set: {arenas: 64}
    runs: 1
  - name: trigger
    title: "The paper's trigger: 2 or 20 genomes received"
    vary:
      task: [foraging, maintenance]
      ge.trigger: [2, 20]
    set: {arenas: 64}
    runs: 1
  - name: generation_lifetime
    title: "The 2019 code's minimum generation lifetime: none or 800 steps"
    vary:
      task: [foraging, maintenance]
      ge.min_generation_steps: [0, 800]
    set: {arenas: 64, preset: geese2019}
    runs: 1
  - name: density
    title: "The paper's swarm in a quarter of the area (4x the density)"
    vary:
      task: [foraging]
    set: {arenas: 64, world.size: [50, 50], world.sites: [{position: [15, -15], radius: 5}]}
    runs: 1
  - name: progress
    title: "Progress along the delivery chain: Eq. 1 plus G (fitness.progress_weight 1), alone and with fittest adoption (added after the seed was fixed, before any of its runs)"
    vary:
      task: [foraging, maintenance]
      ge.adoption: [breed, fittest]
    set: {arenas: 64, fitness.progress_weight: 1}
    runs: 1
  - name: sample_by_task
    title: "Sampling the agents that delivered (sampling.rank: task) instead of the fittest; added at 13:25 on 2026-12-22, after the first 9 jobs had finished: with the same seed, each evolution is that of the point without it, so only the sampled trees differ (a follow-up, and said so)"
    vary:
      task: [foraging, maintenance]
      world.exchange_range: [0, 2]
    set: {arenas: 64, sampling.rank: task}
    runs: 1
