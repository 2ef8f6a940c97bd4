cmake_minimum_required(VERSION 3.25)
project(apparatus VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Psychophysics of material and shape appearance")

# A build inside the source tree would mix generated files with the code; refuse it early.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "apparatus: in-source builds are refused. Use a build folder:\n"
                      "  cmake --preset release   (or: make test)\n"
                      "and remove the CMakeCache.txt and CMakeFiles/ just created here.")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# clangd, clang-tidy and editors read the compile commands.
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Options, each with its reason.
# Sanitizers catch memory and undefined-behaviour bugs in the test suite (make test-asan).
option(APPARATUS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# ThreadSanitizer needs a oneTBB built with it (scripts/build-tsan-tbb; the `tsan` preset points
# TBB_DIR there): Debian's libtbb is not instrumented, so every value handed to a task would be
# reported as a race.
option(APPARATUS_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
# The test executable and its data; off for a packaging build that only needs the CLI.
option(APPARATUS_BUILD_TESTS "Build the Catch2 test executable" ON)
# Benchmarks pull in baselines (OpenCV) that a lab machine does not need.
option(APPARATUS_BUILD_BENCH "Build the benchmarks in bench/" ON)
# libFuzzer targets need clang; a gcc build skips them.
option(APPARATUS_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
# Limit the compiled test folders while working on one module (e.g. "core;materials").
set(APPARATUS_TEST_MODULES "all" CACHE STRING "Test folders to compile into apparatus_tests")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # Rebuilds after a branch switch or a clean clone are much faster with a compiler cache.
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(ApparatusDependencies)
include(ApparatusModule)
if(APPARATUS_BUILD_FUZZERS)
  include(ApparatusFuzz)
endif()

# Software version recorded in manifests and session logs.
set(APPARATUS_GIT_REVISION "unknown")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${CMAKE_SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --short=10 HEAD
                  WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}"
                  OUTPUT_VARIABLE APPARATUS_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
endif()

# Floors, bottom to top (see ARCHITECTURE.md): a module links only the floors below it.
add_subdirectory(core)
add_subdirectory(materials)
add_subdirectory(protocols)
add_subdirectory(renderer)
add_subdirectory(stimuli)
add_subdirectory(experiments)
add_subdirectory(analysis)
add_subdirectory(apps)

if(APPARATUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(APPARATUS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
