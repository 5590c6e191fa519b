add_library(multibody
  expression.cpp
  model.cpp
  geometry.cpp
  constraints.cpp
  forces.cpp
  dof.cpp
  prescribed.cpp
  step_history.cpp
  sample_batch.cpp
  equations.cpp
  dense_linear_solver.cpp
  fresh_newton.cpp
  fold.cpp
  fast_nvector.cpp
  simulator.cpp
  derivative_check.cpp
  condition_estimate.cpp
  inverse_dynamics.cpp
  energy.cpp
  linkage_lexer.cpp
  linkage_parser.cpp
  linkage_writer.cpp
  linkage_catalogue.cpp
)
target_include_directories(multibody PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mechsynth>)
target_include_directories(multibody PRIVATE ${KLU_INCLUDE_DIR})
target_link_libraries(multibody
  PUBLIC common Eigen3::Eigen
  PRIVATE SUNDIALS::idas SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunmatrixsparse SUNDIALS::sunlinsolklu ${KLU_LIBRARY})
target_compile_options(multibody PRIVATE ${MECHSYNTH_WARNINGS})
