# SPDX-License-Identifier: GPL-3.0-or-later
#
# libFuzzer targets, with clang (Debian's clang and libclang-rt-14-dev):
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCATAGEO_BUILD_FUZZERS=ON
# The whole library is then built with -fsanitize=fuzzer-no-link,address,
# undefined (see the top-level CMakeLists.txt). Each target's corpus is
# corpus/<target>; tests/fuzz/run.sh runs them for a bounded time.
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS imgproc imgcodecs)

foreach(target calibration mesh run_image)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE catageo::catageo opencv_imgproc opencv_imgcodecs)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  # Every committed input, once: a regression test of past findings.
  add_test(NAME fuzz_${target}_corpus
    COMMAND fuzz_${target} -runs=0 -timeout=30 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
endforeach()

# The image path runs the same code as `catageo run`.
target_sources(fuzz_run_image PRIVATE ${PROJECT_SOURCE_DIR}/tools/run_frame.cpp ${PROJECT_SOURCE_DIR}/tools/pipeline.cpp)
target_include_directories(fuzz_run_image PRIVATE ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(fuzz_run_image PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(fuzz_run_image PRIVATE CATAGEO_FUZZ_CAMERA="${CMAKE_CURRENT_SOURCE_DIR}/camera_200x150.yaml")

# Seeds of the corpora (committed; rebuilt only by hand).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE opencv_imgproc opencv_imgcodecs)
