# File plumbing every library shares: atomic writes that never replace a
# device, a pipe or a symlink.
add_library(common atomic_file.cpp)
target_include_directories(common PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(common PRIVATE ${MECHSYNTH_WARNINGS})
