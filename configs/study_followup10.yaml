# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, tenth follow-ups: the two changes that each helped geese2019 without its lifetime
# on foraging in study_followup9.yaml (derivations up to 14 levels; 100 evolving agents instead
# of 50), together, and with 200 agents, on a seed of their own. Same protocol and measures as
# configs/study_evolution.yaml: 64 learning trials (arenas) a point; a trial succeeds when its
# evolving swarm's task score at the end of evolution is above 5 %.
#   gebt batch configs/study_followup10.yaml -o results/study_followup10 && gebt plot results/study_followup10
#
# The seed was fixed on 2026-12-24 at 18:37, before any run of this file, after the figures of
# study_followup9.yaml's foraging jobs 0, 2, 4 and 8 had been read (control 41/64, depth 14
# 44/64, own credit 2/64, 100 agents 44/64): they chose these points. The control and depth-14
# points repeat study_followup9.yaml's on this seed, so every point here has a paired control.
seed: 18371224
record_every: 500
sweep:
  - name: g2019_control
    title: "geese2019 without its minimum generation lifetime (finding 11's point), on this seed"
    vary:
      task: [foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0}
    runs: 1
  - name: g2019_depth14
    title: "geese2019 without its lifetime, derivations up to 14 levels deep (ge.max_depth 14)"
    vary:
      task: [foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14}
    runs: 1
  - name: g2019_depth14_agents
    title: "geese2019 without its lifetime, depth 14, 100 or 200 evolving agents instead of 50"
    vary:
      task: [foraging, maintenance]
      evolution.agents: [100, 200]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14}
    runs: 1
