# Synthesis, in layers: reference/ (the paper's case and its closed form),
# dataset/ (parameter spaces and simulated training sets), synthesis/ (the
# surrogate's physics term, targets, the methods), comparison/ (the protocol).
add_library(synth
  reference/paper_case.cpp
  reference/fourbar_closed_form.cpp
  dataset/parameter_space.cpp
  dataset/dataset.cpp
  dataset/dataset_reader.cpp
  dataset/dataset_folder.cpp
  dataset/chunk_file.cpp
  dataset/joined_file.cpp
  dataset/chunked_run.cpp
  synthesis/simulator_physics.cpp
  synthesis/design_space.cpp
  synthesis/trajectory_objective.cpp
  synthesis/path_objective.cpp
  synthesis/design_requirements.cpp
  synthesis/solver_options.cpp
  synthesis/synthesis_stop.cpp
  synthesis/nlopt_descent.cpp
  synthesis/levenberg_marquardt.cpp
  synthesis/local_descent.cpp
  synthesis/path_search.cpp
  synthesis/global_search.cpp
  synthesis/inverse_estimates.cpp
  synthesis/synthesis.cpp
  synthesis/standard_errors.cpp
  synthesis/path_defects.cpp
  synthesis/cognates.cpp
  synthesis/minima.cpp
  synthesis/distinct_mechanisms.cpp
  synthesis/path_alignment.cpp
  synthesis/placement.cpp
  synthesis/path_descriptor.cpp
  synthesis/path_network.cpp
  synthesis/path_index.cpp
  synthesis/trajectory_index.cpp
  synthesis/model_identity.cpp
  synthesis/target_csv.cpp
  comparison/comparison.cpp
)
target_include_directories(synth PUBLIC $<BUILD_INTERFACE:${MECHSYNTH_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(synth PUBLIC common multibody surrogate Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json ${MECHSYNTH_NLOPT})
target_compile_options(synth PRIVATE ${MECHSYNTH_WARNINGS})
# Batches of files compile as one (MECHSYNTH_UNITY): their headers are parsed once a batch.
set_target_properties(synth PROPERTIES UNITY_BUILD ${MECHSYNTH_UNITY} UNITY_BUILD_BATCH_SIZE 8)
