# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, fourteenth follow-ups: do the depth-14 failures on foraging lose food they had
# delivered? Of the 33 failed trials of the 200-agent depth-14 points (study_followup10,
# 11 and 12), 19 had delivered more than 5 % of the food during evolution (up to 89 %) and
# ended at 0-4.5 % in the hub, and in 29 every sampled tree holds both halves of a delivery:
# food they had brought in went out of the hub again. Two variants of this project's own stop
# paying for that (docs/MODEL.md §5): P only for loads never delivered
# (fitness.prospective: undelivered), and net delivery (fitness.delivery: net, a pick-up in
# the hub debits O). Each on foraging and on nest maintenance, at geese2019 without its
# minimum generation lifetime, depth 14, 200 evolving agents, genomes of at most 50 codons.
# Same protocol and measures as configs/study_evolution.yaml.
#   gebt batch configs/study_followup14.yaml -o results/study_followup14 && gebt plot results/study_followup14
#
# The seed is study_followup13.yaml's, on purpose: that file's job 0 (the same point with the
# paper's P and first delivery, on foraging) is the paired control of this file's foraging
# points. It was written on 2026-12-24 at 21:14, before any run of this file and before any
# figure of study_followup13.yaml had been read, after the failed arenas of study_followup10,
# 11 and 12 had been read (counted by a scratch script from their summary.json and
# sampled.json.gz).
seed: 21101224
record_every: 500
sweep:
  - name: g2019_d14_a200_undelivered
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents: P for undelivered loads only"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, fitness.prospective: undelivered}
    runs: 1
  - name: g2019_d14_a200_net
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents: net delivery"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, fitness.delivery: net}
    runs: 1
