# core: images and their files, colour, random numbers, hashing, errors, progress.
apparatus_module(core
  LIBS fmt::fmt OpenEXR::OpenEXR Imath::Imath PNG::PNG OpenSSL::Crypto Threads::Threads)
configure_file(version.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/version.cpp" @ONLY)
configure_file(paths.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/paths.cpp" @ONLY)
target_sources(apparatus_core PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/version.cpp"
                                      "${CMAKE_CURRENT_BINARY_DIR}/paths.cpp")

if(APPARATUS_BUILD_FUZZERS)
  # The image readers take files from anywhere (stimulus sets, environment maps): fuzz them.
  add_subdirectory(fuzz)
endif()
