# Peg insertion (paper Table II, Fig. 4): a cylindrical peg held by the flange into a hole in a
# block, at four target positions, one linear-Gaussian controller per position.
task:
  name: peg
  # Anchor (peg tip) targets, base frame, m: the hole bottoms, 6–21 cm apart.
  targets: [[-0.70, -0.16, 0.17], [-0.62, -0.22, 0.17], [-0.78, -0.08, 0.17], [-0.66, -0.02, 0.17]]
  success_tolerance: 0.01        # m, mean distance of the peg's three reference points
  peg: {radius: 0.02, length: 0.12, clearance: 0.003, depth: 0.05}
plant:
  physics_dt: 0.001              # s (1 kHz)
  control_period: 0.1            # s per control step
  horizon: 20                    # T (paper)
train:
  iterations: 15
  samples_per_condition: 5       # N (paper)
  seed: 1
  threads: 2
  max_increment: 0.1             # rad per control step (safety section of the blob)
cost:                            # eqs. 7-9
  alpha1: 10.0
  alpha2: 0.1
  rho: 1.0e-5
  weights: paper                 # paper | linear | constant
  final_weight: 10.0             # ω̃_T
  action_weight: 0.0
init:
  var: 4.0e-4                    # rad², σ = 0.02 rad per joint increment
dynamics:
  use_prior: true
  prior: {max_samples: 20, min_samples_per_cluster: 40, max_clusters: 20, strength: 1.0}
traj_opt:
  base_kl_step: 0.5
