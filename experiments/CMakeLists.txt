# experiments: trial planning, the SQLite store, displays, screens, observers.

apparatus_module(experiments DEPS core protocols stimuli
  LIBS SQLite::SQLite3 nlohmann_json::nlohmann_json
  # yaml-cpp reads display profiles.
  PRIVATE_LIBS apparatus_imgui glfw PkgConfig::EPOXY PkgConfig::EGL PkgConfig::X11 yaml-cpp)

if(APPARATUS_BUILD_FUZZERS)
  # Display profiles and observer models are hand-written YAML that sessions read: fuzz them.
  add_subdirectory(fuzz)
endif()
