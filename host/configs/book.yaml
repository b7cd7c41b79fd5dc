# Book placement (paper Fig. 4, Tables V and VI): a book into a slot between two partitions of
# a shelf, at three positions with target attitudes 30°, 60° and 90° about the vertical.
task:
  name: book
  targets: [[-0.70, -0.16, 0.02], [-0.64, -0.24, 0.02], [-0.76, -0.08, 0.02]]
  attitudes_deg: [30, 60, 90]
  success_tolerance: 0.03
plant:
  physics_dt: 0.001
  control_period: 0.1
  horizon: 20
train:
  iterations: 10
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
