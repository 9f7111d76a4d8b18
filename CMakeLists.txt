cmake_minimum_required(VERSION 3.22)
project(hfdem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HFDEM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(HFDEM_BUILD_TESTS "Build the test suite" ON)
option(HFDEM_BUILD_BENCH "Build the benchmarks" ON)
option(HFDEM_BUILD_FUZZ "Build the libFuzzer target of the case loader (clang only)" OFF)
option(HFDEM_BUILD_PYTHON "Build the Python module hfdem (pybind11), when pybind11 is found" ON)
option(HFDEM_MPI "hfdem cases --mpi (docs/long-runs.md), when MPI is found" ON)

find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenMP REQUIRED)
find_package(ZLIB REQUIRED) # the compressed ParaView snapshots (io/vtk_writer)

# The program lands at build/hfdem (README and scripts rely on it).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_compile_options(-Wall -Wextra -Werror -Wpedantic)
# Link-time optimisation for Release: the pair-force laws (mechanics/*.cpp) inline into the
# step's loops (about +15-20 % particle-steps/s in bench_mechanics; docs/performance.md).
option(HFDEM_LTO "Link-time optimisation in Release builds" ON)
if(HFDEM_LTO AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT HFDEM_SANITIZE)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT hfdem_ipo_supported OUTPUT hfdem_ipo_output LANGUAGES CXX)
  if(hfdem_ipo_supported)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
  else()
    message(STATUS "hfdem: no link-time optimisation: ${hfdem_ipo_output}")
  endif()
endif()
# The instruction set (docs/performance.md, "Instruction set"). Empty, the default: the
# compiler's portable x86-64 baseline, no fused multiply-add; results are the same bits on
# every x86-64 machine and the regression tier's references are this build's. A value,
# e.g. x86-64-v3 or native, builds for that processor and lets the compiler fuse a * b + c
# (-ffp-contract=fast; ISO C++ mode turns it off otherwise): faster, the last bits of the
# results differ (still the same on any number of threads), the binary needs that
# processor, and the regression tier skips its exact comparisons.
set(HFDEM_ARCH "" CACHE STRING "Target processor for -march (empty: portable baseline)")
if(HFDEM_ARCH)
  add_compile_options(-march=${HFDEM_ARCH} -ffp-contract=fast)
  add_compile_definitions(HFDEM_ARCH="${HFDEM_ARCH}")
  message(STATUS "hfdem: built for -march=${HFDEM_ARCH} with fused multiply-add")
endif()
if(HFDEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

configure_file(src/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/hfdem/version.hpp @ONLY)

file(GLOB_RECURSE HFDEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
# The batch over MPI ranks is the program's alone (not the library's, nor the Python
# module's): case_batch_mpi.cpp with MPI, else case_batch_without_mpi.cpp, which says how
# to get it.
list(FILTER HFDEM_SOURCES EXCLUDE REGEX "/src/scenarios/case_batch_(without_)?mpi\\.cpp$")
add_library(hfdem_lib STATIC ${HFDEM_SOURCES})
target_include_directories(hfdem_lib PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(hfdem_lib PUBLIC tomlplusplus::tomlplusplus fmt::fmt Eigen3::Eigen
                                       nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX ZLIB::ZLIB)

add_executable(hfdem apps/hfdem.cpp)
target_link_libraries(hfdem PRIVATE hfdem_lib CLI11::CLI11)
if(HFDEM_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(HFDEM_MPI AND MPI_CXX_FOUND)
  target_sources(hfdem PRIVATE src/scenarios/case_batch_mpi.cpp)
  target_link_libraries(hfdem PRIVATE MPI::MPI_CXX)
  # The C interface only: no C++ bindings (deprecated, and not warning-free).
  target_compile_definitions(hfdem PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  set(HFDEM_MPI_BUILT ON)
  message(STATUS "hfdem: hfdem cases --mpi with ${MPIEXEC_EXECUTABLE}")
else()
  target_sources(hfdem PRIVATE src/scenarios/case_batch_without_mpi.cpp)
  if(HFDEM_MPI)
    message(STATUS "hfdem: MPI not found (Debian: openmpi-bin libopenmpi-dev): hfdem cases "
                   "--mpi is not built")
  endif()
endif()

# The figures (docs/figures.md): the program runs python/hfdem_plot.py, found next to
# itself (copied there at configure time, again whenever it changes), else in this tree.
configure_file(python/hfdem_plot.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/hfdem_plot.py COPYONLY)
set_source_files_properties(src/io/plot_runner.cpp PROPERTIES COMPILE_DEFINITIONS
  HFDEM_PLOT_SCRIPT_SOURCE="${CMAKE_SOURCE_DIR}/python/hfdem_plot.py")

# The Python module (docs/python.md): the library again as position-independent code
# (the program's own copy stays as it is), wrapped by python/hfdem_module.cpp, into
# build/python/hfdem/ next to the package's Python files. Debian's interpreter
# (/usr/bin/python3, whose numpy the package uses) unless Python_EXECUTABLE is given.
if(HFDEM_BUILD_PYTHON AND NOT HFDEM_SANITIZE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python COMPONENTS Interpreter Development.Module QUIET)
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND AND Python_FOUND)
    add_library(hfdem_lib_pic STATIC ${HFDEM_SOURCES})
    set_target_properties(hfdem_lib_pic PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_include_directories(hfdem_lib_pic PUBLIC ${CMAKE_SOURCE_DIR}/src
                                                    ${CMAKE_BINARY_DIR}/generated)
    target_link_libraries(hfdem_lib_pic PUBLIC tomlplusplus::tomlplusplus fmt::fmt Eigen3::Eigen
                                               nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                                               ZLIB::ZLIB)
    pybind11_add_module(hfdem_python python/hfdem_module.cpp)
    target_link_libraries(hfdem_python PRIVATE hfdem_lib_pic)
    # The batch runner of hfdem.sweep starts this program for each case.
    target_compile_definitions(hfdem_python PRIVATE HFDEM_PROGRAM="$<TARGET_FILE:hfdem>")
    add_dependencies(hfdem_python hfdem)
    set_target_properties(hfdem_python PROPERTIES OUTPUT_NAME _hfdem
                          LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/hfdem)
    configure_file(python/hfdem/__init__.py ${CMAKE_BINARY_DIR}/python/hfdem/__init__.py COPYONLY)
    set(HFDEM_PYTHON_BUILT ON)
  else()
    message(STATUS "hfdem: pybind11 or the Python headers not found (Debian: pybind11-dev "
                   "python3-dev): the Python module is not built")
  endif()
endif()

if(HFDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HFDEM_BUILD_BENCH AND NOT HFDEM_SANITIZE)
  add_subdirectory(bench)
endif()
if(HFDEM_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
