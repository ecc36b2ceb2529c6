# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, eighth follow-ups: fitness for progress along the delivery chain
# (fitness.progress_weight, docs/MODEL.md §5) with the exchange within 2 cells. The study ran it
# only under the paper's exchange (cellmates only, 352 genetic steps on foraging: nothing to
# select from). Same protocol and measures: 64 learning trials (arenas) a point; a trial
# succeeds when its evolving swarm's task score at the end of evolution is above 5 %.
#   gebt batch configs/study_followup8.yaml -o results/study_followup8 && gebt plot results/study_followup8
#
# Why: within 2 cells a generation lasts about one step on foraging (finding 12), so O, paid
# for a delivery by the genome that picked the load up, almost never pays, and P pays a carrier
# as much for carrying as O for delivering. G pays the genome that runs the carrier now for
# each step the load comes closer to the hub than it ever was. wG 1 is the study's weight; at
# wG 10 a step's G (about 0.2 x 10 for a load of 5 on its 40-unit way) is of the order of the
# P that carrying pays. With the paper's credit G goes to whichever genome carries; with own
# credit only to the genome that picked the load up.
#
# The seed was fixed on 2026-12-24 at 15:33 (commit 2f52c5a), before any run of this file, after the figures of
# study_followup6.yaml's first two jobs (net delivery with own credit) had been read.
# Jobs 0-3 ran that session; job 4 (progress_within_2_own) could not, for lack of time (the core
# went to study_followup7.yaml's BeTr-GEESE run instead), and ran in the next session, from a
# checkout of ce19308, with the seed and points unchanged; docs/RESULTS.md says so.
seed: 15421224
record_every: 500
sweep:
  - name: progress_within_2
    title: "Fitness for progress along the delivery chain (fitness.progress_weight 1 or 10), the paper's credit, within 2 cells, the agents that delivered sampled"
    vary:
      task: [foraging, maintenance]
      fitness.progress_weight: [10, 1]
    set: {arenas: 64, world.exchange_range: 2, sampling.rank: task}
    runs: 1
  - name: progress_within_2_own
    title: "Fitness for progress along the delivery chain (fitness.progress_weight 10) with the credit for the current genome's own work, within 2 cells, the agents that delivered sampled"
    vary:
      task: [foraging]
    set: {arenas: 64, world.exchange_range: 2, fitness.credit: own, fitness.progress_weight: 10, sampling.rank: task}
    runs: 1
