# libcatageo: geodesics, free space and safe paths in catadioptric images.
# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
project(catageo VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Riemannian free space and path planning in catadioptric omnidirectional images"
        HOMEPAGE_URL "https://libcatageo.invalid")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(CATAGEO_BUILD_TOOLS "Build the catageo command-line tool" ON)
option(CATAGEO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CATAGEO_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(CATAGEO_BUILD_PYTHON "Build the Python bindings (pybind11) and their tests" OFF)
option(CATAGEO_BUILD_FUZZERS "Build the libFuzzer targets (clang; the library gets fuzzer, ASan and UBSan instrumentation)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

# Everything from Debian 12's packages; nothing is downloaded.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CGAL 5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp 0.7 REQUIRED)  # Kalibr's YAML is beyond cv::FileStorage's reader
find_package(pugixml 1.11 REQUIRED)  # cv::FileStorage's XML reader crashes on malformed files

if(CATAGEO_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CATAGEO_BUILD_FUZZERS needs clang: CC=clang CXX=clang++ cmake ...")
  endif()
  # Coverage for libFuzzer and sanitizers everywhere, the library included.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(libcatageo)

if(CATAGEO_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(CATAGEO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(CATAGEO_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(CATAGEO_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(CATAGEO_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
