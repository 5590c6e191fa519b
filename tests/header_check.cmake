# Every installed header compiles alone: a translation unit that includes
# only it, as a user writes it (<mechsynth/LAYER/...>), checked with
# -fsyntax-only. A command each, so that they run in parallel within the
# build; included by tests/CMakeLists.txt under MECHSYNTH_HEADER_CHECK.
file(GLOB_RECURSE headers RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common/*.hpp
     ${PROJECT_SOURCE_DIR}/multibody/*.hpp ${PROJECT_SOURCE_DIR}/surrogate/*.hpp ${PROJECT_SOURCE_DIR}/synth/*.hpp)
# the SUNDIALS adapters, internal to multibody and not installed (cmake/install.cmake)
list(FILTER headers EXCLUDE REGEX "(dense_linear_solver|fast_nvector|fresh_newton|idas_session|singularity_monitor)\\.hpp$")
get_target_property(eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(stamps)
foreach(h ${headers})
  string(MAKE_C_IDENTIFIER ${h} id)
  set(unit ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.ok)
  file(CONFIGURE OUTPUT ${unit} CONTENT "#include <mechsynth/${h}>\n")
  add_custom_command(OUTPUT ${stamp}
                     COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${MECHSYNTH_INCLUDE_DIR}
                             -I${eigen_include} ${unit}
                     COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
                     DEPENDS ${unit} IMPLICIT_DEPENDS CXX ${unit}
                     COMMENT "${h} compiles alone" VERBATIM)
  list(APPEND stamps ${stamp})
endforeach()
add_custom_target(installed_headers_compile_alone ALL DEPENDS ${stamps})
