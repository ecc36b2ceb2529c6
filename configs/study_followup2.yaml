# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, second follow-ups (docs/RESULTS.md, "Follow-ups with a seed of their own"): P for
# loads not yet delivered (fitness.prospective: undelivered, docs/MODEL.md §5), with and
# without credit for the current genome's own work, within 2 cells, and the own-credit points
# of configs/study_followup.yaml again on this file's seed. Same protocol and measures: 64
# learning trials (arenas) a point; a trial succeeds when its evolving swarm's task score at
# the end of evolution is above 5 %.
#   gebt batch configs/study_followup2.yaml -o results/study_followup2 && gebt plot results/study_followup2
#
# The seed was fixed on 2026-12-24 at 12:22 (commit 64a082f), before any run of this file, after the figures of
# study_followup.yaml's first five jobs had been read (those figures chose these points; this
# seed reports them). The `lifetime` group was added at 12:31 the same day (421ee3b), with the
# seed unchanged and before any run that counts (job 0 had been started at 12:26 and was
# stopped four minutes later and its folder deleted, because the code it ran from was being
# edited; every job runs from a checkout of 421ee3b). The groups
# are in the order they are to be run; a group not run is said so in docs/RESULTS.md.
seed: 12241224
record_every: 500
sweep:
  - name: undelivered_p
    title: "P for loads not yet delivered (fitness.prospective: undelivered): food picked up in a hub, or debris beyond the boundary, earns no P; with the credit for the current genome's own work or the paper's, the exchange within 2 cells, the agents that delivered sampled"
    vary:
      task: [foraging, maintenance]
      fitness.credit: [own, all]
    set: {arenas: 64, world.exchange_range: 2, fitness.prospective: undelivered, sampling.rank: task}
    runs: 1
  - name: own_credit_again
    title: "The credit for the current genome's own work within 2 cells, the agents that delivered sampled (study_followup.yaml's points, on this file's seed): the paired control of undelivered_p"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, world.exchange_range: 2, fitness.credit: own, sampling.rank: task}
    runs: 1
  - name: lifetime
    title: "A minimum generation lifetime under the repository rule (ge.lifetime): a full repository waits until the generation has lasted 50 or 200 steps (the 2019 code's lifetime), so one genome has the time to carry an item to its goal; with the credit for the current genome's own work, within 2 cells, the agents that delivered sampled"
    vary:
      task: [foraging, maintenance]
      ge.lifetime: [50, 200]
    set: {arenas: 64, world.exchange_range: 2, fitness.credit: own, sampling.rank: task}
    runs: 1
