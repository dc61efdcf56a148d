# SPDX-License-Identifier: GPL-3.0-or-later
add_library(catageo SHARED
  src/error.cpp
  src/camera.cpp
  src/calibration.cpp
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
target_compile_options(catageo PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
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

configure_file(${PROJECT_SOURCE_DIR}/cmake/catageo.pc.in
  ${CMAKE_CURRENT_BINARY_DIR}/catageo.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/catageo.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT development)
