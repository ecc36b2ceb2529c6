# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, seventh follow-ups: BeTr-GEESE (`preset: betr`) at a derivation depth that holds
# several PPA units. At its own depth limit, 10 (the authors' parameters/forge.txt), a PPA tree
# holds one action (docs/RESULTS.md, finding 13; `gebt grammar ppa_foraging`: 3 at 12, 8 at
# 14). Same protocol and measures as configs/study_evolution.yaml's betr points: 64 learning
# trials (arenas of 50 agents) a point; a trial succeeds when its evolving swarm's task score
# at the end of evolution is above 5 %.
#   gebt batch configs/study_followup7.yaml -o results/study_followup7 && gebt plot results/study_followup7
#
# The seed was fixed on 2026-12-24 at 15:31 (commit 10060c8), before any run of this file, after every figure
# of study_followup{,2,3,4,5}.yaml had been read and before any figure of study_followup6.yaml.
# Before it, two pilots on seed 777 (not a study seed) only checked that such a run starts:
# 64 arenas, 20 steps, at depths 12 and 14.
seed: 15311224
record_every: 500
sweep:
  - name: betr_depth14
    title: "BeTr-GEESE (preset betr, the feedback as released) with derivations up to 14 levels deep (ge.max_depth 14): trees of up to 8 PPA actions"
    vary:
      task: [foraging, maintenance]
    set: {arenas: 64, preset: betr, ge.max_depth: 14}
    runs: 1
