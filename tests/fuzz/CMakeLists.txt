# The libFuzzer target of the case-file loader (opt-in: -DHFDEM_BUILD_FUZZ=ON, clang
# only; scripts/test.sh builds it in build-fuzz). It compiles the loader's own sources,
# not hfdem_lib, so that only what it fuzzes is instrumented and nothing else (OpenMP,
# the engine) needs to build with clang. toml++ is compiled in header-only mode: the
# Debian package ships it as a shared library, which the fuzzer could not instrument,
# so the parser's branches would be invisible to it and its bugs to the sanitizers.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HFDEM_BUILD_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()

add_executable(hfdem_fuzz_case_loader
  fuzz_case_loader.cpp
  ${CMAKE_SOURCE_DIR}/src/io/case_config.cpp
  ${CMAKE_SOURCE_DIR}/src/io/case_schema.cpp
  ${CMAKE_SOURCE_DIR}/src/io/case_text_screen.cpp
  ${CMAKE_SOURCE_DIR}/src/core/error.cpp)
target_include_directories(hfdem_fuzz_case_loader PRIVATE ${CMAKE_SOURCE_DIR}/src
  ${CMAKE_BINARY_DIR}/generated
  $<TARGET_PROPERTY:tomlplusplus::tomlplusplus,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(hfdem_fuzz_case_loader PRIVATE TOML_HEADER_ONLY=1)
set(HFDEM_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
  -fno-omit-frame-pointer -g)
target_compile_options(hfdem_fuzz_case_loader PRIVATE ${HFDEM_FUZZ_FLAGS})
target_link_options(hfdem_fuzz_case_loader PRIVATE ${HFDEM_FUZZ_FLAGS})
target_link_libraries(hfdem_fuzz_case_loader PRIVATE fmt::fmt)
