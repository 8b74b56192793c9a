# A project outside the tree that finds an installed grindforce, as a user's would.
cmake_minimum_required(VERSION 3.25)
project(grindforce_consumer LANGUAGES CXX)
find_package(grindforce 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE grindforce::grindforce)
