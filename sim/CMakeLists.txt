# ODE simulation of a URDF arm: world, servo, tasks, camera.
add_compile_options(${GPSPLACE_HOST_SANITIZE_OPTIONS})  # empty unless GPSPLACE_SANITIZE (root CMakeLists.txt)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SIM_DEPS REQUIRED IMPORTED_TARGET ode urdfdom yaml-cpp libpng)

add_library(gpsplace_sim STATIC
  chain_model.cpp
  kinematics.cpp
  config_yaml.cpp
  penetration.cpp
  point_ik.cpp
  task.cpp
  task_peg.cpp
  task_book.cpp
  task_hanger.cpp
  ode_world.cpp
  plant.cpp
  triangle_mesh.cpp
  renderer.cpp
  png_writer.cpp
)
target_include_directories(gpsplace_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(gpsplace_sim PUBLIC Eigen3::Eigen PkgConfig::SIM_DEPS)
# The renderer must give the same bits on every IEEE machine: no FMA contraction.
target_compile_options(gpsplace_sim PRIVATE -Wall -Wextra -ffp-contract=off)
target_compile_definitions(gpsplace_sim PUBLIC
  GPSPLACE_SIM_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
