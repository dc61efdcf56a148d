# SPDX-License-Identifier: GPL-3.0-or-later
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(catageo_cli
  main.cpp
  cli_common.cpp
  cmd_camera.cpp
  cmd_distance.cpp
)
set_target_properties(catageo_cli PROPERTIES OUTPUT_NAME catageo)
target_link_libraries(catageo_cli PRIVATE catageo::catageo CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(catageo_cli PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
install(TARGETS catageo_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
