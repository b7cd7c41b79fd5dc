# `gpsplace reproduce`: the paper's experiments as child `gpsplace` processes, and the report.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(gpsplace_reproduce STATIC job_pool.cpp lg_experiments.cpp cnn_experiments.cpp report_writer.cpp)
target_include_directories(gpsplace_reproduce PUBLIC ${PROJECT_SOURCE_DIR}/host)
target_compile_options(gpsplace_reproduce PRIVATE -Wall -Wextra)
target_link_libraries(gpsplace_reproduce PUBLIC gpsplace_train yaml-cpp nlohmann_json::nlohmann_json)
