# core: control laws, tracking differentiator, stability, compensation, safety; Eigen only, no I/O
add_library(grindforce_core
  core/validation.cpp
  core/tracking_differentiator.cpp
  core/impedance_params.cpp
  core/impedance_controller.cpp
  core/metrics.cpp
  core/second_order_lag.cpp
  core/stability.cpp
  core/gravity_compensation.cpp
  core/gravity_identification.cpp
  core/safety_supervisor.cpp)
add_library(grindforce::core ALIAS grindforce_core)
set_target_properties(grindforce_core PROPERTIES EXPORT_NAME core OUTPUT_NAME grindforce_core)
target_include_directories(grindforce_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(grindforce_core PUBLIC cxx_std_20)
target_link_libraries(grindforce_core PUBLIC Eigen3::Eigen)
grindforce_set_warnings(grindforce_core)

# grindforce_install(target component): installs a part and exports it as grindforce::<component>
# in a file of its own, so find_package(grindforce COMPONENTS core) needs nothing of the others
function(grindforce_install target component)
  install(TARGETS ${target} EXPORT grindforce_${component}_targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT grindforce_${component}_targets NAMESPACE grindforce::
    FILE grindforce-${component}-targets.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grindforce)
endfunction()
grindforce_install(grindforce_core core)

# io: the project's files (calibration YAML and pose CSV, JSON primitives, whole-or-nothing writes)
add_library(grindforce_io io/calibration_io.cpp io/json.cpp io/output_batch.cpp io/output_manifest.cpp
  io/directory_lock.cpp io/text_file.cpp io/key_reader.cpp)
add_library(grindforce::io ALIAS grindforce_io)
set_target_properties(grindforce_io PROPERTIES EXPORT_NAME io OUTPUT_NAME grindforce_io)
target_link_libraries(grindforce_io PUBLIC grindforce_core PRIVATE yaml-cpp fmt::fmt)
grindforce_set_warnings(grindforce_io)
grindforce_install(grindforce_io io)

# the built-in scenarios, compiled in from scenarios/*.yaml (canonical order)
set(GRINDFORCE_SCENARIOS
  paper-2-ntd paper-5-curved paper-5-stiffness paper-6.1-flat paper-6.2-slope paper-6.3-curvature paper-6.4-grinding
  panda-5-curved panda-5-stiffness panda-5-patch panda-6.1-flat panda-6.2-slope panda-6.3-curvature panda-6.4-grinding
  pad-6.1-flat)
set(scenario_files "")
foreach(name IN LISTS GRINDFORCE_SCENARIOS)
  list(APPEND scenario_files ${PROJECT_SOURCE_DIR}/scenarios/${name}.yaml)
endforeach()
set(builtin_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp)
add_custom_command(OUTPUT ${builtin_cpp}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${scenario_files}" -DOUTPUT=${builtin_cpp} -DNAMESPACE=grindforce::sim
          -DHEADER=grindforce/sim/scenario.hpp -DNAMES_FUNCTION=builtin_scenario_names
          -DTEXT_FUNCTION=builtin_scenario_text "-DWHAT=scenarios/*.yaml" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedYaml.cmake
  DEPENDS ${scenario_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedYaml.cmake
  COMMENT "Embedding the built-in scenarios" VERBATIM)

# sim: 1-D plant, the Panda arm, sensor, scenarios, runs, their output
add_library(grindforce_sim
  sim/position_loop.cpp
  sim/environment.cpp
  sim/thin_wall.cpp
  sim/force_sensor.cpp
  sim/scenario.cpp
  sim/simulation.cpp
  sim/trace_csv.cpp
  sim/comparison.cpp
  sim/stability_report.cpp
  sim/override_file.cpp
  sim/sensor_gravity.cpp
  sim/panda_description.cpp
  sim/plant.cpp
  sim/sensor_chain.cpp
  sim/one_d_plant.cpp
  sim/pad_plant.cpp
  sim/ldlt_inverse.cpp
  sim/huge_pages.cpp
  sim/helper_thread.cpp
  ${builtin_cpp})
add_library(grindforce::sim ALIAS grindforce_sim)
set_target_properties(grindforce_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME grindforce_sim)
find_package(Threads REQUIRED)
target_link_libraries(grindforce_sim PUBLIC grindforce_core grindforce_io Threads::Threads PRIVATE yaml-cpp fmt::fmt)
# Eigen's LDLT solve step by step, none fused into a multiply-add (ldlt_inverse.hpp)
set_source_files_properties(sim/ldlt_inverse.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# the arm in MuJoCo, or a stand-in that says the build has none
if(GRINDFORCE_WITH_MUJOCO)
  target_sources(grindforce_sim PRIVATE sim/panda_arm.cpp sim/panda_plant.cpp sim/chain_kinematics.cpp)
  # the arm's MJCF for the built-in scenarios compiled by MuJoCo at build time (panda_compiled_model.hpp)
  add_executable(grindforce_compile_panda_model sim/compile_panda_model.cpp sim/panda_description.cpp)
  target_link_libraries(grindforce_compile_panda_model PRIVATE grindforce_core mujoco::mujoco fmt::fmt)
  grindforce_set_warnings(grindforce_compile_panda_model)
  set(panda_model_cpp ${CMAKE_CURRENT_BINARY_DIR}/panda_compiled_model.cpp)
  add_custom_command(OUTPUT ${panda_model_cpp}
    COMMAND grindforce_compile_panda_model ${panda_model_cpp}
    DEPENDS grindforce_compile_panda_model
    COMMENT "Compiling the arm's MJCF" VERBATIM)
  target_sources(grindforce_sim PRIVATE ${panda_model_cpp})
  # MuJoCo's operations one by one, none fused into a multiply-add (chain_kinematics.hpp)
  set_source_files_properties(sim/chain_kinematics.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
  target_link_libraries(grindforce_sim PRIVATE mujoco::mujoco)
  target_compile_definitions(grindforce_sim PUBLIC GRINDFORCE_WITH_MUJOCO=1)
else()
  target_sources(grindforce_sim PRIVATE sim/panda_unavailable.cpp)
endif()
grindforce_set_warnings(grindforce_sim)
grindforce_install(grindforce_sim sim)

# process: what the grinding leaves on the plate (Preston removal over the footprint, the ISO 16610-21
# Gaussian filter, waviness); reads a run's trace and the scenario's `process:` section
add_library(grindforce_process process/process_params.cpp process/removal.cpp process/profile_filter.cpp
  process/process_result.cpp)
add_library(grindforce::process ALIAS grindforce_process)
set_target_properties(grindforce_process PROPERTIES EXPORT_NAME process OUTPUT_NAME grindforce_process)
target_link_libraries(grindforce_process PUBLIC grindforce_sim PRIVATE fmt::fmt)
grindforce_set_warnings(grindforce_process)
grindforce_install(grindforce_process process)

# report: figures (gnuplot) and the comparison report; I/O, never in a control loop
add_library(grindforce_report report/figures.cpp report/report.cpp report/run_report.cpp)
add_library(grindforce::report ALIAS grindforce_report)
set_target_properties(grindforce_report PROPERTIES EXPORT_NAME report OUTPUT_NAME grindforce_report)
target_link_libraries(grindforce_report PUBLIC grindforce_sim PRIVATE fmt::fmt)
grindforce_set_warnings(grindforce_report)
grindforce_install(grindforce_report report)

# tune: controller parameters for a scenario's cell, robust over stiffness and delay (NLopt's searches)
find_package(NLopt REQUIRED)
add_library(grindforce_tune tune/tune_options.cpp tune/tuner.cpp tune/tune_output.cpp)
add_library(grindforce::tune ALIAS grindforce_tune)
set_target_properties(grindforce_tune PROPERTIES EXPORT_NAME tune OUTPUT_NAME grindforce_tune)
target_link_libraries(grindforce_tune PUBLIC grindforce_sim Threads::Threads PRIVATE NLopt::nlopt fmt::fmt)
grindforce_set_warnings(grindforce_tune)
grindforce_install(grindforce_tune tune)

# identify: the 1-D plant's own model fitted to recorded data (least squares, delays searched), the
# identification experiment's commands, the identified cell as a scenario
add_library(grindforce_identify identify/identification_data.cpp identify/experiment.cpp identify/fit.cpp
  identify/cell_plant.cpp identify/cell_output.cpp)
add_library(grindforce::identify ALIAS grindforce_identify)
set_target_properties(grindforce_identify PROPERTIES EXPORT_NAME identify OUTPUT_NAME grindforce_identify)
target_link_libraries(grindforce_identify PUBLIC grindforce_sim PRIVATE fmt::fmt)
grindforce_set_warnings(grindforce_identify)
grindforce_install(grindforce_identify identify)
# its figure (measured against the model, per phase) is drawn by the report part
target_sources(grindforce_report PRIVATE report/identify_figures.cpp)

# runtime: the 1 kHz loop over UDP, the protocols, the safety-checked command, the ring-buffer log;
# core and io only: a real cell links no simulator and no physics engine
add_library(grindforce_runtime runtime/decode_result.cpp runtime/udp.cpp runtime/clock.cpp runtime/trace_writer.cpp
  runtime/config.cpp runtime/runtime_params.cpp runtime/link.cpp runtime/protocols.cpp runtime/hardware_peer.cpp
  runtime/realtime.cpp runtime/run_stats.cpp runtime/loop.cpp runtime/runner.cpp)
# the protocols, one folder each (codec, link, simulated peer, its config block and row); a new one
# is its folder, its row in runtime/protocols.cpp and its name here
foreach(protocol grindforce ati_rdt kuka_rsi)
  foreach(part codec link peer config)
    target_sources(grindforce_runtime PRIVATE runtime/protocols/${protocol}/${part}.cpp)
  endforeach()
endforeach()
add_library(grindforce::runtime ALIAS grindforce_runtime)
set_target_properties(grindforce_runtime PROPERTIES EXPORT_NAME runtime OUTPUT_NAME grindforce_runtime)
target_link_libraries(grindforce_runtime PUBLIC grindforce_core grindforce_io Threads::Threads PRIVATE yaml-cpp fmt::fmt)
grindforce_set_warnings(grindforce_runtime)
grindforce_install(grindforce_runtime runtime)
# checked here, as the include rules are by the `layering` test: the runtime links no simulator
get_target_property(runtime_links grindforce_runtime LINK_LIBRARIES)
foreach(forbidden grindforce_sim grindforce_process grindforce_report grindforce_tune mujoco::mujoco)
  if(forbidden IN_LIST runtime_links)
    message(FATAL_ERROR "grindforce_runtime links ${forbidden}: the runtime must not depend on the simulator")
  endif()
endforeach()

# simserver: the simulated sensor and robot behind the runtime's protocols, and the scenario as the
# runtime's input
add_library(grindforce_simserver simserver/sim_server.cpp simserver/scenario_runtime.cpp)
add_library(grindforce::simserver ALIAS grindforce_simserver)
set_target_properties(grindforce_simserver PROPERTIES EXPORT_NAME simserver OUTPUT_NAME grindforce_simserver)
target_link_libraries(grindforce_simserver PUBLIC grindforce_runtime grindforce_sim PRIVATE fmt::fmt)
grindforce_set_warnings(grindforce_simserver)
# the seeded UDP fault proxy between `run` and the hardware
target_sources(grindforce_simserver PRIVATE simserver/fault_proxy.cpp)
target_link_libraries(grindforce_simserver PRIVATE yaml-cpp)
grindforce_install(grindforce_simserver simserver)

# grindforce::grindforce: everything a user links against
add_library(grindforce INTERFACE)
add_library(grindforce::grindforce ALIAS grindforce)
target_link_libraries(grindforce INTERFACE grindforce_core grindforce_io grindforce_sim grindforce_process
  grindforce_report
  grindforce_tune grindforce_identify grindforce_runtime grindforce_simserver)
grindforce_install(grindforce all)

# study: the laws compared over a family of cells, each tuned (tune's engine), with paired statistics;
# the built-in families compiled in from families/*.yaml, the figures through the report's driver
set(GRINDFORCE_FAMILIES paper-cells panda-cells)
set(family_files "")
foreach(name IN LISTS GRINDFORCE_FAMILIES)
  list(APPEND family_files ${PROJECT_SOURCE_DIR}/families/${name}.yaml)
endforeach()
set(families_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_families.cpp)
add_custom_command(OUTPUT ${families_cpp}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${family_files}" -DOUTPUT=${families_cpp} -DNAMESPACE=grindforce::study
          -DHEADER=grindforce/study/family.hpp -DNAMES_FUNCTION=builtin_family_names
          -DTEXT_FUNCTION=builtin_family_text "-DWHAT=families/*.yaml" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedYaml.cmake
  DEPENDS ${family_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedYaml.cmake
  COMMENT "Embedding the built-in families" VERBATIM)
add_library(grindforce_study study/family.cpp study/study.cpp study/study_output.cpp study/study_figures.cpp
  ${families_cpp})
add_library(grindforce::study ALIAS grindforce_study)
set_target_properties(grindforce_study PROPERTIES EXPORT_NAME study OUTPUT_NAME grindforce_study)
target_link_libraries(grindforce_study PUBLIC grindforce_tune grindforce_sim Threads::Threads
  PRIVATE grindforce_report yaml-cpp fmt::fmt)
grindforce_set_warnings(grindforce_study)
# not installed yet: the package config (cmake/grindforceConfig.cmake.in) lists no study component
