# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, seventeenth follow-up: the paired control that study_followup15.yaml lacked.
# geese2019 without its minimum generation lifetime, depth 14, 200 evolving agents, genomes
# of at most 100 codons, with the paper's P and first delivery, on study_followup15.yaml's
# seed, so that its two variants (P for undelivered loads; net delivery) each have a control
# that differs from them only in the fitness. Foraging only. Same protocol and measures as
# configs/study_evolution.yaml.
#   gebt batch configs/study_followup17.yaml -o results/study_followup17 && gebt plot results/study_followup17
#
# Written on 2026-12-24 at 22:52, before any run of this file, after study_followup15.yaml's
# net-delivery foraging point (57/64) had been read. The seed is not new: it is the seed of
# the runs this one is the control of.
seed: 21371224
record_every: 500
sweep:
  - name: g2019_d14_a200_g100_control
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents, genomes of at most 100 codons (the paper's P and delivery)"
    vary:
      task: [foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, ge.max_genome_length: 100}
    runs: 1
