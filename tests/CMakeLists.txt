add_executable(mechsynth_tests
  main.cpp
  multibody/analysis/test_inverse_dynamics.cpp
  multibody/dae/test_constraints.cpp
  multibody/elements/test_revolute_joint.cpp
  multibody/elements/test_angle_driver.cpp
  multibody/elements/test_spring_damper.cpp
  multibody/elements/test_gravity_and_torque.cpp
  multibody/elements/test_prismatic_joint.cpp
  multibody/elements/test_point_force.cpp
  multibody/elements/test_gear_pair.cpp
  multibody/dae/test_prescribed.cpp
  multibody/dae/test_rank.cpp
  multibody/format/test_linkage_format.cpp
  multibody/integrator/test_dense_linear_solver.cpp
  multibody/integrator/test_dynamics.cpp
  multibody/integrator/test_fast_nvector.cpp
  multibody/integrator/test_nonfinite.cpp
  multibody/integrator/test_random_sensitivities.cpp
  multibody/integrator/test_scaling.cpp
  multibody/integrator/test_slider_crank.cpp
  multibody/integrator/test_slider_crank_dynamic.cpp
  multibody/integrator/test_singular_passage.cpp
  multibody/integrator/test_andrews_squeezer.cpp
  multibody/integrator/test_step_history.cpp
  multibody/integrator/test_tolerances.cpp
  multibody/model/test_model.cpp
  multibody/random_linkages.cpp
  common/test_atomic_file.cpp
  common/test_checksum.cpp
  common/test_folder_lock.cpp
  common/test_job_runner.cpp
  synth/test_options_valid.cpp
  surrogate/test_layers.cpp
  surrogate/test_training_parts.cpp
  surrogate/test_mixture.cpp
  surrogate/test_cvae.cpp
  synth/dataset/test_dataset.cpp
  synth/reference/test_fourbar_kinematics.cpp
  synth/reference/test_fourbar_general.cpp
  synth/reference/test_fourbar_singular.cpp
  synth/reference/test_paper_case.cpp
  synth/synthesis/test_physics_term.cpp
  synth/synthesis/test_shipped_networks.cpp
  synth/synthesis/test_synthesis.cpp
  synth/synthesis/test_identification.cpp
  synth/synthesis/test_free_timing.cpp
  synth/synthesis/test_path_placement.cpp
  synth/synthesis/test_cognates.cpp
  synth/synthesis/test_inexact_targets.cpp
  synth/synthesis/test_requirements.cpp
  synth/synthesis/test_path_descriptor.cpp
  synth/synthesis/test_path_network.cpp
  synth/synthesis/test_path_index.cpp
  synth/synthesis/test_trajectory_index.cpp
  synth/synthesis/test_distinct_mechanisms.cpp
  synth/synthesis/test_training.cpp
  apps/test_hostile_inputs.cpp
  apps/test_simulate_cli.cpp
  apps/test_train_cli.cpp
  apps/test_view_cli.cpp
  apps/test_synth_cli.cpp
  apps/test_compare_cli.cpp
)
target_compile_definitions(mechsynth_tests PRIVATE MECHSYNTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(mechsynth_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mechsynth_tests PRIVATE synth surrogate doctest::doctest nlohmann_json::nlohmann_json
                      SUNDIALS::nvecserial SUNDIALS::sunmatrixdense)  # the SUNDIALS adapters are tested directly
target_compile_definitions(mechsynth_tests PRIVATE MECHSYNTH_BINARY="$<TARGET_FILE:mechsynth>")
add_dependencies(mechsynth_tests mechsynth)
target_compile_options(mechsynth_tests PRIVATE ${MECHSYNTH_WARNINGS})
# Every doctest case is a CTest test of its own, with a timeout: a failure or
# a hang names its case, and one case cannot hide another's.
include(doctest)
doctest_discover_tests(mechsynth_tests PROPERTIES TIMEOUT 900)
# The cases of the suite "slow" (whole syntheses and trainings, run by the
# release stage) carry the label "slow": the sanitizer stage leaves them out.
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/slow_labels.cmake
     CONTENT "set(TESTS_EXECUTABLE [==[$<TARGET_FILE:mechsynth_tests>]==])\ninclude([==[${CMAKE_CURRENT_SOURCE_DIR}/label_slow_tests.cmake]==])\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/slow_labels.cmake)
# CMake splits a discovered name at ';', so such a case would silently run nothing.
add_test(NAME test_case_names_hold_no_semicolon
         COMMAND sh -c "! '$<TARGET_FILE:mechsynth_tests>' --list-test-cases --no-version | grep -q ';'")
# No public header pulls SUNDIALS (the installable libraries' contract).
get_target_property(eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME public_headers_pull_no_sundials_header
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DINCLUDE_DIR=${MECHSYNTH_INCLUDE_DIR}
                 -DCXX=${CMAKE_CXX_COMPILER} -DEIGEN_DIR=${eigen_include}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/public_headers_check.cmake)
option(MECHSYNTH_HEADER_CHECK "compile every installed header alone, as part of the build" OFF)
if(MECHSYNTH_HEADER_CHECK)
  include(header_check.cmake)
endif()
# The README's tour runs as written (a training with the physics term: the
# release stage's, label "slow").
add_test(NAME readme_tour_runs_as_written
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_tour.sh $<TARGET_FILE:mechsynth> ${PROJECT_SOURCE_DIR})
set_tests_properties(readme_tour_runs_as_written PROPERTIES LABELS slow)
# Includes run downward through the layers (model, elements, dae, builder, format, integrator, analysis; synth's).
add_test(NAME includes_run_downward_through_the_layers
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layering_check.cmake)
# MPI: two ranks give one process's results (tests/mpi/): the dataset's
# bytes (and a killed run resumed), the trained weights, the comparison.
if(MECHSYNTH_MPI)
  foreach(pair IN ITEMS "dataset_ranks;mpi_dataset_two_ranks_write_one_process_bytes"
                        "train_ranks;mpi_train_two_ranks_give_one_process_weights"
                        "compare_ranks;mpi_compare_two_ranks_give_one_report")
    list(GET pair 0 script)
    list(GET pair 1 name)
    add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/${script}.sh $<TARGET_FILE:mechsynth>
                                  ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR})
    set_tests_properties(${name} PROPERTIES TIMEOUT 300 PROCESSORS 2)  # two ranks: the two cores
  endforeach()
endif()

# The Python module's tests (pytest), one ctest per file so that they share
# the cores; the package is the build tree's, run by the Python it is for.
if(MECHSYNTH_PYTHON)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(file ${python_tests})
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME python_${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file})
    set_tests_properties(python_${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${MECHSYNTH_PYTHON_TREE};MECHSYNTH_BIN=$<TARGET_FILE:mechsynth>;MECHSYNTH_EXAMPLES=${PROJECT_SOURCE_DIR}/examples")
  endforeach()
endif()

# Every example's animated page (mechsynth view) in headless Chromium, the
# page's own self-test read from its DOM (browser/view_page.sh), one test per
# example so that they share the cores. Where Chromium is missing, the tests
# are not added and CMake says so (scripts/install-deps.sh installs it).
find_program(MECHSYNTH_CHROMIUM chromium)
if(MECHSYNTH_CHROMIUM)
  file(GLOB view_examples CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.linkage)
  foreach(model ${view_examples})
    get_filename_component(name ${model} NAME_WE)
    add_test(NAME view_in_chromium_${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_page.sh $<TARGET_FILE:mechsynth> ${model}
                     ${CMAKE_CURRENT_BINARY_DIR}/view_pages)
    set_tests_properties(view_in_chromium_${name} PROPERTIES LABELS browser)
  endforeach()
  # synth --view: a local fit of the paper's four-bar to a target of its own beside its cognates, the target drawn
  add_test(NAME view_in_chromium_synth_result
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_page.sh $<TARGET_FILE:mechsynth>
                   ${PROJECT_SOURCE_DIR}/examples/fourbar_paper.linkage ${CMAKE_CURRENT_BINARY_DIR}/view_pages
                   ${CMAKE_CURRENT_SOURCE_DIR}/browser/fourbar_target.csv)
  set_tests_properties(view_in_chromium_synth_result PROPERTIES LABELS browser)
  # a 10,001-sample run with every sample on the page (under 5 MB)
  add_test(NAME view_in_chromium_10001_samples
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_page.sh $<TARGET_FILE:mechsynth>
                   ${PROJECT_SOURCE_DIR}/examples/slider_crank_dynamic.linkage ${CMAKE_CURRENT_BINARY_DIR}/view_pages
                   --samples 10001)
  set_tests_properties(view_in_chromium_10001_samples PROPERTIES LABELS browser)
  # the controls driven as a user drives them (play, space, speed, scrub,
  # reset, toggles, export), on three kinds of model
  foreach(name jansen_leg slider_crank_dynamic scotch_yoke)
    add_test(NAME view_interaction_${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_interaction.sh $<TARGET_FILE:mechsynth>
                     ${PROJECT_SOURCE_DIR}/examples/${name}.linkage ${CMAKE_CURRENT_BINARY_DIR}/view_pages)
    set_tests_properties(view_interaction_${name} PROPERTIES LABELS browser)
  endforeach()
  # and on synth --view's page: three panels on one clock
  add_test(NAME view_interaction_synth_result
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_interaction.sh $<TARGET_FILE:mechsynth>
                   ${PROJECT_SOURCE_DIR}/examples/fourbar_paper.linkage ${CMAKE_CURRENT_BINARY_DIR}/view_pages
                   ${CMAKE_CURRENT_SOURCE_DIR}/browser/fourbar_target.csv)
  set_tests_properties(view_interaction_synth_result PROPERTIES LABELS browser)
else()
  message(WARNING "chromium not found: the view's browser tests are left out")
endif()
