# libFuzzer targets for the files a lab writes by hand and a session reads: display profiles
# and simulated-observer models (configure with the `fuzz` preset: clang-14). bench/fuzz builds
# and runs them for a given time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "apparatus: APPARATUS_BUILD_FUZZERS needs clang (libFuzzer).\n"
                      "Install it with:   scripts/install-deps --fuzz\n"
                      "and configure with:   cmake --preset fuzz")
endif()

# Each target compiles the one parser it fuzzes, instrumented so that coverage guides the
# fuzzer, and links core only: both parsers need nothing else from the module, and building
# the whole module (renderer, stimuli, display) with clang would cost far more than the fuzzing.
set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
               -fno-omit-frame-pointer)
foreach(pair "fuzz_display_profile:display_profile" "fuzz_observer:observer")
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 name)
  list(GET pair 1 source)
  add_executable(${name} ${name}.cpp "${PROJECT_SOURCE_DIR}/experiments/${source}.cpp")
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE apparatus::core yaml-cpp nlohmann_json::nlohmann_json)
  target_compile_options(${name} PRIVATE ${fuzz_flags})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
endforeach()
