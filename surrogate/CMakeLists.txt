# The surrogate library: templates on Eigen (float for training, double for
# the gradient checks) and the model file. It knows nothing of multibody.
add_library(surrogate instantiations.cpp model_file.cpp physics_term.cpp trainer.cpp trainer_checkpoint.cpp prediction.cpp
            mixture.cpp cvae.cpp)
target_include_directories(surrogate PUBLIC $<BUILD_INTERFACE:${MECHSYNTH_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(surrogate PUBLIC common Eigen3::Eigen Threads::Threads)
target_compile_options(surrogate PRIVATE ${MECHSYNTH_WARNINGS})
# Batches of files compile as one (MECHSYNTH_UNITY): their headers are parsed once a batch.
set_target_properties(surrogate PROPERTIES UNITY_BUILD ${MECHSYNTH_UNITY} UNITY_BUILD_BATCH_SIZE 8)
