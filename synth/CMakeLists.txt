add_library(synth
  paper_case.cpp
  fourbar_closed_form.cpp
)
target_include_directories(synth PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(synth PUBLIC multibody)
target_compile_options(synth PRIVATE ${MECHSYNTH_WARNINGS})
