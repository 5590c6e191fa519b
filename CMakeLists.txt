cmake_minimum_required(VERSION 3.25)
project(mechsynth VERSION 0.1.0 LANGUAGES C CXX)

# Everything comes from Debian 12 packages; see third_party_notes.md.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# The network's matrix products and gates run 2-3x faster with the machine's
# vector units (AVX2/FMA); switch off for a binary that must run elsewhere.
option(MECHSYNTH_NATIVE "Optimise for this machine's CPU (-march=native)" ON)
if(MECHSYNTH_NATIVE)
  add_compile_options(-march=native -ffp-contract=off)
endif()

option(MECHSYNTH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(MECHSYNTH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Prefer the optimised SUNDIALS that scripts/build-sundials.sh makes from
# Debian's source package; Debian's binary package (unoptimised) also works.
set(MECHSYNTH_SUNDIALS_PREFIX "${PROJECT_SOURCE_DIR}/.deps/sundials" CACHE PATH "optimised SUNDIALS prefix")
# The command line's files share the header-only CLI11 and nlohmann-json,
# whose code each file compiles again (CLI11 alone is 7 s a file at -O3):
# compiled in batches, it is compiled once a batch.
option(MECHSYNTH_UNITY "Compile each library's and the command line's files in batches (unity build)" ON)
# SuiteSparse: KLU for the integrator's sparse solves, SuiteSparseQR (on
# CHOLMOD's matrices) for the rank analysis of large models.
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(KLU_LIBRARY klu REQUIRED)
find_library(SPQR_LIBRARY spqr REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
# libFuzzer targets for the three readers of user files (linkage, target CSV,
# network), beside the rest of the build (clang; .ci/run builds them with the
# sanitizers). Their libraries are instrumented for the fuzzer's coverage.
option(MECHSYNTH_FUZZ "Add libFuzzer targets for the readers of user files (needs clang)" OFF)

find_package(SUNDIALS 6.4 REQUIRED COMPONENTS idas nvecserial sunmatrixdense sunmatrixsparse sunlinsolklu
             HINTS "${MECHSYNTH_SUNDIALS_PREFIX}")
message(STATUS "SUNDIALS ${SUNDIALS_VERSION} from ${SUNDIALS_DIR}")
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
# Debian ships two configs named NLopt (C: NLopt::nlopt; C++: NLopt::nlopt_cxx);
# either carries the C API that nlopt.hpp (header-only) wraps.
if(TARGET NLopt::nlopt)
  set(MECHSYNTH_NLOPT NLopt::nlopt)
else()
  set(MECHSYNTH_NLOPT NLopt::nlopt_cxx)
endif()
find_package(doctest REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)
# MPI (OpenMPI from Debian) runs the command line's jobs on ranks under
# mpirun (apps/mpi_ranks.hpp); the libraries need none. On where it is found.
find_package(MPI COMPONENTS C QUIET)
option(MECHSYNTH_MPI "Share jobs among MPI ranks under mpirun (needs MPI)" ${MPI_C_FOUND})
if(MECHSYNTH_MPI)
  find_package(MPI COMPONENTS C REQUIRED)
  message(STATUS "MPI ${MPI_C_VERSION}: mpirun jobs on ranks (${MPIEXEC_EXECUTABLE})")
endif()

# The Python module (python/), on where Debian's pybind11-dev is found, for
# Debian's /usr/bin/python3 by default: the interpreter first on PATH may be
# another one, without Debian's numpy and torch. Its libraries go into a
# shared module, so they are compiled position-independent.
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
find_package(pybind11 2.10 CONFIG QUIET)
option(MECHSYNTH_PYTHON "Build the Python module mechsynth (needs pybind11 and numpy)" ${pybind11_FOUND})
if(MECHSYNTH_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

set(MECHSYNTH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(MECHSYNTH_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 warns inside its own avx512fintrin.h when Eigen uses AVX-512 (GCC bug 105593).
  list(APPEND MECHSYNTH_WARNINGS -Wno-maybe-uninitialized)
endif()

include(GNUInstallDirs)
# Code includes mechsynth's headers as they are installed,
# "mechsynth/LAYER/...": in the build tree, links to the layer folders.
set(MECHSYNTH_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${MECHSYNTH_INCLUDE_DIR}/mechsynth)
foreach(layer common multibody surrogate synth)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${layer} ${MECHSYNTH_INCLUDE_DIR}/mechsynth/${layer} SYMBOLIC)
endforeach()
add_subdirectory(common)
add_subdirectory(multibody)
add_subdirectory(surrogate)
add_subdirectory(synth)
add_subdirectory(apps)
if(MECHSYNTH_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

enable_testing()
add_subdirectory(tests)
if(MECHSYNTH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
