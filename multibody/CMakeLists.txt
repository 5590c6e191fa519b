# The planar multibody engine, in layers that include only downward
# (tests/layering_check.cmake holds the rule):
#   model/       parameters, expressions, the Model and its geometry
#   elements/    one file per joint, driver and force: its rows or forces, Jacobians, energy
#   dae/         the elements composed: constraint and force equations, rank, singularity
#   builder/     ModelBuilder: validates a model (its rank included) and assigns its rows
#   format/      the linkage text format (lexer, parser, writer), on the builder
#   integrator/  the IDAS session, its SUNDIALS adapters and the Simulator
#   analysis/    what is computed from a finished run (energy, reactions, checks)
# multibody_core: everything but the integrator (a model, its format, its
# equations), without SUNDIALS: what a program that only reads, writes or
# checks linkage files links, and what the fuzzers instrument.
add_library(multibody_core
  model/expression.cpp
  model/model.cpp
  model/geometry.cpp
  model/linkage_catalogue.cpp
  dae/constraints.cpp
  dae/forces.cpp
  dae/dof.cpp
  dae/fold.cpp
  dae/prescribed.cpp
  dae/equations.cpp
  dae/equations_damped.cpp
  dae/equations_initial.cpp
  builder/model_builder.cpp
  format/linkage_lexer.cpp
  format/linkage_parser.cpp
  format/linkage_expressions.cpp
  format/linkage_statements.cpp
  format/linkage_writer.cpp
  format/linkage_rewrite.cpp
)
target_include_directories(multibody_core PUBLIC $<BUILD_INTERFACE:${MECHSYNTH_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(multibody_core PRIVATE ${KLU_INCLUDE_DIR})
target_link_libraries(multibody_core PUBLIC common Eigen3::Eigen PRIVATE ${SPQR_LIBRARY} ${CHOLMOD_LIBRARY})
target_compile_options(multibody_core PRIVATE ${MECHSYNTH_WARNINGS})

# multibody: the IDAS session and the Simulator, and the analyses of runs.
add_library(multibody
  integrator/step_history.cpp
  integrator/sample_batch.cpp
  integrator/dense_linear_solver.cpp
  integrator/fresh_newton.cpp
  integrator/fast_nvector.cpp
  integrator/condition_estimate.cpp
  integrator/idas_session.cpp
  integrator/singularity_monitor.cpp
  integrator/output_sampler.cpp
  # the run loop in the batch of what it calls every step (history,
  # sampler, monitor), so that those calls inline: 5 % of a run apart
  integrator/simulator_run.cpp
  integrator/simulator.cpp
  integrator/simulator_setup.cpp
  analysis/derivative_check.cpp
  analysis/inverse_dynamics.cpp
  analysis/energy.cpp
)
target_include_directories(multibody PUBLIC $<BUILD_INTERFACE:${MECHSYNTH_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(multibody PRIVATE ${KLU_INCLUDE_DIR})
target_link_libraries(multibody
  PUBLIC multibody_core
  PRIVATE SUNDIALS::idas SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunmatrixsparse SUNDIALS::sunlinsolklu ${KLU_LIBRARY})
target_compile_options(multibody PRIVATE ${MECHSYNTH_WARNINGS})
# Batches of files compile as one (MECHSYNTH_UNITY): their headers are parsed once a batch.
set_target_properties(multibody_core PROPERTIES UNITY_BUILD ${MECHSYNTH_UNITY} UNITY_BUILD_BATCH_SIZE 8)
set_target_properties(multibody PROPERTIES UNITY_BUILD ${MECHSYNTH_UNITY} UNITY_BUILD_BATCH_SIZE 8)
# The SUNDIALS adapters name their callbacks alike (content, solve, ...): each alone.
set_source_files_properties(integrator/dense_linear_solver.cpp integrator/fast_nvector.cpp integrator/fresh_newton.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
