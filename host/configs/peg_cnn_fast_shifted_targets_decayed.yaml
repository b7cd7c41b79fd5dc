# peg_cnn_fast_shifted_selected_tuned.yaml with three more options, beyond the paper
# (tests/badmm/experiments/README.md, "The vertices before the targets"):
#   cnn.selection_targets      8 targets drawn inside the square (none of them a test point) on
#                              which every iteration's network also runs once without noise
#   cnn.selection_rank         vertices_first: the deployed network is the one that placed the
#                              most pegs at the four training vertices (float and int8), then the
#                              most over the vertices and those targets, then ended nearest
#   cnn.final_learning_rate    Adam's step size decays by a half cosine from learning_rate to this
#                              over each policy step (the networks swung less from one iteration
#                              to the next)
# It uses targets between the vertices in training and in the choice, so it is not the paper's
# Table VII protocol, though no test point is used.
# Seeds 1-10 on an AMD EPYC with AVX-512 (2 cores, two runs at once, 17-23 min each, 31 beside
# a CI run): Table VII float 190/200 train and 230/250 test runs, int8 185/200 and 230/250;
# seeds 1, 3, 4, 6 and 10 meet the goal in float and int8, seed 2 in float. (The tuned config on
# the same machine: 180/200 and 205/250, 180/200 and 210/250.)
#   gpsplace train --config host/configs/peg_cnn_fast_shifted_targets_decayed.yaml --seed S --out DIR
#   tests/badmm/experiments/run_table7.sh build/host/bin host/configs/peg_cnn_fast_shifted_targets_decayed.yaml DIR OUT
policy: cnn
task:
  name: peg
  layout: cnn_square             # the 4 vertices of the square are the training conditions
  square_center: [-0.70, -0.16, 0.17]
  square_side: 0.20              # m (paper)
  success_tolerance: 0.01        # m, mean distance of the peg's three reference points
  peg: {radius: 0.03, length: 0.12, clearance: 0.0045, depth: 0.05, block_size: 0.24}  # m
plant:
  physics_dt: 0.001              # s (1 kHz)
  control_period: 0.1            # s per control step
  horizon: 20                    # T (paper)
  camera: {width: 64, height: 64, fx: 83.2, fy: 83.2, cx: 32.0, cy: 32.0, supersampling: 4}  # 200x200 scaled by 0.32
train:
  iterations: 12
  samples_per_condition: 5       # N (paper): 2 noiseless + N-2 noisy runs, N-1 kept
  seed: 1
  threads: 2
  max_increment: 0.1             # rad per control step (safety section of the blob)
cost:                            # eqs. 7-9
  approach: {height: 0.07, steps: 10, weight: 1.0}   # m above the targets, states 1-10
  alpha1: 10.0
  alpha2: 0.1
  rho: 1.0e-5
  weights: paper
  final_weight: 10.0
  action_weight: 0.0
init:
  var: 4.0e-4                    # rad², σ = 0.02 rad per joint increment
dynamics:
  use_prior: true
  prior: {max_samples: 20, min_samples_per_cluster: 40, max_clusters: 20, strength: 1.0}
traj_opt:
  base_kl_step: 0.5
cnn:
  architecture: table_i          # Conv1 12, pool, Conv2 10, joints 12, FC2 20 (64 below), FC3 6
  image_features: soft_argmax    # 2 x 10 feature points instead of the flattened 32 x 32 x 10 map
  softmax_gain: 1.0              # β the softmax starts from (learnt)
  fc1_outputs: 0                 # feature points and joints straight into FC2
  learning_rate: 1.0e-3          # Adam
  final_learning_rate: 1.0e-4    # Adam step at the end of each policy step (half cosine)
  weight_decay: 0.005            # λ of eq. 11
  batch_size: 25
  train_steps: 3000              # Adam steps per policy step
  seed: 1
  image_normalisation: per_channel   # fitted on the first iteration's observations
  precision_weighting: isotropic # s·I: every time step and joint counts the same
  perturbed_states: {per_step: 4, joint_sigma: 0.02, velocity_sigma: 0.2}  # rad, rad/s
  robot_input: target_relative  # all of x, the peg's points against the estimated target
  unread_robot_inputs: joint_angles  # FC2 reads the points and the velocities, not q
  image_to_fc2: true             # FC2 reads the feature points and the robot inputs
  pose_regression: {images_per_iteration: 400, weight: 1000.0, margin: 0.02, pool: 2000, holdout: 100}
  phase_input: true              # t/(T-1) as the last robot input
  shifted_states: {per_episode: 2, margin: 0.0}   # copies per episode; m beyond the square
  fc2_outputs: 64                # Table I: 20
  network_selection: best_training_runs   # the network of the best noiseless vertex runs
  int8_head_bits: 16             # int16 concat and FC2 output in the int8 blob
  selection_targets: 8           # inside targets each network also runs at, once, no noise
  selection_rank: vertices_first # the training vertices first, then the targets, then the distance
  calibration_samples: 200       # observations for the int8 post-training quantisation
  int8_tuning: {steps: 100, learning_rate: 1.0e-5, batch_size: 64, check_every: 50, selection: training_runs}  # int8 blob only
badmm:                           # public GPS algorithm_badmm defaults unless noted
  inner_iterations: 1            # public default 4; 1 keeps an iteration at one policy step
  policy_dual_rate: 0.1          # step of the mean-action multipliers λ_t
  policy_dual_rate_gain: 0.0     # step of the gain multipliers Λ_t
  lg_step: 1.0                   # policy-weight dual step: ν_t += lg_step · KL_t(p ‖ π̂) (public 10)
  initial_weight: 1.0e-4         # ν_t at the start (public 0.01; ν·Quu must stay below the task cost's curvature)
  max_weight: 1.0e-3             # clamp of ν_t (not in the public code; measured: 0.1-100 hold the controllers at 4-15 cm)
  linearisation: {prior_mean_strength: 1.0, prior_pseudo_counts: 40.0, regularization: 1.0e-6}
sampling:
  scheme: epsilon_greedy         # epsilon_greedy (section II.C) | controller (N controller samples)
  epsilon: 0.95
  label_runs: 4                  # CNN episodes per condition and round for the policy step only
