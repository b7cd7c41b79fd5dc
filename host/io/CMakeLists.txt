# Host file formats for exchanging arrays with Python tools.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(gpsplace_io STATIC npy.cpp npy_read.cpp)
target_include_directories(gpsplace_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_options(gpsplace_io PRIVATE -Wall -Wextra)
target_link_libraries(gpsplace_io PUBLIC Eigen3::Eigen)
