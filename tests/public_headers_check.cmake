# Every public header, preprocessed alone with the project's and Eigen's
# include paths: none may pull a SUNDIALS header, directly or through
# another (Debian puts SUNDIALS in /usr/include, so a compile alone would not
# show it: the dependency list is searched instead). The adapters that wrap
# SUNDIALS types are internal to multibody and listed here as such.
set(internal multibody/integrator/dense_linear_solver.hpp multibody/integrator/fast_nvector.hpp
    multibody/integrator/fresh_newton.hpp multibody/integrator/idas_session.hpp
    multibody/integrator/singularity_monitor.hpp multibody/integrator/simulator_impl.hpp)
file(GLOB_RECURSE headers RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/common/*.hpp ${SOURCE_DIR}/multibody/*.hpp
     ${SOURCE_DIR}/surrogate/*.hpp ${SOURCE_DIR}/synth/*.hpp)
list(REMOVE_ITEM headers ${internal})
list(LENGTH headers count)
if(count LESS 20)
  message(FATAL_ERROR "found only ${count} public headers under ${SOURCE_DIR}")
endif()
foreach(h ${headers})
  execute_process(COMMAND ${CXX} -std=c++20 -M -x c++ -I${INCLUDE_DIR} -I${EIGEN_DIR} ${SOURCE_DIR}/${h}
                  OUTPUT_VARIABLE deps ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${h} does not preprocess on its own:\n${err}")
  endif()
  if(deps MATCHES "(sundials|/idas/|/nvector/|/sunmatrix/|/sunlinsol/|/sunnonlinsol/)[^ ]*\\.h")
    message(FATAL_ERROR "${h} pulls a SUNDIALS header: ${CMAKE_MATCH_0}")
  endif()
endforeach()
message(STATUS "${count} public headers, none pulls a SUNDIALS header")
