# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, sixth follow-ups: net delivery (fitness.delivery: net, docs/MODEL.md §5), where O
# is the agent's net change to the weight in goal (every entry of an item into its goal
# credits its weight, every pick-up of an item lying there debits it), within 2 cells, with
# and without the credit for the current genome's own work, at depth 10 and 14; and its paired
# controls on this file's seed. Same protocol and measures: 64 learning trials (arenas) a point;
# a trial succeeds when its evolving swarm's task score at the end of evolution is above 5 %.
#   gebt batch configs/study_followup6.yaml -o results/study_followup6 && gebt plot results/study_followup6
#
# Why: within 2 cells the evolving swarms deliver food in 97-98 % of foraging trials, but end
# with little of it in the hub (item 1's measure: 28-41 %), because delivered food is carried
# out again; with the paper's O a genome loses nothing by that, and P for undelivered loads
# (study_followup2.yaml), which only stops paying for it, did not help.
#
# The seed was fixed on 2026-12-24 at 15:15 (commit 76dbd7d), before any run of this file
# and before any run of fitness.delivery: net at all, after every figure of
# study_followup{,2,3,4,5}.yaml had been read. The groups are in the order they are to be
# run; a group not run is said so in docs/RESULTS.md.
seed: 15161224
record_every: 500
sweep:
  - name: net_delivery
    title: "Net delivery (fitness.delivery: net): O credits every entry of an item into its goal and debits every pick-up of an item lying there, with the credit for the current genome's own work, within 2 cells, the agents that delivered sampled"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, world.exchange_range: 2, fitness.credit: own, fitness.delivery: net, sampling.rank: task}
    runs: 1
  - name: own_credit_control
    title: "The credit for the current genome's own work within 2 cells, the agents that delivered sampled, the paper's O (study_followup.yaml's points, on this file's seed): the paired control of net_delivery"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, world.exchange_range: 2, fitness.credit: own, sampling.rank: task}
    runs: 1
  - name: net_delivery_paper_credit
    title: "Net delivery with the paper's credit (any load the agent carries, whichever genome picked it up), within 2 cells, the agents that delivered sampled"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, world.exchange_range: 2, fitness.delivery: net, sampling.rank: task}
    runs: 1
  - name: net_delivery_depth14
    title: "Net delivery with the credit for the current genome's own work at derivations up to 14 levels deep (ge.max_depth 14, study_followup3.yaml's depth), within 2 cells, the agents that delivered sampled"
    vary:
      task: [foraging]
    set: {arenas: 64, ge.max_depth: 14, world.exchange_range: 2, fitness.credit: own, fitness.delivery: net, sampling.rank: task}
    runs: 1
