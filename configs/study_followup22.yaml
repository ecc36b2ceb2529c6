# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, twenty-second follow-ups: the exchange within 1 cell (world.exchange_range: 1).
# Every point of the family the follow-ups explore (geese2019 without its lifetime, 200
# evolving agents, depth 14-16) exchanges with cellmates only, as the preset does, and
# succeeds in 84-88 % of foraging trials pooled over its seeds. In the study itself
# (configs/study_evolution.yaml, the paper preset) exchange within 1 or 2 cells took foraging
# from 0 to 13 and 23 of 64 successes: a genome reaches more agents before its carrier
# breeds again. It has not been tried with the 2019 triggers.
# Point: the family's best pooled one (depth 16, genomes of at most 100 codons, the paper's P
# and first delivery; 224 of 256 foraging trials over four seeds) with world.exchange_range: 1
# and nothing else changed.
# Seeds: those of study_followup20, so that each foraging run has a paired control already
# run that differs from it only in the exchange range (56 and 53 of 64). Then nest
# maintenance on the first of them. In this order.
# Same protocol and measures as configs/study_evolution.yaml.
#   gebt batch configs/study_followup22.yaml -o results/study_followup22 && gebt plot results/study_followup22
#
# Written on 2026-12-25 at 06:09 (tenth session), before any run of this point on these seeds,
# after every figure of study_followup18..21 (foraging) had been read. A pilot on seed 1 (4
# arenas, 1,000 steps; not a figure of the study) checked that the range works with the
# 2019 triggers and what it costs: steps 250-1,000 took 67 s against 82 s for cellmates only
# (range 2: 88 s).
record_every: 500
sweep:
  - name: g2019_d16_a200_g100_range1_s18
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons, exchange within 1 cell, study_followup18's seed"
    vary:
      task: [foraging]
    set: {seed: 19001225, arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100, world.exchange_range: 1}
    runs: 1
  - name: g2019_d16_a200_g100_range1_s19
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons, exchange within 1 cell, study_followup19's seed"
    vary:
      task: [foraging]
    set: {seed: 26001225, arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100, world.exchange_range: 1}
    runs: 1
  - name: g2019_d16_a200_g100_range1_s18_nest
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons, exchange within 1 cell, study_followup18's seed, nest maintenance"
    vary:
      task: [maintenance]
    set: {seed: 19001225, arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100, world.exchange_range: 1}
    runs: 1
