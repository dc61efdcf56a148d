# SPDX-License-Identifier: GPL-3.0-or-later
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(catageo_cli
  main.cpp
  cli_common.cpp
  cmd_camera.cpp
  cmd_distance.cpp
  cmd_freespace.cpp
  cmd_map.cpp
  cmd_plan.cpp
  cmd_views.cpp
  cmd_run.cpp
  map_output.cpp
  pipeline.cpp
  run_frame.cpp
)
set_target_properties(catageo_cli PROPERTIES OUTPUT_NAME catageo)
find_package(OpenCV 4 REQUIRED COMPONENTS imgproc imgcodecs videoio)
target_link_libraries(catageo_cli PRIVATE catageo::catageo opencv_imgproc opencv_imgcodecs opencv_videoio
  CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(catageo_cli PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
install(TARGETS catageo_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
