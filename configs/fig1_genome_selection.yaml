# yaml-language-server: $schema=../docs/config.schema.json
# Figure 1 of the paper: the genome-selection fitness (Type I) on foraging.
# gebt batch configs/fig1_genome_selection.yaml --runs 8 --workers 2 && gebt plot results/fig1_genome_selection
task: foraging
preset: paper
seed: 0
record_every: 250
sweep:
  ge.genome_selection: [diversity, random, simplified]
