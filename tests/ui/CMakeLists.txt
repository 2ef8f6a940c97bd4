# UI tests: the real GLFW window on a private Xvfb server, driven by xdotool (slider drags,
# clicks, keys), checking what the session stored. Skipped with a message when Xvfb or
# xdotool is missing (scripts/install-deps installs both).
find_program(APPARATUS_XVFB Xvfb)
find_program(APPARATUS_XDOTOOL xdotool)
if(NOT APPARATUS_XVFB OR NOT APPARATUS_XDOTOOL)
  message(STATUS "apparatus: UI tests skipped (install xvfb and xdotool: scripts/install-deps)")
  return()
endif()

# A short session through the window presenter, and a reader of its layout file.
add_executable(display_ui_driver display_ui_driver.cpp)
target_link_libraries(display_ui_driver PRIVATE apparatus::experiments nlohmann_json::nlohmann_json)
add_executable(display_ui_layout display_ui_layout.cpp)
target_link_libraries(display_ui_layout PRIVATE nlohmann_json::nlohmann_json)
apparatus_warnings(display_ui_driver)
apparatus_warnings(display_ui_layout)

# Under the sanitizers, leak checking is off for the windowed tests (memory errors are still
# caught): Mesa's GLX driver (swrast_dri.so) is unloaded when the window closes, so the few
# bytes it keeps cannot be traced to a library and told apart from our own.
function(apparatus_ui_sanitizer_env test)
  if(APPARATUS_SANITIZE)
    set_tests_properties(${test} PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  elseif(APPARATUS_SANITIZE_THREAD)
    set_tests_properties(${test} PROPERTIES ENVIRONMENT "${APPARATUS_TSAN_OPTIONS}")
  endif()
endfunction()

foreach(mode rating 2afc)
  add_test(NAME ui.display.${mode}
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/display_ui_test.sh" ${mode}
                   $<TARGET_FILE:display_ui_driver> $<TARGET_FILE:display_ui_layout>)
  set_tests_properties(ui.display.${mode} PROPERTIES LABELS "ui;display" TIMEOUT 120)
  apparatus_ui_sanitizer_env(ui.display.${mode})
endforeach()

# Input stamped as it arrives, not when the next frame reads it.
add_executable(display_input_timing display_input_timing.cpp)
target_link_libraries(display_input_timing PRIVATE apparatus::experiments)
apparatus_warnings(display_input_timing)
add_test(NAME ui.display.input-timing
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/display_input_timing_test.sh"
                 $<TARGET_FILE:display_input_timing>)
set_tests_properties(ui.display.input-timing PROPERTIES LABELS "ui;display" TIMEOUT 60)
apparatus_ui_sanitizer_env(ui.display.input-timing)

# End to end: `apparatus run --windowed` on a small protocol and stimulus set, then the study
# database is checked with sqlite3 (scripts/install-deps installs it).
find_program(APPARATUS_SQLITE3 sqlite3)
if(NOT APPARATUS_SQLITE3)
  message(STATUS "apparatus: end-to-end UI tests skipped (install sqlite3: scripts/install-deps)")
  return()
endif()
add_executable(display_ui_fixture display_ui_fixture.cpp)
target_link_libraries(display_ui_fixture PRIVATE apparatus::protocols apparatus::stimuli nlohmann_json::nlohmann_json)
target_include_directories(display_ui_fixture PRIVATE "${PROJECT_SOURCE_DIR}/tests")
foreach(mode rating 2afc)
  add_test(NAME ui.run.${mode}
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/display_run_test.sh" ${mode} $<TARGET_FILE:apparatus>
                   $<TARGET_FILE:display_ui_fixture> $<TARGET_FILE:display_ui_layout>)
  set_tests_properties(ui.run.${mode} PROPERTIES LABELS "ui;display" TIMEOUT 120)
  apparatus_ui_sanitizer_env(ui.run.${mode})
endforeach()
