find_package(benchmark REQUIRED)
add_executable(grindforce_bench bench_control.cpp bench_simulation.cpp)
target_link_libraries(grindforce_bench PRIVATE grindforce::grindforce benchmark::benchmark benchmark::benchmark_main)
grindforce_set_warnings(grindforce_bench)
