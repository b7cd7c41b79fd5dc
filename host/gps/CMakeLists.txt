# Guided-policy-search mathematics: dynamics fit (GMM prior + NIW), placement cost,
# KL-constrained LQG trajectory optimisation, initial controller. Eigen only.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(gpsplace_gps STATIC
  status.cpp
  sample_batch.cpp
  gmm.cpp
  dynamics_prior_gmm.cpp
  dynamics_fit.cpp
  time_weights.cpp
  cost_placement.cpp
  cost_expansion.cpp
  quadratic_cost.cpp
  linear_gaussian_policy.cpp
  lqg_backward.cpp
  lqg_forward.cpp
  trajectory_kl.cpp
  traj_opt_kl.cpp
  step_adjust.cpp
  init_controller.cpp
)
# Headers are included as "gps/<name>.hpp" from host code.
target_include_directories(gpsplace_gps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_options(gpsplace_gps PRIVATE -Wall -Wextra)
target_link_libraries(gpsplace_gps PUBLIC Eigen3::Eigen)
