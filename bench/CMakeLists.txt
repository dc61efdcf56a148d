# SPDX-License-Identifier: GPL-3.0-or-later
# Benchmarks and accuracy tables: built with -DCATAGEO_BUILD_BENCHMARKS=ON,
# never run as tests (timings on shared machines are noise for a test).
find_package(benchmark REQUIRED)

add_executable(catageo_bench_eikonal bench_eikonal.cpp)
target_link_libraries(catageo_bench_eikonal PRIVATE catageo::catageo benchmark::benchmark)
target_include_directories(catageo_bench_eikonal PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(catageo_bench_eikonal PRIVATE
  CATAGEO_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/data")

add_executable(catageo_accuracy_tables accuracy_tables.cpp)
target_link_libraries(catageo_accuracy_tables PRIVATE catageo::catageo opencv_imgproc)
target_include_directories(catageo_accuracy_tables PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(catageo_accuracy_tables PRIVATE
  CATAGEO_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/data")

add_executable(catageo_bench_run bench_run.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(catageo_bench_run PRIVATE catageo::catageo opencv_imgcodecs nlohmann_json::nlohmann_json)
target_compile_definitions(catageo_bench_run PRIVATE CATAGEO_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/data")

add_executable(catageo_freespace_tables freespace_tables.cpp)
target_link_libraries(catageo_freespace_tables PRIVATE catageo::catageo opencv_imgcodecs nlohmann_json::nlohmann_json)
target_compile_definitions(catageo_freespace_tables PRIVATE CATAGEO_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/data")
