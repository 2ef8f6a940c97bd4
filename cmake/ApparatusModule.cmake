# apparatus_module(NAME DEPS <apparatus modules> LIBS <third-party targets>)
#
# Creates the static library apparatus_NAME (alias apparatus::NAME) from every .cpp in the
# calling folder. DEPS lists the apparatus floors below this one; linking only those keeps the
# layering honest: a header from a higher floor compiles but fails to link.
function(apparatus_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  set(target apparatus_${name})
  if(NOT sources)
    # A floor whose code has not been written yet still takes part in the layering.
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE "${PROJECT_SOURCE_DIR}")
    foreach(dep IN LISTS ARG_DEPS)
      target_link_libraries(${target} INTERFACE apparatus::${dep})
    endforeach()
    target_link_libraries(${target} INTERFACE ${ARG_LIBS} ${ARG_PRIVATE_LIBS})
    add_library(apparatus::${name} ALIAS ${target})
    return()
  endif()
  add_library(${target} STATIC ${sources})
  add_library(apparatus::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC "${PROJECT_SOURCE_DIR}")
  foreach(dep IN LISTS ARG_DEPS)
    target_link_libraries(${target} PUBLIC apparatus::${dep})
  endforeach()
  target_link_libraries(${target} PUBLIC ${ARG_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  apparatus_warnings(${target})
  # No code of ours reads errno after a math function; without this, every std::sqrt keeps a
  # branch and a library call for negative arguments, in the renderer's innermost loops. The
  # results are the same (sqrt is exact either way; other functions are still called).
  target_compile_options(${target} PRIVATE -fno-math-errno)
endfunction()

# Warnings we want on our own code only (third-party headers are SYSTEM includes).
function(apparatus_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter
                                           -Wno-missing-field-initializers)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 reports false positives inside std::string.
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
endfunction()
