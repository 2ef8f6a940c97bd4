# One Catch2 executable for the whole suite; its folders mirror the modules.
apparatus_find_package(Catch2 catch2 2 CONFIG)
include(Catch)

set(test_modules core materials protocols renderer stimuli experiments analysis apps hardening)
if(NOT APPARATUS_TEST_MODULES STREQUAL "all")
  set(test_modules ${APPARATUS_TEST_MODULES})
endif()
set(test_sources "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp"
                 "${CMAKE_CURRENT_SOURCE_DIR}/support/run_command.cpp")
foreach(module IN LISTS test_modules)
  file(GLOB module_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp")
  list(APPEND test_sources ${module_tests})
endforeach()

add_executable(apparatus_tests ${test_sources})
target_link_libraries(apparatus_tests PRIVATE Catch2::Catch2 apparatus::core apparatus::materials
  apparatus::protocols apparatus::renderer apparatus::stimuli apparatus::experiments
  apparatus::analysis nlohmann_json::nlohmann_json)
target_include_directories(apparatus_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(apparatus_tests PRIVATE
  APPARATUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  APPARATUS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  APPARATUS_BINARY="$<TARGET_FILE:apparatus>")
add_dependencies(apparatus_tests apparatus)
apparatus_warnings(apparatus_tests)
set_target_properties(apparatus_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
set(APPARATUS_TSAN_OPTIONS "")
if(APPARATUS_SANITIZE_THREAD)
  set(APPARATUS_TSAN_OPTIONS "TSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")
endif()
if(APPARATUS_SANITIZE)
  # Leaks inside Debian's libraries (caches they keep until exit) are not ours: lsan.supp says
  # which. The CLI the tests start inherits the setting.
  set(APPARATUS_LSAN_OPTIONS
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
  catch_discover_tests(apparatus_tests WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
                       PROPERTIES ENVIRONMENT "${APPARATUS_LSAN_OPTIONS}")
elseif(APPARATUS_SANITIZE_THREAD)
  # Races inside Debian's libraries that are not instrumented are not ours: tsan.supp says which.
  catch_discover_tests(apparatus_tests WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
                       PROPERTIES ENVIRONMENT "${APPARATUS_TSAN_OPTIONS}")
else()
  catch_discover_tests(apparatus_tests WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
endif()

# Tests that are scripts around the real CLI or real services live in their folders.
file(GLOB script_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt")
foreach(file IN LISTS script_tests)
  get_filename_component(dir "${file}" DIRECTORY)
  add_subdirectory("${dir}")
endforeach()
