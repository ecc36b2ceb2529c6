# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, eleventh follow-ups: geese2019 without its minimum generation lifetime, derivations
# up to 14 levels, 200 evolving agents (again, on a seed of its own) and 400, on foraging.
# Same protocol and measures as configs/study_evolution.yaml: 64 learning trials (arenas) a
# point; a trial succeeds when its evolving swarm's task score at the end of evolution is
# above 5 %.
#   gebt batch configs/study_followup11.yaml -o results/study_followup11 && gebt plot results/study_followup11
#
# The seed was fixed on 2026-12-24 at 19:06, before any run of this file, after every figure of
# study_followup9.yaml and the figures of study_followup10.yaml's job 3 (depth 14, 200 agents,
# foraging: 56/64 = 88 %, 77-94 %) had been read: they chose these points. The 200-agent point
# repeats that one on this seed; the 400-agent point asks whether more agents go on helping.
seed: 19061224
record_every: 500
sweep:
  - name: g2019_depth14_agents
    title: "geese2019 without its lifetime, depth 14, 200 or 400 evolving agents instead of 50"
    vary:
      task: [foraging]
      evolution.agents: [200, 400]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14}
    runs: 1
