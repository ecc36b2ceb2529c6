# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, third follow-ups: a derivation depth that holds the hand-coded trees. At
# ge.max_depth 10 (the 2019 code's limit, which this project took as its default) the paper's
# grammar derives no tree with more than 3 actions, and the hand-coded foraging tree (4
# actions, one sequence of 3 conditions) needs 13 levels (docs/RESULTS.md, finding 13). Here
# the limit is 14; the points are configs/study_followup2.yaml's own-credit points within 2
# cells, with no minimum lifetime and with 200 steps of it. Same protocol and measures: 64
# learning trials (arenas) a point; a trial succeeds when its evolving swarm's task score at
# the end of evolution is above 5 %.
#   gebt batch configs/study_followup3.yaml -o results/study_followup3 && gebt plot results/study_followup3
#
# The seed is study_followup2.yaml's, so that each point here pairs with the point there that
# differs only in the depth. It was fixed in this file on 2026-12-24 at 12:36, before any run
# of this file and before any figure of study_followup2.yaml had been read. The groups are in
# the order they are to be run; a group not run is said so in docs/RESULTS.md.
seed: 12241224
record_every: 500
sweep:
  - name: depth14
    title: "Derivations up to 14 levels deep (ge.max_depth 14, against 10): trees with 4 or more actions, as every hand-coded tree has; the credit for the current genome's own work within 2 cells, no minimum lifetime or 200 steps of it, the agents that delivered sampled"
    vary:
      task: [foraging, maintenance]
      ge.lifetime: [0, 200]
    set: {arenas: 64, ge.max_depth: 14, world.exchange_range: 2, fitness.credit: own, sampling.rank: task}
    runs: 1
