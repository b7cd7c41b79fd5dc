# Every test registers with ctest. One folder per part of the product.
find_package(GTest REQUIRED)
include(GoogleTest)
foreach(part runtime sim gps cnn host hil badinput badmm)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
