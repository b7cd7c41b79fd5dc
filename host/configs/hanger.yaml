# Hanger (paper Fig. 4): a hanger's hook onto a horizontal rail, constrained in height.
task:
  name: hanger
  targets: [[-0.70, -0.16, 0.33], [-0.70, -0.22, 0.31]]
  success_tolerance: 0.015
plant:
  physics_dt: 0.001
  control_period: 0.1
  horizon: 20
train:
  iterations: 20                 # seeds 1-8 place 15 of 16 rails (10 iterations: 11; README, Status)
  samples_per_condition: 5
  seed: 1
  threads: 2
  max_increment: 0.1
cost:
  alpha1: 10.0
  alpha2: 0.1
  rho: 1.0e-5
  weights: paper
  final_weight: 10.0
init:
  var: 4.0e-4
traj_opt:
  base_kl_step: 0.2
