add_executable(mechsynth
  main.cpp
  mpi_ranks.cpp
  search_options.cpp
  whole_numbers.cpp
  bench_scaling.cpp
  bench_engine.cpp
  bench_train.cpp
  bench_synth.cpp
  bench_ranks.cpp
  simulate.cpp
  parameter_values.cpp
  cognates.cpp
  dataset.cpp
  train.cpp
  train_paths.cpp
  index_paths.cpp
  synth.cpp
  compare.cpp
  lambda_sweep.cpp
  demo.cpp
  overlay_svg.cpp
  solutions_svg.cpp
  simulation_report.cpp
  svg.cpp
)
target_link_libraries(mechsynth PRIVATE synth CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(mechsynth PRIVATE ${PROJECT_SOURCE_DIR})  # its own "apps/..." headers
if(MECHSYNTH_MPI)
  target_link_libraries(mechsynth PRIVATE MPI::MPI_C)
  target_compile_definitions(mechsynth PRIVATE MECHSYNTH_WITH_MPI)
endif()
target_compile_options(mechsynth PRIVATE ${MECHSYNTH_WARNINGS})
if(MECHSYNTH_UNITY)
  set_target_properties(mechsynth PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()
target_compile_definitions(mechsynth PRIVATE MECHSYNTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
