# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, nineteenth follow-ups: a third seed for the points of study_followup18.yaml, fixed
# at the same time, so that no seed of these points is chosen after seeing a figure of them.
# P for undelivered loads with genomes of at most 100 codons (200 evolving agents) at depth 14
# and depth 16, on foraging, and the depth-14 paired control (the paper's P and delivery).
# It runs after study_followup18.yaml, whatever that file's figures, as far as the session's
# time allows, in this order: the two variants first, the control last.
# Same protocol and measures as configs/study_evolution.yaml.
#   gebt batch configs/study_followup19.yaml -o results/study_followup19 && gebt plot results/study_followup19
#
# The seed was fixed on 2026-12-25 at 00:19, before any run of this file, while the first jobs
# of study_followup18.yaml were running and before any of its figures existed.
seed: 26001225
record_every: 500
sweep:
  - name: g2019_d14_a200_g100_undelivered
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents, genomes of at most 100 codons: P for undelivered loads only"
    vary:
      task: [foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, ge.max_genome_length: 100, fitness.prospective: undelivered}
    runs: 1
  - name: g2019_d16_a200_g100_undelivered
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons: P for undelivered loads only"
    vary:
      task: [foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100, fitness.prospective: undelivered}
    runs: 1
  - name: g2019_d14_a200_g100_control
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents, genomes of at most 100 codons (the paper's P and delivery)"
    vary:
      task: [foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, ge.max_genome_length: 100}
    runs: 1
