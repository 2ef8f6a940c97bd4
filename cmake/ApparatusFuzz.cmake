# libFuzzer targets (APPARATUS_BUILD_FUZZERS, CMake preset `fuzz`, clang-14). bench/fuzz builds
# and runs them for a given time; docs/reliability.md describes them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "apparatus: APPARATUS_BUILD_FUZZERS needs clang (libFuzzer).\n"
                      "Install it with:   scripts/install-deps --fuzz\n"
                      "and configure with:   cmake --preset fuzz")
endif()

# apparatus_fuzz_instrument(LIBRARY): compile a module with coverage instrumentation (and the
# sanitizers) so that the fuzzer is guided through the code it tests, not only the harness.
function(apparatus_fuzz_instrument library)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(${library} INTERFACE -fsanitize=address,undefined)
endfunction()

# apparatus_fuzz_target(NAME [SOURCES extra.cpp...] LIBS lib...): one libFuzzer executable from
# NAME.cpp (in the calling folder) and any extra sources, written to build/fuzz/fuzz/NAME.
function(apparatus_fuzz_target name)
  cmake_parse_arguments(FUZZ "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp ${FUZZ_SOURCES})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ${FUZZ_LIBS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
endfunction()
