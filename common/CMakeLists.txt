# File plumbing every library shares: atomic writes that never replace a
# device, a pipe or a symlink; reads with a size budget; file checksums;
# NumPy arrays; the progress bar.
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)
add_library(common atomic_file.cpp bounded_read.cpp checksum.cpp folder_lock.cpp npy.cpp progress.cpp)
target_include_directories(common PUBLIC $<BUILD_INTERFACE:${MECHSYNTH_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(common PRIVATE ${XXHASH_INCLUDE_DIR})
target_link_libraries(common PUBLIC Threads::Threads PRIVATE ${XXHASH_LIBRARY})
target_compile_options(common PRIVATE ${MECHSYNTH_WARNINGS})
# Eigen's objects are laid out for the vector units they were compiled for:
# code that links these libraries must use the same ones (a program built
# without -march=native against a native build corrupts its heap).
if(MECHSYNTH_NATIVE)
  target_compile_options(common INTERFACE -march=native)
endif()
# Batches of files compile as one (MECHSYNTH_UNITY): their headers are parsed once a batch.
set_target_properties(common PROPERTIES UNITY_BUILD ${MECHSYNTH_UNITY} UNITY_BUILD_BATCH_SIZE 8)
