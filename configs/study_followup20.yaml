# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, twentieth follow-ups: the paired controls of the depth-16 points of
# study_followup18.yaml and study_followup19.yaml. Depth 16 with genomes of at most 100 codons
# (200 evolving agents), with the paper's P and first delivery, has the best pooled foraging
# figure so far (58 and 57 of 64 on two seeds, study_followup13 and 16). Here it runs on the
# seeds of study_followup18 and 19, where the same point with P for undelivered loads ran, so
# that each of those has a control that differs from it only in P, and the point has a third
# and a fourth seed. Foraging only, in this order.
# Same protocol and measures as configs/study_evolution.yaml.
#   gebt batch configs/study_followup20.yaml -o results/study_followup20 && gebt plot results/study_followup20
#
# Written on 2026-12-25 at 01:19, before any run of this file, after every figure of
# study_followup18.yaml had been read (its depth-16 point with P for undelivered loads: 51 of
# 64) and before any figure of study_followup19.yaml existed. The seeds are not new: they are
# the seeds of the runs these are the controls of.
record_every: 500
sweep:
  - name: g2019_d16_a200_g100_control_s18
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons (the paper's P and delivery), study_followup18's seed"
    vary:
      task: [foraging]
    set: {seed: 19001225, arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100}
    runs: 1
  - name: g2019_d16_a200_g100_control_s19
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons (the paper's P and delivery), study_followup19's seed"
    vary:
      task: [foraging]
    set: {seed: 26001225, arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100}
    runs: 1
