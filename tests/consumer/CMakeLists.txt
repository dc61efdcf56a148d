# SPDX-License-Identifier: GPL-3.0-or-later
#
# A project outside libcatageo that uses it as README.md says, configured
# against the build tree (catageo_DIR=<build>/libcatageo): find_package,
# the exported target, C++17 from the target itself, and README.md's C++
# example as written there (debian/tests/readme_example.cpp must be the
# same). Its tests run the example without and with input files.
cmake_minimum_required(VERSION 3.25)
project(catageo_consumer CXX)
set(CMAKE_CXX_STANDARD 14)  # below what the headers need: the target raises it

find_package(catageo 0.1 REQUIRED)
get_target_property(features catageo::catageo INTERFACE_COMPILE_FEATURES)
if(NOT "cxx_std_17" IN_LIST features)
  message(FATAL_ERROR "catageo::catageo does not ask for C++17 (INTERFACE_COMPILE_FEATURES: ${features})")
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS imgcodecs)

# README.md's one C++ block, and its copy for the Debian package's test
# (which starts with a comment line of its own).
file(READ ${CATAGEO_SOURCE_DIR}/README.md readme)
if(NOT readme MATCHES "```cpp\n([^`]*)```")
  message(FATAL_ERROR "README.md has no C++ example")
endif()
set(example "${CMAKE_MATCH_1}")
file(READ ${CATAGEO_SOURCE_DIR}/debian/tests/readme_example.cpp copy)
string(REGEX REPLACE "^//[^\n]*\n" "" copy "${copy}")
if(NOT copy STREQUAL example)
  message(FATAL_ERROR "debian/tests/readme_example.cpp differs from README.md's example")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp "${example}")
add_executable(readme_example ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp)
target_link_libraries(readme_example PRIVATE catageo::catageo opencv_imgcodecs)

# Without its files the example reports the error and exits 2 (not 134
# from an uncaught exception); with a bundled sample it plans a path.
enable_testing()
set(scene ${CATAGEO_SOURCE_DIR}/data/scenes/obstacles_indoor_parabolic)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/empty ${CMAKE_CURRENT_BINARY_DIR}/robot)
file(COPY_FILE ${scene}.yaml ${CMAKE_CURRENT_BINARY_DIR}/robot/robot.yaml)
file(COPY_FILE ${scene}.png ${CMAKE_CURRENT_BINARY_DIR}/robot/frame.png)
add_test(NAME readme_example_without_files
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:readme_example> -DEXPECT_CODE=2
          "-DEXPECT_ERROR=robot.yaml: cannot open: No such file or directory" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/empty)
add_test(NAME readme_example_on_a_sample
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:readme_example> -DEXPECT_CODE=0 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/robot)
