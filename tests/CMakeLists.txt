find_package(GTest REQUIRED)
include(GoogleTest)

# grindforce_add_test(name sources... [CLI] [LOCK resource] [LIBS targets...]): one GoogleTest
# program, its tests registered with ctest; CLI gives them the grindforce binary (GRINDFORCE_EXE,
# and a build dependency on it), LOCK runs them one at a time with any other test holding the same
# resource, LIBS links those parts instead of all of grindforce (so a sanitizer build of one test
# compiles only what it needs)
function(grindforce_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "CLI" "LOCK" "LIBS")
  set(props "")
  if(arg_CLI)
    list(APPEND props ENVIRONMENT "GRINDFORCE_EXE=$<TARGET_FILE:grindforce_cli>")
  endif()
  if(arg_LOCK)
    list(APPEND props RESOURCE_LOCK ${arg_LOCK})
  endif()
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  if(NOT arg_LIBS)
    set(arg_LIBS grindforce::grindforce)
  endif()
  target_link_libraries(${name} PRIVATE ${arg_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  grindforce_set_warnings(${name})
  # the test code itself at -O1 (a third less compile time); the library it tests keeps its own flags
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  if(props)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
  target_compile_definitions(${name} PRIVATE GRINDFORCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

grindforce_add_test(test_core
  core/test_tracking_differentiator.cpp
  core/test_impedance_controller.cpp
  core/test_metrics.cpp
  core/test_random.cpp
  core/test_stability.cpp
  core/test_impedance_law.cpp
  core/test_schema.cpp
  core/test_contact_transition.cpp)

# the safety supervisor (core): every fault, its reaction, the latch and the command's rate limit; a
# program of its own so that the sanitizer build compiles it with nothing else of core's tests
grindforce_add_test(test_safety core/test_safety_supervisor.cpp LIBS grindforce::core)

# the allocation counter replaces global operator new, so it gets a program of its own
grindforce_add_test(test_realtime core/test_realtime.cpp LIBS grindforce::simserver)
# with the arm: MuJoCo's allocator is counted too
if(GRINDFORCE_WITH_MUJOCO)
  target_link_libraries(test_realtime PRIVATE mujoco::mujoco)
endif()

grindforce_add_test(test_sim
  sim/test_plant.cpp
  sim/test_simulation.cpp
  sim/test_scenario.cpp
  sim/test_output.cpp
  sim/test_stability_agreement.cpp
  sim/test_admittance_scenario.cpp
  sim/test_section6.cpp
  sim/test_ldlt_inverse.cpp
  sim/test_helper_thread.cpp)

# what the grinding leaves: Preston removal, the Gaussian filter, the process section
grindforce_add_test(test_process process/test_removal.cpp process/test_profile_filter.cpp
  process/test_process_params.cpp)

# io: bounded reads of the files a user names; the atomic output batch, the output directory's checks,
# the manifest's clean-up and the runtime's own files (lock, trace) refusing links and FIFOs
grindforce_add_test(test_io io/test_text_file.cpp io/test_output_batch.cpp io/test_key_reader.cpp
  LIBS grindforce::runtime grindforce::sim)

# grindforce tune: the search, its robustness, determinism and budget
grindforce_add_test(test_tune tune/test_tuner.cpp)

# grindforce identify: the fit of the 1-D plant's model, its intervals and refusals
grindforce_add_test(test_identify identify/test_identify.cpp)

if(TARGET grindforce_cli)
  grindforce_add_test(test_cli cli/test_cli.cpp CLI)
  add_dependencies(test_cli grindforce_cli)
endif()

# gravity and zero-drift identification and compensation
grindforce_add_test(test_gravity
  core/test_gravity_compensation.cpp
  core/test_gravity_identification.cpp)

# figures and the report: decodes the PNGs with libpng
find_package(PNG REQUIRED)
if(TARGET grindforce_cli)
  grindforce_add_test(test_report report/test_report.cpp report/test_run_report.cpp CLI)
  target_link_libraries(test_report PRIVATE PNG::PNG)
  add_dependencies(test_report grindforce_cli)
endif()
grindforce_add_test(test_sensor_gravity sim/test_sensor_gravity.cpp)
if(TARGET grindforce_cli)
  grindforce_add_test(test_cli_calibrate cli/test_cli_calibrate.cpp CLI)
  add_dependencies(test_cli_calibrate grindforce_cli)
endif()
# grindforce identify --trace: the identified cell as a scenario, the refusals, tune's ranges
if(TARGET grindforce_cli)
  grindforce_add_test(test_cli_identify cli/test_cli_identify.cpp CLI LOCK free_udp_ports)
  add_dependencies(test_cli_identify grindforce_cli)
endif()
# every input a user names: bounded reads, devices and directories refused
if(TARGET grindforce_cli)
  grindforce_add_test(test_cli_inputs cli/test_cli_inputs.cpp CLI)
  add_dependencies(test_cli_inputs grindforce_cli)
endif()
# what the commands write, and only there: no non-regular output replaced, no link followed, the
# output directory checked first, no temporary left by a signal; `run` takes free ports
if(TARGET grindforce_cli)
  grindforce_add_test(test_cli_outputs cli/test_cli_outputs.cpp CLI LOCK free_udp_ports)
  add_dependencies(test_cli_outputs grindforce_cli)
endif()

# the Panda arm in MuJoCo: KDL, when present, is the independent inverse dynamics
if(GRINDFORCE_WITH_MUJOCO)
  grindforce_add_test(test_panda sim/test_panda.cpp)
  target_link_libraries(test_panda PRIVATE mujoco::mujoco)
  find_package(orocos_kdl QUIET)
  if(orocos_kdl_FOUND)
    target_link_libraries(test_panda PRIVATE ${orocos_kdl_LIBRARIES})
    target_include_directories(test_panda SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
    target_compile_definitions(test_panda PRIVATE GRINDFORCE_HAVE_KDL=1)
  endif()
endif()

# the real-time runtime: protocols, ring buffer, the loop over loopback UDP, config, runner
grindforce_add_test(test_runtime
  runtime/test_protocol.cpp
  runtime/test_protocol_ati.cpp
  runtime/test_protocol_rsi.cpp
  runtime/test_ring.cpp
  runtime/test_loop.cpp
  runtime/test_links.cpp
  runtime/test_config.cpp
  runtime/test_interop.cpp
  runtime/test_runner.cpp
  LIBS grindforce::simserver)
if(TARGET grindforce_cli)
  # its configs take "free" ports by binding and releasing them: one such test at a time
  grindforce_add_test(test_cli_runtime cli/test_cli_runtime.cpp CLI LOCK free_udp_ports)
  add_dependencies(test_cli_runtime grindforce_cli)
endif()

# the sim-server: the runtime against it in threads, 1-D and Panda, both protocol pairs, compensation
grindforce_add_test(test_simserver simserver/test_system.cpp LIBS grindforce::simserver)

# a robot protocol added through its own folder and one registered row (the echo robot, test-only):
# run-level and sim-server code take it unedited; a program of its own, as the row is process-wide
grindforce_add_test(test_echo_robot runtime/echo_robot/echo_robot.cpp runtime/echo_robot/test_echo_robot.cpp
  LIBS grindforce::simserver)
target_link_libraries(test_echo_robot PRIVATE fmt::fmt)

# network faults through the seeded UDP fault proxy, on ephemeral loopback ports; one at a time with
# the other loops on loopback ports (two 1 kHz loops at once on a 2-core machine miss deadlines,
# which the CLI's runs report as faults)
grindforce_add_test(test_faults runtime/test_faults.cpp LOCK free_udp_ports LIBS grindforce::simserver)

# the layers, checked mechanically: no include from runtime into sim, none from core upwards
add_test(NAME layering
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayering.cmake)
# docs/parameters.md is what `grindforce params --markdown` prints from the schema, so it cannot go stale
if(TARGET grindforce_cli)
  add_test(NAME parameters_doc COMMAND grindforce_cli params --markdown --check ${PROJECT_SOURCE_DIR}/docs/parameters.md)
endif()

# grindforce study: the protocols against compare and tune, the paired statistics, held-out cells
grindforce_add_test(test_study study/test_study.cpp LIBS grindforce::study)
