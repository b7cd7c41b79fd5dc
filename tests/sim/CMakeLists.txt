# Tests of the simulation: URDF loading, kinematics, ODE plant, tasks, camera, YAML config, CLI.
add_executable(test_sim
  test_kinematics.cpp
  test_plant.cpp
)
target_link_libraries(test_sim PRIVATE gpsplace_sim GTest::gtest_main)
target_compile_options(test_sim PRIVATE -Wall -Wextra)
gtest_discover_tests(test_sim DISCOVERY_TIMEOUT 60)
