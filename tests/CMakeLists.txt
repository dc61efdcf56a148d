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
  test_decode_guard.cpp
  test_nearest.cpp
  ${PROJECT_SOURCE_DIR}/libcatageo/src/decode_guard.cpp  # internal: tested from its source
  ${PROJECT_SOURCE_DIR}/libcatageo/src/freespace_cues.cpp  # internal: tested from its source
  ${PROJECT_SOURCE_DIR}/libcatageo/src/footprint.cpp  # internal: tested from its source
)
find_package(nlohmann_json 3 REQUIRED)  # the scenes' JSON
target_link_libraries(catageo_tests PRIVATE catageo::catageo opencv_ccalib opencv_calib3d
  nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_include_directories(catageo_tests PRIVATE ${PROJECT_SOURCE_DIR}/libcatageo/src)
target_compile_definitions(catageo_tests PRIVATE
  CATAGEO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  CATAGEO_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/data")
include(GoogleTest)
# A hang fails in ten minutes rather than at ctest's default 25.
gtest_discover_tests(catageo_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

if(CATAGEO_BUILD_TOOLS)
  add_executable(catageo_cli_tests test_cli.cpp test_cli_commands.cpp test_cli_map.cpp test_cli_pictures.cpp
    test_run.cpp test_bad_input.cpp test_cli_robot.cpp)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(OpenCV 4 REQUIRED COMPONENTS videoio)
  target_link_libraries(catageo_cli_tests PRIVATE catageo::catageo opencv_imgcodecs opencv_imgproc opencv_videoio
    nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(catageo_cli_tests PRIVATE
    CATAGEO_CLI="$<TARGET_FILE:catageo_cli>"
    CATAGEO_SMALL_CAMERA="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/camera_200x150.yaml"
    CATAGEO_SMALL_IMAGE="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/run_image/hall.png"
    CATAGEO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    CATAGEO_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/data")
  add_dependencies(catageo_cli_tests catageo_cli)
  gtest_discover_tests(catageo_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  add_test(NAME cli_camera COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_camera_cli.sh
    $<TARGET_FILE:catageo_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
endif()

# find_package(catageo) against this build tree, from a project of its own
# (with this build's flags: a sanitizer build's library needs its runtime).
add_test(NAME build_tree_consumer
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer
          ${CMAKE_CURRENT_BINARY_DIR}/consumer --build-generator ${CMAKE_GENERATOR}
          --build-options -Dcatageo_DIR=${PROJECT_BINARY_DIR}/libcatageo -DCATAGEO_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                          "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
          --test-command ${CMAKE_CTEST_COMMAND} --output-on-failure)
set_tests_properties(build_tree_consumer PROPERTIES TIMEOUT 600)
