find_package(CLI11 REQUIRED)
add_executable(grindforce_cli main.cpp simulate.cpp compare.cpp stability.cpp plot.cpp common.cpp)
set_target_properties(grindforce_cli PROPERTIES OUTPUT_NAME grindforce
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(grindforce_cli PRIVATE grindforce::grindforce CLI11::CLI11 fmt::fmt)
grindforce_set_warnings(grindforce_cli)
install(TARGETS grindforce_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_sources(grindforce_cli PRIVATE calibrate.cpp)
target_sources(grindforce_cli PRIVATE run.cpp)
