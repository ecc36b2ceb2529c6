# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, fifth follow-ups: how often the depth-14 own-credit foraging point of
# configs/study_followup4.yaml evolves a swarm that forages in the static test, on two more
# seeds (runs: 2 derives them from the seed below). Same protocol and measures.
#   gebt batch configs/study_followup5.yaml -o results/study_followup5 && gebt plot results/study_followup5
#
# The seed was fixed on 2026-12-24 at 14:26 (commit 0467190), before any run of this file, after every figure
# of study_followup4.yaml had been read (one of its 64 swarms scored a static median of 99 %).
# The second seed, 14281225, crashed at its start on the uniform_tree bug fixed in ae60a92; it ran
# on 2026-12-24 at 15:08 from a checkout of c2c9408 (the same command, resuming the batch).
seed: 14281224
record_every: 500
sweep:
  - name: depth14_more_seeds
    title: "Derivations up to 14 levels deep, the credit for the current genome's own work within 2 cells, the agents that delivered sampled (study_followup4.yaml's point) on two more seeds"
    vary:
      task: [foraging]
    set: {arenas: 64, ge.max_depth: 14, world.exchange_range: 2, fitness.credit: own, sampling.rank: task}
    runs: 2
