# Book placement (paper Fig. 4, Tables V and VI): a book into a slot between two partitions of
# a shelf, at three positions with target attitudes 30°, 60° and 90° about the vertical
# (relative to the book's attitude at the start pose).
task:
  name: book
  targets: [[-0.70, -0.16, 0.02], [-0.64, -0.24, 0.02], [-0.76, -0.08, 0.02]]
  attitudes_deg: [30, 60, 90]
  success_tolerance: 0.03        # m
  # The two top reference points sit 15 cm off the book's axis, so the attitude weighs in the
  # cost as much as the position does.
  reference_point_offset: 0.15
  book: {clearance: 0.015}       # m per side in the slot
plant:
  physics_dt: 0.001
  control_period: 0.1
  horizon: 20
train:
  iterations: 20
  samples_per_condition: 5
  seed: 1
  threads: 2
  # A 90° turn of the wrist within 20 steps needs more than 0.1 rad per step (joint 6 may turn
  # 3.14 rad/s, 0.31 rad per 0.1 s step).
  max_increment: 0.25
cost:
  alpha1: 10.0
  alpha2: 0.1
  rho: 1.0e-5
  # Constant weights and a final weight of 1 instead of eq. 8's ramp and ω̃_T = 10: under eq. 8
  # the first steps weigh almost nothing, the arm lowers the book at once and it comes to rest
  # on the partitions before it has turned; with every step weighted alike it turns and crosses
  # above them. Seeds 1-8, slots placed (30° / 60° / 90°): 8 / 8 / 6 here, 7 / 2 / 1 with eq. 8's
  # weights and base_kl_step 0.2 (README, "Design notes").
  weights: constant
  final_weight: 1.0
init:
  var: 2.0e-3                    # rad², σ ≈ 0.045 rad per joint increment
traj_opt:
  base_kl_step: 0.1              # was 0.2; eq. 8's weights at 0.1 place 8 / 6 / 0 of seeds 1-8
