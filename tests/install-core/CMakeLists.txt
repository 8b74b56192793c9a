# A project that needs only the control laws: find_package(grindforce COMPONENTS core) must work on
# a machine without MuJoCo, yaml-cpp or fmt (CI configures it with those packages disabled).
cmake_minimum_required(VERSION 3.25)
project(grindforce_core_consumer LANGUAGES CXX)
find_package(grindforce 0.1 REQUIRED COMPONENTS core)
if(TARGET grindforce::sim OR TARGET grindforce::runtime OR TARGET grindforce::grindforce)
  message(FATAL_ERROR "COMPONENTS core loaded more than the core")
endif()
add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE grindforce::core)
