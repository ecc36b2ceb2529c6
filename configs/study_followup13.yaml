# yaml-language-server: $schema=../docs/config.schema.json
# Issue 17, thirteenth follow-ups: room for the hand-coded tree in the genome as well as in the
# derivation. geese2019 without its minimum generation lifetime, 200 evolving agents, at
# derivation depth 14 (84-88 % of foraging trials on two seeds, study_followup10.yaml and
# study_followup11.yaml) or 16, with genomes of at most 50 codons (the preset's) or 100. The
# hand-coded foraging tree written in the grammar is a genome of 47 codons whose derivation is
# 14 levels deep (docs/RESULTS.md, finding 13): at 50 codons and depth 14 the search space
# holds it with almost no room. The 2 x 2 foraging points hold their own paired control
# (50 codons, depth 14); the nest-maintenance points check the longer genomes there.
# Same protocol and measures as configs/study_evolution.yaml: 64 learning trials (arenas) a
# point; a trial succeeds when its evolving swarm's task score at the end of evolution is
# above 5 %.
#   gebt batch configs/study_followup13.yaml -o results/study_followup13 && gebt plot results/study_followup13
#
# The seed was fixed on 2026-12-24 at 21:06, before any run of this file, after every figure
# of study_followup9 to 12 had been read: they chose these points.
seed: 21101224
record_every: 500
sweep:
  - name: g2019_d14_a200_room
    title: "geese2019 without its lifetime, 200 evolving agents, depth 14 or 16, genomes of at most 50 or 100 codons"
    vary:
      task: [foraging]
      ge.max_depth: [14, 16]
      ge.max_genome_length: [50, 100]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, evolution.agents: 200}
    runs: 1
  - name: g2019_d14_a200_room_nest
    title: "the same with genomes of at most 100 codons, on nest maintenance"
    vary:
      task: [maintenance]
      ge.max_depth: [14, 16]
    set: {arenas: 64, preset: geese2019, ge.min_generation_steps: 0, evolution.agents: 200, ge.max_genome_length: 100}
    runs: 1
