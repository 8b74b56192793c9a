# Programs a user copies from, each built and run as a test (exit 0 when its result is right).
# 01, 02 and 03 need the core alone; 04 the simulator; 05 the runtime, and the sim-server to run against.
foreach(example 01_law_in_your_loop 02_gravity_identification 03_stability_of_your_cell)
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE grindforce::core)
  grindforce_set_warnings(example_${example})
endforeach()
add_executable(example_04_custom_scenario 04_custom_scenario.cpp)
target_link_libraries(example_04_custom_scenario PRIVATE grindforce::sim)
grindforce_set_warnings(example_04_custom_scenario)
add_executable(example_05_run_a_cell 05_run_a_cell.cpp)
target_link_libraries(example_05_run_a_cell PRIVATE grindforce::runtime grindforce::simserver)
grindforce_set_warnings(example_05_run_a_cell)
if(GRINDFORCE_BUILD_TESTS)
  foreach(example 01_law_in_your_loop 02_gravity_identification 03_stability_of_your_cell)
    add_test(NAME example.${example} COMMAND example_${example})
  endforeach()
  add_test(NAME example.04_custom_scenario COMMAND example_04_custom_scenario
           ${CMAKE_CURRENT_SOURCE_DIR}/04_custom_scenario.yaml)
  # a 2 s run at 1 kHz on loopback ports the kernel picks
  add_test(NAME example.05_run_a_cell COMMAND example_05_run_a_cell)
endif()
