find_package(GTest REQUIRED)
include(GoogleTest)

# Tier "unit": hand-derived expectations, milliseconds each.
file(GLOB UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(hfdem_unit_tests ${UNIT_TEST_SOURCES})
target_link_libraries(hfdem_unit_tests PRIVATE hfdem_lib GTest::gtest_main)
target_compile_definitions(hfdem_unit_tests PRIVATE HFDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                    HFDEM_BINARY="$<TARGET_FILE:hfdem>")
add_dependencies(hfdem_unit_tests hfdem)
gtest_discover_tests(hfdem_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Tier "validation": analytic solutions, conservation laws, small scenarios; seconds each.
file(GLOB VALIDATION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*.cpp)
if(VALIDATION_TEST_SOURCES)
  add_executable(hfdem_validation_tests ${VALIDATION_TEST_SOURCES})
  target_link_libraries(hfdem_validation_tests PRIVATE hfdem_lib GTest::gtest_main)
  target_compile_definitions(hfdem_validation_tests PRIVATE HFDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                            HFDEM_BINARY="$<TARGET_FILE:hfdem>")
  add_dependencies(hfdem_validation_tests hfdem)
  # The tests of `hfdem cases --mpi` run the program under this mpirun; without MPI they
  # are skipped.
  if(HFDEM_MPI_BUILT)
    target_compile_definitions(hfdem_validation_tests PRIVATE
                               HFDEM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  gtest_discover_tests(hfdem_validation_tests PROPERTIES LABELS validation DISCOVERY_TIMEOUT 60)
endif()

# Tier "regression": the current code against stored reference outputs (force laws, a
# coupled step, the quickstart), compared exactly; tests/regression/README.md says how
# to regenerate the references.
file(GLOB REGRESSION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regression/*.cpp)
add_executable(hfdem_regression_tests ${REGRESSION_TEST_SOURCES})
target_link_libraries(hfdem_regression_tests PRIVATE hfdem_lib GTest::gtest_main)
target_compile_definitions(hfdem_regression_tests PRIVATE HFDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                          HFDEM_BINARY="$<TARGET_FILE:hfdem>")
add_dependencies(hfdem_regression_tests hfdem)
gtest_discover_tests(hfdem_regression_tests PROPERTIES LABELS regression DISCOVERY_TIMEOUT 60)


# Tier "validation": the snapshot files of a run read back with VTK's own readers
# (tests/vtk, pytest; Debian python3-vtk9), binary and --ascii-vtk, against the run's CSV
# files. Reported as skipped where /usr/bin/python3 has no vtk module.
if(EXISTS /usr/bin/python3)
  add_test(NAME vtk_files_read_by_vtk
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider -rs
                   ${CMAKE_CURRENT_SOURCE_DIR}/vtk)
  set_tests_properties(vtk_files_read_by_vtk PROPERTIES
    LABELS validation
    ENVIRONMENT "HFDEM_BINARY=$<TARGET_FILE:hfdem>;HFDEM_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    SKIP_REGULAR_EXPRESSION "python3-vtk9 is not installed")
endif()
