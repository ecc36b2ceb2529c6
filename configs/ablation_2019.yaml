# yaml-language-server: $schema=../docs/config.schema.json
# Issue 14: which of the 2019 code's choices produce its numbers. Every row is one point:
# 16 independent evolutions (arenas) of the geese2019 setup with one test of 100 agents each,
# the compat switches named by the row on and the others off (docs/WORLD.md, COMPAT2019.md).
#   gebt batch configs/ablation_2019.yaml -o results/ablation_2019 && gebt plot results/ablation_2019
# The seed is fixed here, before any run; summary.md's seed-level table (evolutions) gives each
# row's median, IQR, fraction above 0 and Mann-Whitney U against clean.
task: foraging
preset: geese2019
seed: 2019
arenas: 16
record_every: 500
test: {runs: 1, agents: 100}
sweep:
  - name: foraging
    title: "The 2019 code's switches on foraging (16 evolutions a row)"
    set: {task: foraging}
    vary:
      compat:
        clean: {}
        truncate_positions: {truncate_positions: true}
        always_true_conditions: {always_true_conditions: true}
        adoption_2019: {adoption_2019: true}
        exchange_2019: {exchange_2019: true}
        sample_food_stamps: {sample_food_stamps: true}
        task_credit_state: {task_credit_state: true}
        pickup_needs_sense: {pickup_needs_sense: true}
        details_2019: {details_2019: true}
        handcoded_world_2019: {handcoded_world_2019: true}
        truncate+leaves+adoption: {truncate_positions: true, always_true_conditions: true, adoption_2019: true}
        all: {truncate_positions: true, always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_truncate_positions: {always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_always_true_conditions: {truncate_positions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_adoption_2019: {truncate_positions: true, always_true_conditions: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_exchange_2019: {truncate_positions: true, always_true_conditions: true, adoption_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_sample_food_stamps: {truncate_positions: true, always_true_conditions: true, adoption_2019: true, exchange_2019: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_task_credit_state: {truncate_positions: true, always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_pickup_needs_sense: {truncate_positions: true, always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, details_2019: true, handcoded_world_2019: true}
        all_but_details_2019: {truncate_positions: true, always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, handcoded_world_2019: true}
        all_but_handcoded_world_2019: {truncate_positions: true, always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true}
    runs: 1
  - name: transport
    title: "The 2019 code's switches on cooperative transport"
    set: {task: transport}
    vary:
      compat:
        clean: {}
        all: {truncate_positions: true, always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_truncate_positions: {always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_always_true_conditions: {truncate_positions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_adoption_2019: {truncate_positions: true, always_true_conditions: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
    runs: 1
  - name: maintenance
    title: "The 2019 code's switches on nest maintenance"
    set: {task: maintenance}
    vary:
      compat:
        clean: {}
        all: {truncate_positions: true, always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_truncate_positions: {always_true_conditions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_always_true_conditions: {truncate_positions: true, adoption_2019: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
        all_but_adoption_2019: {truncate_positions: true, always_true_conditions: true, exchange_2019: true, sample_food_stamps: true, task_credit_state: true, pickup_needs_sense: true, details_2019: true, handcoded_world_2019: true}
    runs: 1
