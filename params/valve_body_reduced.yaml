# Valve body, reduced unassisted run: 4 clans x 10 children x 3 repeats x 8 generations = 1056 attempts.
# Used by: ga_driver and model (a section each, shared keys under /** at the end), e.g.
#   ros2 run masl_ros ga_driver --ros-args --params-file <share>/params/valve_body_reduced.yaml
#   ros2 run masl_ros model --ros-args --params-file <share>/params/valve_body_reduced.yaml
# Genes: one spiral stage (docs/genes.md); force_n (1), radius_m (6), speed_m_s (7) and
# turns (8) evolve, the other elements stay at the grandparent's values.
ga_driver:
  ros__parameters:
    run_id: valve_body_reduced
    cells: [auto]
    sigma0: [0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.002, 0.005, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    grandparent: [1.0, 5.0, 10.0, 60.0, 3.0, 0.005, 0.006, 0.02, 6.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    n_clans: 4
    n_children: 10
    n_repeats: 3
    n_generations: 8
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
    hidden_layer_sizes: [20]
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
    task: valve_body
    store_path: masl_trials.db
    gene_lo: [1.0, 1.0, 0.1, 5.0, 0.2, 0.0005, 0.0005, 0.001, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    gene_hi: [1.0, 40.0, 30.0, 150.0, 5.0, 0.03, 0.02, 0.05, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    mutable: [false, true, false, false, false, false, true, true, true, false, false, false, false, false, false, false, false, false, false, false]
    beta: 1.0
    t_max_s: 10.0
    f_max_n: 50.0
