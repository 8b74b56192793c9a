# The Python module `grindforce`: the same C++ as the command line, bound with pybind11.
# Built into <build>/python (PYTHONPATH=<build>/python), installed into GRINDFORCE_PYTHON_INSTALL_DIR.
set(GRINDFORCE_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
    CACHE STRING "Where cmake --install puts the grindforce module, relative to the prefix")

pybind11_add_module(grindforce_python src/module.cpp src/laws.cpp src/simulation.cpp src/gravity.cpp)
set_target_properties(grindforce_python PROPERTIES OUTPUT_NAME grindforce
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(grindforce_python PRIVATE grindforce_core grindforce_io grindforce_sim fmt::fmt)
# the static parts' symbols stay inside the module (they are not exported beside PyInit_grindforce),
# so another extension in the same interpreter cannot bind to them or interpose its own
target_link_options(grindforce_python PRIVATE "LINKER:--exclude-libs,ALL")
target_include_directories(grindforce_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(grindforce_python PRIVATE GRINDFORCE_VERSION="${PROJECT_VERSION}")
grindforce_set_warnings(grindforce_python)
install(TARGETS grindforce_python LIBRARY DESTINATION ${GRINDFORCE_PYTHON_INSTALL_DIR})

# the pytest suite as one CTest test; it runs the command line too, for the bit-for-bit comparison
if(GRINDFORCE_BUILD_TESTS AND TARGET grindforce_cli)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest" RESULT_VARIABLE no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(no_pytest)
    message(WARNING "python3-pytest not found: the Python test suite is not registered")
  else()
    add_test(NAME python.pytest
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python.pytest PROPERTIES ENVIRONMENT
      "PYTHONPATH=$<TARGET_FILE_DIR:grindforce_python>;GRINDFORCE_EXE=$<TARGET_FILE:grindforce_cli>")
    # the example a user copies from, on a coarse sweep
    add_test(NAME example.python.sigma_sweep
             COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/sigma_sweep.py --points 6
                     --out ${CMAKE_CURRENT_BINARY_DIR}/sigma_sweep.png)
    set_tests_properties(example.python.sigma_sweep
      PROPERTIES ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:grindforce_python>")
  endif()
endif()
