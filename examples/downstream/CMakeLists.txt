# A project of its own that uses an installed mechsynth:
#   cmake --install build --prefix /opt/mechsynth
#   cmake -S examples/downstream -B build-downstream -DCMAKE_PREFIX_PATH=/opt/mechsynth
#   cmake --build build-downstream && ./build-downstream/downstream examples/fourbar_paper.linkage
cmake_minimum_required(VERSION 3.25)
project(mechsynth_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(mechsynth 0.1 REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE mechsynth::multibody)
