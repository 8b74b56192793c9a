find_package(benchmark REQUIRED)
add_executable(grindforce_bench bench_control.cpp bench_simulation.cpp)
set_target_properties(grindforce_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(grindforce_bench PRIVATE grindforce::grindforce benchmark::benchmark benchmark::benchmark_main)
grindforce_set_warnings(grindforce_bench)

# gravity compensation
target_sources(grindforce_bench PRIVATE bench_gravity.cpp)

# the Panda arm
if(GRINDFORCE_WITH_MUJOCO)
  target_sources(grindforce_bench PRIVATE bench_panda.cpp)
  target_link_libraries(grindforce_bench PRIVATE mujoco::mujoco)
endif()

# the real-time runtime
target_sources(grindforce_bench PRIVATE bench_runtime.cpp)

# what the grinding leaves: the removal map
target_sources(grindforce_bench PRIVATE bench_process.cpp)
