# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, sixteenth follow-up: derivations up to 16 levels and genomes of up to 100 codons,
# with 200 evolving agents, again, on a seed of its own. On study_followup13.yaml's seed this
# point succeeded in 58 of 64 foraging trials (91 %, 81-96 %), as did depth 14 with 50 codons
# there (58 of 64; 56 and 54 of 64 on two other seeds). One point, foraging, no paired control
# on this seed (for lack of time in the session): its comparison is with the depth-14 point's
# three seeds. Same protocol and measures as configs/study_evolution.yaml.
#   gebt batch configs/study_followup16.yaml -o results/study_followup16 && gebt plot results/study_followup16
#
# The seed was fixed on 2026-12-24 at 22:28, before any run of this file, after every
# foraging figure of study_followup13.yaml and study_followup14.yaml had been read: they chose
# this point.
seed: 22301224
record_every: 500
sweep:
  - name: g2019_d16_a200_g100
    title: "geese2019 without its lifetime, depth 16, 200 evolving agents, genomes of at most 100 codons"
    vary:
      task: [foraging]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, ge.max_depth: 16, evolution.agents: 200, ge.max_genome_length: 100}
    runs: 1
