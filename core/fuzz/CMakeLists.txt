# libFuzzer targets for the image readers (configure with the `fuzz` preset: clang-14).
# bench/fuzz builds and runs them for a given time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "apparatus: APPARATUS_BUILD_FUZZERS needs clang (libFuzzer).\n"
                      "Install it with:   scripts/install-deps --fuzz\n"
                      "and configure with:   cmake --preset fuzz")
endif()

set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
               -fno-omit-frame-pointer)
# Instrument core (the readers and the header scan) so that coverage guides the fuzzer. OpenEXR
# and libpng are Debian's builds: not instrumented, but ASan still sees their heap use.
target_compile_options(apparatus_core PRIVATE ${fuzz_flags})
target_link_options(apparatus_core INTERFACE -fsanitize=address,undefined)

foreach(name fuzz_exr fuzz_png)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE apparatus::core)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
endforeach()
