# SPDX-License-Identifier: GPL-3.0-or-later
find_package(GTest REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS ccalib)  # cv::omnidir: an independent reference

add_executable(catageo_tests
  test_camera.cpp
  test_calibration.cpp
  test_metric.cpp
  test_mesh.cpp
  test_eikonal.cpp
  test_eikonal_grid.cpp
  test_freespace.cpp
  test_planning.cpp
  test_views.cpp
  test_occupancy.cpp
  test_stress.cpp
  test_threads.cpp
  test_io.cpp
)
find_package(nlohmann_json 3 REQUIRED)  # the scenes' JSON
target_link_libraries(catageo_tests PRIVATE catageo::catageo opencv_ccalib opencv_calib3d
  nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(catageo_tests PRIVATE
  CATAGEO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  CATAGEO_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/data")
include(GoogleTest)
# A hang fails in ten minutes rather than at ctest's default 25.
gtest_discover_tests(catageo_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

if(CATAGEO_BUILD_TOOLS)
  add_executable(catageo_cli_tests test_cli.cpp test_bad_input.cpp)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(OpenCV 4 REQUIRED COMPONENTS videoio)
  target_link_libraries(catageo_cli_tests PRIVATE catageo::catageo opencv_imgcodecs opencv_imgproc opencv_videoio
    nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(catageo_cli_tests PRIVATE
    CATAGEO_CLI="$<TARGET_FILE:catageo_cli>"
    CATAGEO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    CATAGEO_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/data")
  add_dependencies(catageo_cli_tests catageo_cli)
  gtest_discover_tests(catageo_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  add_test(NAME cli_camera COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_camera_cli.sh
    $<TARGET_FILE:catageo_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
endif()
