# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, eighteenth follow-ups: the repeat that study_followup15.yaml's best point lacked.
# On study_followup15.yaml's seed, P for undelivered loads with genomes of at most 100 codons
# (depth 14, 200 evolving agents) succeeded in 59 of 64 foraging trials, against 53 of 64 for
# its paired control (study_followup17.yaml). One seed is not a figure. This file repeats both
# on a new seed, side by side, with the variant's nest-maintenance point, and adds the two
# best changes together: depth 16 with 100 codons (57-58 of 64 on two seeds, pooled 89.8 %)
# with P for undelivered loads, on foraging and nest maintenance.
# Same protocol and measures as configs/study_evolution.yaml.
#   gebt batch configs/study_followup18.yaml -o results/study_followup18 && gebt plot results/study_followup18
#
# The seed was fixed on 2026-12-25 at 00:18, before any run of this file, after every figure
# of study_followup13..17.yaml had been read.
seed: 19001225
record_every: 500
sweep:
  - name: g2019_d14_a200_g100_undelivered
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents, genomes of at most 100 codons: P for undelivered loads only"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, ge.max_genome_length: 100, fitness.prospective: undelivered}
    runs: 1
  - name: g2019_d14_a200_g100_control
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents, genomes of at most 100 codons (the paper's P and delivery)"
    vary:
      task: [foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, ge.max_genome_length: 100}
    runs: 1
  - name: g2019_d16_a200_g100_undelivered
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons: P for undelivered loads only"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100, fitness.prospective: undelivered}
    runs: 1
