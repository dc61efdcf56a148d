# SPDX-License-Identifier: GPL-3.0-or-later
#
# The Python package catageo: the pybind11 extension catageo._catageo, its
# __init__.py and type stubs. Built into ${CMAKE_CURRENT_BINARY_DIR}/catageo
# so that PYTHONPATH=<build>/python imports it from the build tree.

# Debian's own interpreter, the one python3-numpy, python3-pytest and
# pybind11 are packaged for, rather than whichever python3 is first on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the bindings are for")
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)  # with Python3 found first: FindPython mode

# Debian's layout (dist-packages, shared by all Python 3 versions) under
# /usr; elsewhere the interpreter's own versioned dist-packages.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_catageo_python_dir lib/python3/dist-packages)
else()
  set(_catageo_python_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(CATAGEO_PYTHON_INSTALL_DIR ${_catageo_python_dir} CACHE STRING
    "Where the catageo package is installed, relative to the prefix")

# NO_EXTRAS: no LTO and no stripping; the packaging strips (with debug symbols).
pybind11_add_module(catageo_python MODULE NO_EXTRAS
  src/module.cpp
  src/ndarray.cpp
  src/error.cpp
  src/camera.cpp
  src/calibration.cpp
  src/metric.cpp
  src/mesh.cpp
  src/eikonal.cpp
  src/freespace.cpp
  src/planning.cpp
  src/navigator.cpp
  src/views.cpp
  src/occupancy.cpp
  src/io.cpp
)
target_link_libraries(catageo_python PRIVATE catageo::catageo)
target_compile_options(catageo_python PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
set_target_properties(catageo_python PROPERTIES
  OUTPUT_NAME _catageo
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/catageo)

set(CATAGEO_PYTHON_FILES __init__.py __init__.pyi _catageo.pyi py.typed)
foreach(f IN LISTS CATAGEO_PYTHON_FILES)
  configure_file(catageo/${f} ${CMAKE_CURRENT_BINARY_DIR}/catageo/${f} COPYONLY)
  list(APPEND _catageo_python_sources catageo/${f})
endforeach()

install(TARGETS catageo_python
  LIBRARY DESTINATION ${CATAGEO_PYTHON_INSTALL_DIR}/catageo COMPONENT python)
install(FILES ${_catageo_python_sources}
  DESTINATION ${CATAGEO_PYTHON_INSTALL_DIR}/catageo COMPONENT python)

if(CATAGEO_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest"
                  RESULT_VARIABLE _catageo_pytest OUTPUT_QUIET ERROR_QUIET)
  if(NOT _catageo_pytest EQUAL 0)
    message(FATAL_ERROR "The Python tests need numpy and pytest for ${Python3_EXECUTABLE}: "
                        "apt-get install python3-numpy python3-pytest (or -DCATAGEO_BUILD_TESTS=OFF)")
  endif()
  # One ctest per test file; the timing test runs alone (it measures threads).
  file(GLOB _catageo_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t IN LISTS _catageo_python_tests)
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python_${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_${name} PROPERTIES TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;CATAGEO_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
  set_tests_properties(python_test_threads PROPERTIES RUN_SERIAL TRUE)
endif()
