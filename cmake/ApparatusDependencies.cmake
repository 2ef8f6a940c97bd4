# Finds every third-party dependency. A missing one stops configuration with the exact
# command that installs it; scripts/install-deps is the one list of Debian packages.

function(apparatus_missing what package)
  message(FATAL_ERROR "apparatus: ${what} was not found.\n"
                      "Install it with:   sudo apt-get install ${package}\n"
                      "or install everything apparatus needs:   scripts/install-deps")
endfunction()

macro(apparatus_find_package name package)
  find_package(${name} ${ARGN} QUIET)
  if(NOT ${name}_FOUND)
    apparatus_missing("${name}" "${package}")
  endif()
endmacro()

find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  apparatus_missing("pkg-config" "pkg-config")
endif()

macro(apparatus_pkg_config prefix module package)
  pkg_check_modules(${prefix} QUIET IMPORTED_TARGET ${module})
  if(NOT ${prefix}_FOUND)
    apparatus_missing("${module} (pkg-config)" "${package}")
  endif()
endmacro()

set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)

apparatus_find_package(OpenEXR libopenexr-dev CONFIG)
apparatus_find_package(Imath libimath-dev CONFIG)
apparatus_find_package(PNG libpng-dev)
apparatus_find_package(OpenSSL libssl-dev)
apparatus_find_package(fmt libfmt-dev CONFIG)
apparatus_find_package(nlohmann_json nlohmann-json3-dev CONFIG)
apparatus_find_package(yaml-cpp libyaml-cpp-dev CONFIG)
apparatus_find_package(Eigen3 libeigen3-dev CONFIG)
apparatus_find_package(TBB libtbb-dev CONFIG)
apparatus_find_package(NLopt libnlopt-dev CONFIG)
apparatus_find_package(embree libembree-dev 3 CONFIG)
apparatus_find_package(glfw3 libglfw3-dev CONFIG)
apparatus_find_package(SQLite3 libsqlite3-dev)

find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp)
if(NOT CLI11_INCLUDE_DIR)
  apparatus_missing("CLI11" "libcli11-dev")
endif()
add_library(apparatus_cli11 INTERFACE)
target_include_directories(apparatus_cli11 SYSTEM INTERFACE "${CLI11_INCLUDE_DIR}")

find_path(TINYOBJ_INCLUDE_DIR tiny_obj_loader.h)
find_library(TINYOBJ_LIBRARY tinyobjloader)
if(NOT TINYOBJ_INCLUDE_DIR OR NOT TINYOBJ_LIBRARY)
  apparatus_missing("tinyobjloader" "libtinyobjloader-dev")
endif()
add_library(apparatus_tinyobj INTERFACE)
target_include_directories(apparatus_tinyobj SYSTEM INTERFACE "${TINYOBJ_INCLUDE_DIR}")
target_link_libraries(apparatus_tinyobj INTERFACE "${TINYOBJ_LIBRARY}")

# Embree's config file sets variables, not a target.
add_library(apparatus_embree INTERFACE)
target_include_directories(apparatus_embree SYSTEM INTERFACE ${EMBREE_INCLUDE_DIRS})
target_link_libraries(apparatus_embree INTERFACE ${EMBREE_LIBRARIES})

apparatus_pkg_config(EPOXY epoxy libepoxy-dev)
apparatus_pkg_config(EGL egl libegl-dev)
# Xlib: the window reads the X server's times of its input events (experiments/x11_input_times).
apparatus_pkg_config(X11 x11 libx11-dev)
apparatus_pkg_config(PLPLOT plplot-c++ libplplot-dev)
# stb_truetype rasterises the labels of contact sheets (a compiled libstb ships with libstb-dev).
apparatus_pkg_config(STB stb libstb-dev)
set(APPARATUS_FONT_FILE "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf" CACHE FILEPATH
    "TrueType font for labels in contact sheets and experiment screens")
if(NOT EXISTS "${APPARATUS_FONT_FILE}")
  apparatus_missing("the DejaVu Sans font" "fonts-dejavu-core")
endif()

# Debian ships Dear ImGui with its GLFW and OpenGL 3 backends compiled into libimgui.a.
find_path(IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui)
find_library(IMGUI_LIBRARY imgui)
if(NOT IMGUI_INCLUDE_DIR OR NOT IMGUI_LIBRARY)
  apparatus_missing("Dear ImGui" "libimgui-dev")
endif()
# The archive calls into the separately packaged stb (rect packing, TrueType). Declared as an
# imported archive that depends on stb, CMake places stb after it on every link line; listed
# only beside it, stb can land before the archive (when a lower floor links stb too) and the
# linker, with Debian's --as-needed, drops it as not needed yet.
add_library(apparatus_imgui_archive STATIC IMPORTED)
set_target_properties(apparatus_imgui_archive PROPERTIES
  IMPORTED_LOCATION "${IMGUI_LIBRARY}"
  INTERFACE_LINK_LIBRARIES "PkgConfig::STB;glfw;PkgConfig::EPOXY")
add_library(apparatus_imgui INTERFACE)
target_include_directories(apparatus_imgui SYSTEM INTERFACE "${IMGUI_INCLUDE_DIR}"
                                                            "${IMGUI_INCLUDE_DIR}/backends")
target_link_libraries(apparatus_imgui INTERFACE apparatus_imgui_archive)

if(APPARATUS_SANITIZE AND APPARATUS_SANITIZE_THREAD)
  message(FATAL_ERROR "apparatus: APPARATUS_SANITIZE and APPARATUS_SANITIZE_THREAD exclude each other")
endif()
if(APPARATUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(APPARATUS_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread)
  add_link_options(-fsanitize=thread)
endif()
