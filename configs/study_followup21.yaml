# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, twenty-first follow-ups: keeping the fittest (ge.keep_fittest, a variant of this
# project's own). In the earlier follow-ups' failed foraging trials evolution found the
# behaviour and lost it (arena 17 of study_followup17 held 97 % of the food in the hub at step
# 6,000 and ended at 0.5 %), and GEESE adopts by diversity: an agent whose genome delivers
# gives it up for a child of the same diversity at nearly every genetic step. Here an agent
# whose own genome is strictly fitter than every candidate it gathered keeps it.
# Point: the family's best pooled one, geese2019 without its lifetime, depth 16, 200 evolving
# agents, genomes of at most 100 codons, the paper's P and first delivery (224 of 256 foraging
# trials over four seeds), with keep_fittest on; nothing else changes.
# Seeds: those of study_followup20, so that each foraging run has a paired control already
# run that differs from it only in keep_fittest (56 and 53 of 64). Then nest maintenance on
# the first of them, where every 100-codon point so far succeeded in 64 of 64. In this order.
# Same protocol and measures as configs/study_evolution.yaml.
#   gebt batch configs/study_followup21.yaml -o results/study_followup21 && gebt plot results/study_followup21
#
# Written on 2026-12-25 at 03:48 (ninth session), before any run of keep_fittest, after every
# figure of study_followup18..20 had been read. The seeds are not new: they are the seeds of
# the controls these runs are paired with.
record_every: 500
sweep:
  - name: g2019_d16_a200_g100_keep_s18
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons, keeping the fittest, study_followup18's seed"
    vary:
      task: [foraging]
    set: {seed: 19001225, arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100, ge.keep_fittest: true}
    runs: 1
  - name: g2019_d16_a200_g100_keep_s19
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons, keeping the fittest, study_followup19's seed"
    vary:
      task: [foraging]
    set: {seed: 26001225, arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100, ge.keep_fittest: true}
    runs: 1
  - name: g2019_d16_a200_g100_keep_s18_nest
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons, keeping the fittest, study_followup18's seed, nest maintenance"
    vary:
      task: [maintenance]
    set: {seed: 19001225, arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100, ge.keep_fittest: true}
    runs: 1
