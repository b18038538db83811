# Sun gear study (paper Fig. 11-12, Table III), unassisted arm:
# 1 clan x 10 children x 3 repeats x 12 generations = 1 x 11 x 3 x 12 = 396 attempts a run;
# the paper ran the assisted and the unassisted GA (5 instances: seeds 1-5 here) and does
# not give the budget; this is the puzzle 2-parameter study's.
# Used by: ga_driver and model (a section each, shared keys under /** at the end), e.g.
#   ros2 run masl_ros ga_driver --ros-args --params-file <share>/params/sun_gear.yaml -p seed:=1
#   ros2 run masl_ros model --ros-args --params-file <share>/params/sun_gear.yaml
# or without ROS: .venv/bin/python -m masl_ros.studies direct params/sun_gear.yaml --seed 1 --store s.db
# The assisted arm is the same file with -p assist:=model_ranked (10 of candidate_pool children
# evaluated after warmup_generations, as in the puzzle studies).
# Genes: 2 stages, 40 floats (docs/genes.md), from sun_gear_reference_genes(): stage 0 spiral
# at 5 N into the hub's opening, stage 1 rotational search at 5 N into the mesh. Evolving: the
# circular (spiral) search radius_m (element 6) and speed_m_s (7), its 8 turns locked, and the
# rotational search range_rad (26) and speed_rad_s (27). beta = 1: the score is time only (Eq. 3).
ga_driver:
  ros__parameters:
    run_id: sun_gear
    cells: [auto]
    sigma0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0005, 0.004, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    grandparent: [1.0, 5.0, 10.0, 60.0, 3.0, 0.0025, 0.002, 0.01, 8.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 5.0, 10.0, 60.0, 3.0, 0.0025, 0.25, 0.5, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    n_clans: 1
    n_children: 10
    n_repeats: 3
    n_generations: 12
    lambda_s: 1.0
    lambda_f: 0.85
    seed: 1
    common_offsets: false
    attempt_timeout_s: 60.0
    assist: none
    warmup_generations: 3
    candidate_pool: 1000
model:
  ros__parameters:
    hidden_layer_sizes: [10]
    max_epochs: 5000
    solver: lbfgs
    seed: 0
    refit_policy: every_generation
    min_sequences: 5
    grid_step: 0.1
    filter_half_width: 1
# Shared by both nodes; last, so that `-p name:=value` on the command line overrides any
# value of this file (rcl applies node entries in the order they first appear).
/**:
  ros__parameters:
    task: sun_gear
    store_path: masl_trials.db
    gene_lo: [1.0, 1.0, 0.1, 5.0, 0.2, 0.0005, 0.0005, 0.001, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 1.0, 0.1, 5.0, 0.2, 0.0005, 0.01, 0.05, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    gene_hi: [1.0, 40.0, 30.0, 150.0, 5.0, 0.03, 0.02, 0.05, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 40.0, 30.0, 150.0, 5.0, 0.03, 3.141592653589793, 6.0, 0.003, 10.0, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    mutable: [false, false, false, false, false, false, true, true, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, true, true, false, false, false, false, false, false, false, false, false, false, false, false]
    beta: 1.0
    t_max_s: 10.0
    f_max_n: 50.0
