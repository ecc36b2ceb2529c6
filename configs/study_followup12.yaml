# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, twelfth follow-up: geese2019 without its minimum generation lifetime, depth 14,
# 200 evolving agents (84-88 % of foraging trials on two seeds, study_followup10.yaml and
# study_followup11.yaml), with the stall that gave the most successes in study_followup9.yaml
# (ge.stall_steps 50: 46 against the control's 41 of 64, not beyond chance). One point, on a
# seed of its own, with no paired control on that seed (for lack of time in the session):
# its comparison is with the 200-agent points of the other two seeds. Same protocol and
# measures as configs/study_evolution.yaml.
#   gebt batch configs/study_followup12.yaml -o results/study_followup12 && gebt plot results/study_followup12
#
# The seed was fixed on 2026-12-24 at 20:03, before any run of this file, after every figure
# of study_followup9, 10 and 11 had been read.
seed: 20031224
record_every: 500
sweep:
  - name: g2019_depth14_agents200_stall50
    title: "geese2019 without its lifetime, depth 14, 200 evolving agents, stalling after 50 steps without a fitness gain"
    vary:
      task: [foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 14, evolution.agents: 200, ge.stall_steps: 50}
    runs: 1
