cmake_minimum_required(VERSION 3.25)
project(grindforce VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Constant-force control for grinding and polishing robots")

option(GRINDFORCE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRINDFORCE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(GRINDFORCE_BUILD_APPS "Build the grindforce command-line tool" ON)
option(GRINDFORCE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(GRINDFORCE_WITH_MUJOCO "Build the Panda arm simulation (MuJoCo)" ON)
option(GRINDFORCE_BUILD_EXAMPLES "Build (and, with the tests, run) the examples" ON)
option(GRINDFORCE_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
# the Python module: on by default when Debian's Python 3, NumPy and pybind11 are found;
# Debian's interpreter, not one earlier on PATH (pyenv), unless Python_EXECUTABLE says otherwise
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the grindforce module is built for")
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module NumPy QUIET)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(Python_FOUND AND pybind11_FOUND)
  set(grindforce_python_default ON)
else()
  set(grindforce_python_default OFF)
endif()
option(GRINDFORCE_BUILD_PYTHON "Build the Python module grindforce (pybind11, NumPy)" ${grindforce_python_default})
if(GRINDFORCE_BUILD_PYTHON)
  if(NOT Python_FOUND OR NOT pybind11_FOUND)
    message(FATAL_ERROR
      "GRINDFORCE_BUILD_PYTHON needs python3-dev, python3-numpy and pybind11-dev (scripts/install-deps.sh)")
  endif()
  # the module is a shared object linking the static parts, so they are position-independent
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/GrindforceWarnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
# the Panda arm simulation; its MuJoCo headers are system headers, outside the warning set
if(GRINDFORCE_WITH_MUJOCO)
  find_package(mujoco REQUIRED)
  get_target_property(mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${mujoco_includes}")
endif()

add_subdirectory(src)
if(GRINDFORCE_BUILD_APPS)
  add_subdirectory(apps/grindforce)
  add_subdirectory(tools)
endif()
if(GRINDFORCE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRINDFORCE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(GRINDFORCE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(GRINDFORCE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(GRINDFORCE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# installation: headers, libraries and a package config so find_package(grindforce) works
include(CMakePackageConfigHelpers)
install(DIRECTORY include/grindforce TYPE INCLUDE)
configure_package_config_file(cmake/grindforceConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/grindforceConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grindforce)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/grindforceConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/grindforceConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/grindforceConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grindforce)
