# Pentagonal puzzle, 2-parameter study (paper Fig. 9-10, Table II), unassisted arm:
# 1 clan x 10 children x 3 repeats x 12 generations = 1 x 11 x 3 x 12 = 396 attempts a run;
# the paper ran 5 instances (seeds) of 12 generations with 10 child evaluations each.
# Used by: ga_driver and model (a section each, shared keys under /** at the end), e.g.
#   ros2 run masl_ros ga_driver --ros-args --params-file <share>/params/pentagon_puzzle_2param.yaml
#   ros2 run masl_ros model --ros-args --params-file <share>/params/pentagon_puzzle_2param.yaml
# or without ROS: .venv/bin/python -m masl_ros.studies direct params/pentagon_puzzle_2param.yaml --seed 1 --store s.db
# The assisted arm is the same file with -p assist:=model_ranked (10 of candidate_pool children
# evaluated after warmup_generations; the paper's network for this study had 10 hidden neurons).
# Genes: 3 stages, 60 floats (docs/genes.md): stage 0 linear move (0.5 mm, no rotation), stage 1
# spiral into the lip, stage 2 radial search at 5 N, all from pentagon_reference_genes().
# Only stage 2's range_rad (element 46) and speed_rad_s (element 47) evolve. Repeats: the paper
# does not give R for this study; 3 (the valve body used 5) so that a clan's choice is not one
# lucky start offset. beta = 1: the score is time only (Eq. 3).
ga_driver:
  ros__parameters:
    run_id: pentagon_puzzle_2param
    cells: [auto]
    sigma0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.15, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    grandparent: [2.0, 2.0, 2.0, 30.0, 3.0, 0.0, 0.0, 0.0, 1.0, 0.0005, 0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 5.0, 10.0, 60.0, 3.0, 0.003, 0.004, 0.02, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 5.0, 10.0, 60.0, 5.0, 0.0015, 0.6, 1.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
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
    task: pentagon_puzzle
    store_path: masl_trials.db
    gene_lo: [2.0, 0.5, 0.1, 5.0, 0.2, 0.0, -1.0, -1.0, -1.0, 0.0, 0.001, -3.141592653589793, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.1, 5.0, 0.2, 0.0005, 0.0005, 0.001, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 1.0, 0.1, 5.0, 0.2, 0.0005, 0.01, 0.05, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    gene_hi: [2.0, 100.0, 30.0, 150.0, 5.0, 0.0, 1.0, 1.0, 1.0, 0.1, 0.1, 3.141592653589793, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 40.0, 30.0, 150.0, 5.0, 0.03, 0.02, 0.05, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 40.0, 30.0, 150.0, 5.0, 0.03, 3.141592653589793, 6.0, 0.003, 10.0, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    mutable: [false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, false, true, true, false, false, false, false, false, false, false, false, false, false, false, false]
    beta: 1.0
    t_max_s: 10.0
    f_max_n: 50.0
