# The view's page, compiled in as one string (reconfigured when it changes).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/view_page.html MECHSYNTH_VIEW_PAGE)
configure_file(view_page_template.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/view_page_template.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS view_page.html)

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
  compare_pictures.cpp
  lambda_sweep.cpp
  demo.cpp
  overlay_svg.cpp
  solutions_svg.cpp
  simulation_report.cpp
  svg.cpp
  view.cpp
  view_scene.cpp
  view_page.cpp
  view_solutions.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/view_page_template.cpp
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
