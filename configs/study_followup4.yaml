# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, fourth follow-ups: configs/study_followup3.yaml's depth-14 foraging point again on a
# seed of its own, and the same point with the paper's credit. Same protocol and measures: 64
# learning trials (arenas) a point; a trial succeeds when its evolving swarm's task score at
# the end of evolution is above 5 %.
#   gebt batch configs/study_followup4.yaml -o results/study_followup4 && gebt plot results/study_followup4
#
# The seed was fixed on 2026-12-24 at 13:19 (commit cdae549), before any run of this file, after the figures of
# study_followup3.yaml had been read: there 8 of 64 depth-14 foraging swarms scored above 0 in
# the static test (up to a median of 42 %), against 0 of 64 at depth 10 on the same seed. This
# file repeats that point, so that its figures are not read off the seed that chose it.
seed: 13211224
record_every: 500
sweep:
  - name: depth14_again
    title: "Derivations up to 14 levels deep (ge.max_depth 14), within 2 cells, the agents that delivered sampled: with the credit for the current genome's own work (study_followup3.yaml's point, on this file's seed) and with the paper's credit"
    vary:
      fitness.credit: [own, all]
    set: {task: foraging, arenas: 64, ge.max_depth: 14, world.exchange_range: 2, sampling.rank: task}
    runs: 1
