# libFuzzer targets for the files a lab writes by hand and a session reads: display profiles
# and simulated-observer models. Each target compiles the one parser it fuzzes (instrumented,
# as a source of the target) and links core only: the parsers need nothing else from the
# module, and building the whole module (renderer, stimuli, display) with clang would cost far
# more than the fuzzing.
# Both use experiments/yaml_checks.hpp, whose "did you mean" comes from protocols/suggest.cpp.
set(deps apparatus::core yaml-cpp nlohmann_json::nlohmann_json)
set(suggest "${PROJECT_SOURCE_DIR}/protocols/suggest.cpp")
apparatus_fuzz_target(fuzz_display_profile
  SOURCES "${PROJECT_SOURCE_DIR}/experiments/display_profile.cpp" ${suggest} LIBS ${deps})
apparatus_fuzz_target(fuzz_observer
  SOURCES "${PROJECT_SOURCE_DIR}/experiments/observer.cpp" ${suggest} LIBS ${deps})
