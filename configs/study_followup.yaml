# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, follow-ups of configs/study_evolution.yaml (docs/RESULTS.md, "What makes
# decentralised evolution work", the last paragraph): combinations of that study's best
# points by the weight delivered, with a seed of their own. Same protocol and measures:
# 64 learning trials (arenas) a point, a trial succeeds when its evolving swarm's task score
# at the end of evolution is above 5 %.
#   gebt batch configs/study_followup.yaml -o results/study_followup && gebt plot results/study_followup
#
# The seed was fixed on 2026-12-24 at 09:22, before any run of this file and after every
# figure of study_evolution.yaml had been read (those figures chose these points; this seed
# reports them). The `own_credit` group was added at 09:36 the same day (its sampling.rank at
# 09:42), with the seed unchanged and before any run of this file. The groups are in the
# order they are to be run; a group not run is said so in docs/RESULTS.md.
seed: 20261224
record_every: 500
sweep:
  - name: own_credit
    title: "Credit for the current genome's own work (fitness.credit: own): a load an earlier genome of the agent picked up earns nothing; the agents that delivered sampled (against study_evolution.yaml's sample_by_task points, which differ only in the credit); the paper's exchange and within 2 cells"
    vary:
      task: [maintenance, foraging]
      world.exchange_range: [0, 2]
    set: {arenas: 64, fitness.credit: own, sampling.rank: task}
    runs: 1
  - name: range2_trigger2
    title: "The exchange within 2 cells, breeding at 2 genomes received (each the best by the weight delivered on one task)"
    vary:
      task: [maintenance, foraging]
    set: {arenas: 64, world.exchange_range: 2, ge.trigger: 2}
    runs: 1
  - name: range3
    title: "The paper's exchange within 3 cells"
    vary:
      task: [maintenance, foraging]
    set: {arenas: 64, world.exchange_range: 3}
    runs: 1
  - name: lifetime0_range2
    title: "The 2019 triggers without a minimum generation lifetime, exchange within 2 cells"
    vary:
      task: [maintenance, foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, world.exchange_range: 2}
    runs: 1
