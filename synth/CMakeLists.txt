add_library(synth
  paper_case.cpp
  fourbar_closed_form.cpp
  npy.cpp
  parameter_space.cpp
  dataset.cpp
  progress.cpp
  simulator_physics.cpp
  synthesis.cpp
  comparison.cpp
  model_identity.cpp
  target_csv.cpp
)
target_include_directories(synth PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mechsynth>)
target_link_libraries(synth PUBLIC common multibody surrogate Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json ${MECHSYNTH_NLOPT})
target_compile_options(synth PRIVATE ${MECHSYNTH_WARNINGS})
