# yaml-language-server: $schema=../docs/config.schema.json
# The whole of docs/RESULTS.md in one batch (issue 8): every figure of the paper, both
# presets, swarms of 10x and 100x the paper's size, and 128 independent evolutions per task.
#   gebt batch configs/paper.yaml -o results/paper && gebt plot results/paper
# Groups run the union of their products; identical points are run once (listed in every
# group that has them). Seeds per point: a group's `runs`, the same seeds at every point.
seed: 0
record_every: 250
sweep:
  - name: fig4_evolved_vs_handcoded
    title: "Figure 4: evolved vs hand-coded"
    vary:
      task: [foraging, transport, maintenance]
      preset: [paper, geese2019]
    runs: 4
  - name: fig1_genome_selection
    title: "Figure 1: genome selection (Type I fitness)"
    set: {task: foraging}
    vary:
      ge.genome_selection: [diversity, random, simplified]
    runs: 4
  - name: fig2_fitness_ablation
    title: "Figure 2: fitness ablations (O, O+E, O+P, O+E+P)"
    set: {task: foraging}
    vary:
      fitness:
        - {task_weight: 1, exploration_weight: 0, prospective_weight: 0}
        - {task_weight: 1, exploration_weight: 1, prospective_weight: 0}
        - {task_weight: 1, exploration_weight: 0, prospective_weight: 1}
        - {task_weight: 1, exploration_weight: 1, prospective_weight: 1}
    runs: 4
  - name: fig3_sampling
    title: "Figure 3: behaviour sampling"
    set: {task: foraging}
    vary:
      sampling:
        - {method: best}
        - {method: top, fraction: 0.05}
        - {method: top, fraction: 0.1}
        - {method: top, fraction: 0.2}
        - {method: top, fraction: 0.5}
    runs: 4
  - name: big_swarms
    title: "Swarms of 10x and 100x the paper's size (one large world of task tiles)"
    set: {test.runs: 10}
    vary:
      task: [foraging, transport, maintenance]
      world.tiles: [[5, 2], [10, 10]]
    runs: 1
  - name: evolutions_128
    title: "128 independent evolutions per task (arenas), 10 test runs each"
    set: {arenas: 128, test.runs: 10}
    vary:
      task: [foraging, transport, maintenance]
    runs: 1
