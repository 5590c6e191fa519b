add_executable(mechsynth
  main.cpp
  bench_engine.cpp
)
target_link_libraries(mechsynth PRIVATE synth CLI11::CLI11)
target_compile_options(mechsynth PRIVATE ${MECHSYNTH_WARNINGS})
