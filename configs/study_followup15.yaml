# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, fifteenth follow-ups: longer genomes with a fitness that stops paying for food
# taken out of the hub. In study_followup13.yaml genomes of up to 100 codons (depth 14, 200
# evolving agents) made every foraging trial deliver (64 of 64 above 5 %), yet 11 ended at
# 5 % or less in the hub, each after delivering 16-84 % of the food: all 11 failures lost food
# they had brought in. study_followup14.yaml tries the two fixes at 50 codons; this file tries
# them at 100 codons, on a seed of its own: P only for loads never delivered
# (fitness.prospective: undelivered), and net delivery (fitness.delivery: net). Each on
# foraging and nest maintenance. No paired control on this seed (for lack of time in the
# session): the comparison is with the 100-codon point of study_followup13.yaml.
# Same protocol and measures as configs/study_evolution.yaml.
#   gebt batch configs/study_followup15.yaml -o results/study_followup15 && gebt plot results/study_followup15
#
# The seed was fixed on 2026-12-24 at 21:34, before any run of this file, after the figures
# of study_followup13.yaml's jobs 0 and 1 (depth 14 with 50 and 100 codons: 58/64 and 53/64)
# had been read and before any figure of study_followup14.yaml existed.
seed: 21371224
record_every: 500
sweep:
  - name: g2019_d14_a200_g100_undelivered
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents, genomes of at most 100 codons: P for undelivered loads only"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, ge.max_genome_length: 100, fitness.prospective: undelivered}
    runs: 1
  - name: g2019_d14_a200_g100_net
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents, genomes of at most 100 codons: net delivery"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, ge.max_genome_length: 100, fitness.delivery: net}
    runs: 1
