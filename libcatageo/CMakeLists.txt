# SPDX-License-Identifier: GPL-3.0-or-later
add_library(catageo SHARED
  src/error.cpp
  src/camera.cpp
  src/footprint.cpp
  src/calibration.cpp
  src/mirror_fit.cpp
  src/metric.cpp
  src/mesh.cpp
  src/mesh_cdt.cpp
  src/eikonal.cpp
  src/eikonal_grid.cpp
  src/freespace.cpp
  src/freespace_cues.cpp
  src/planning.cpp
  src/navigator.cpp
  src/views.cpp
  src/occupancy.cpp
  src/io.cpp
  src/image_header.cpp
  src/decode_guard.cpp
)
add_library(catageo::catageo ALIAS catageo)

include(GenerateExportHeader)
generate_export_header(catageo
  BASE_NAME CATAGEO
  EXPORT_FILE_NAME ${CMAKE_CURRENT_BINARY_DIR}/include/catageo/export.hpp)
configure_file(include/catageo/version.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/include/catageo/version.hpp @ONLY)

target_include_directories(catageo
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE src)
# Public headers use OpenCV types only; CGAL and Eigen stay inside the library.
target_link_libraries(catageo
  PUBLIC opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs CGAL::CGAL Eigen3::Eigen yaml-cpp pugixml::pugixml)
# The public headers need C++17 (std::optional): consumers get it from the target.
target_compile_features(catageo PUBLIC cxx_std_17)
target_compile_options(catageo PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
# RelWithDebInfo (the default, the benchmarks' and perf's build) optimises
# the library as Release (the Debian package's build) does, at -O3: 5 % fewer
# instructions per video frame (cachegrind), the same floats to the bit (no
# fast-math: nothing is reassociated, and baseline x86-64 has no FMA).
target_compile_options(catageo PRIVATE
  $<$<AND:$<CONFIG:RelWithDebInfo>,$<CXX_COMPILER_ID:GNU,Clang>>:-O3>)
set_target_properties(catageo PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME catageo)

install(TARGETS catageo EXPORT catageoTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT development
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY include/catageo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT development FILES_MATCHING PATTERN "*.hpp")
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/include/catageo/export.hpp
  ${CMAKE_CURRENT_BINARY_DIR}/include/catageo/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/catageo COMPONENT development)

set(CATAGEO_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/catageo)
install(EXPORT catageoTargets NAMESPACE catageo:: FILE catageoTargets.cmake
  DESTINATION ${CATAGEO_CMAKE_DIR} COMPONENT development)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/catageoConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/catageoConfig.cmake
  INSTALL_DESTINATION ${CATAGEO_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/catageoConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/catageoConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/catageoConfigVersion.cmake
  DESTINATION ${CATAGEO_CMAKE_DIR} COMPONENT development)
# The build tree is a package too, before anything is installed:
# find_package(catageo) with catageo_DIR=<build>/libcatageo finds the same
# config and version files beside targets that point into the build tree.
export(EXPORT catageoTargets NAMESPACE catageo:: FILE ${CMAKE_CURRENT_BINARY_DIR}/catageoTargets.cmake)

configure_file(${PROJECT_SOURCE_DIR}/cmake/catageo.pc.in
  ${CMAKE_CURRENT_BINARY_DIR}/catageo.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/catageo.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT development)
