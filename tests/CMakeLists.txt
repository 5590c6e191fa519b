add_executable(mechsynth_tests
  main.cpp
  multibody/test_model.cpp
  multibody/test_fourbar_kinematics.cpp
  multibody/test_dynamics.cpp
  multibody/test_singular.cpp
  multibody/test_prescribed.cpp
  multibody/random_linkages.cpp
  multibody/test_random_sensitivities.cpp
  multibody/test_tolerances.cpp
  multibody/test_scaling.cpp
  multibody/test_nonfinite.cpp
  multibody/test_constraints.cpp
  multibody/test_fast_nvector.cpp
  multibody/test_step_history.cpp
  multibody/test_dense_linear_solver.cpp
  multibody/test_linkage_format.cpp
  multibody/test_inverse_dynamics.cpp
  apps/test_simulate_cli.cpp
  apps/test_synth_cli.cpp
  apps/test_hostile_inputs.cpp
  common/test_atomic_file.cpp
  synth/test_dataset.cpp
  synth/test_physics_term.cpp
  synth/test_training.cpp
  synth/test_shipped_networks.cpp
  synth/test_synthesis.cpp
  surrogate/test_layers.cpp
  surrogate/test_training_parts.cpp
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
# CMake splits a discovered name at ';', so such a case would silently run nothing.
add_test(NAME test_case_names_hold_no_semicolon
         COMMAND sh -c "! '$<TARGET_FILE:mechsynth_tests>' --list-test-cases --no-version | grep -q ';'")
# No public header pulls SUNDIALS (the installable libraries' contract).
get_target_property(eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME public_headers_pull_no_sundials_header
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DCXX=${CMAKE_CXX_COMPILER}
                 -DEIGEN_DIR=${eigen_include} -P ${CMAKE_CURRENT_SOURCE_DIR}/public_headers_check.cmake)
