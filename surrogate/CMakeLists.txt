# The surrogate library: header-only templates on Eigen (float for training,
# double for the gradient checks). It knows nothing of multibody.
add_library(surrogate INTERFACE)
target_include_directories(surrogate INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(surrogate INTERFACE Eigen3::Eigen)
