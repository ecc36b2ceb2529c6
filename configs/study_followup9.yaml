# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, ninth follow-ups: the 2019 triggers without a minimum generation lifetime
# (preset geese2019, ge.min_generation_steps 0), the best foraging point by the task score at
# the end of evolution (docs/RESULTS.md, finding 11: 36/64 = 56 %, 44-68 %, on seed 20261222),
# repeated on a seed of its own and changed one thing at a time. Same protocol and measures as
# configs/study_evolution.yaml: 64 learning trials (arenas of 50 agents) a point; a trial
# succeeds when its evolving swarm's task score at the end of evolution is above 5 %.
#   gebt batch configs/study_followup9.yaml -o results/study_followup9 && gebt plot results/study_followup9
#
# Why these: in finding 11's point 21 of 64 arenas end at 0 and the rest spread from 2 % to
# 86 %, so what separates a learning trial from one that fails is whether the swarm finds a
# delivering tree at all. Each change below bears on that or on keeping the food in the hub:
#   - control: the point itself again, on this seed (every other point pairs with it);
#   - depth14: derivations up to 14 levels (finding 13: at 10 a tree of the 2019 grammar holds
#     at most 3 actions, the hand-coded tree needs 4 and depth 14);
#   - own: O, P and G for the current genome's own loads only (fitness.credit own);
#   - net: O as the agent's net change to the weight in goal (fitness.delivery net);
#   - agents100: 100 evolving agents instead of 50 (twice the density, as the paper's swarm);
#   - stall50: an agent stalls (adds random genomes and breeds) after 50 steps without a
#     fitness gain instead of 100 (ge.stall_steps; this comment corrected after the runs,
#     which it does not change).
# Nest maintenance runs beside each, since issue 17's 90 % target asks for both tasks.
#
# The seed was fixed on 2026-12-24 at 18:15, before any run of this file, after every figure
# of study_followup{,2,...,8}.yaml but study_followup8.yaml's job 4 had been read.
seed: 18151224
record_every: 500
sweep:
  - name: g2019_control
    title: "geese2019 without its minimum generation lifetime (finding 11's point), on this seed"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0}
    runs: 1
  - name: g2019_depth14
    title: "geese2019 without its lifetime, derivations up to 14 levels deep (ge.max_depth 14)"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14}
    runs: 1
  - name: g2019_own
    title: "geese2019 without its lifetime, credit for the current genome's own work (fitness.credit own)"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, fitness.credit: own}
    runs: 1
  - name: g2019_net
    title: "geese2019 without its lifetime, O as the net change to the weight in goal (fitness.delivery net)"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, fitness.delivery: net}
    runs: 1
  - name: g2019_agents100
    title: "geese2019 without its lifetime, 100 evolving agents instead of 50 (evolution.agents 100)"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, evolution.agents: 100}
    runs: 1
  - name: g2019_stall50
    title: "geese2019 without its lifetime, stalling after 50 steps without a fitness gain (ge.stall_steps 50)"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.stall_steps: 50}
    runs: 1
