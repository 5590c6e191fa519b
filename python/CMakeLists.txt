# The Python module (pybind11, found with the Python it is for in the
# top-level CMakeLists.txt).
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(_mechsynth MODULE NO_EXTRAS module.cpp bind_model.cpp bind_simulation.cpp bind_batch.cpp
                     bind_dataset.cpp bind_synth.cpp bind_compare.cpp)
target_link_libraries(_mechsynth PRIVATE multibody synth)
target_compile_options(_mechsynth PRIVATE ${MECHSYNTH_WARNINGS})
# The package in the build tree as it is installed: mechsynth/ with the
# module beside its Python files, so that tests run it from here.
set(MECHSYNTH_PYTHON_TREE ${PROJECT_BINARY_DIR}/python)
set_target_properties(_mechsynth PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MECHSYNTH_PYTHON_TREE}/mechsynth)
file(GLOB MECHSYNTH_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mechsynth/*.py)
foreach(f ${MECHSYNTH_PY_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${MECHSYNTH_PYTHON_TREE}/mechsynth/${name} COPYONLY)
endforeach()
set(MECHSYNTH_PYTHON_TREE ${MECHSYNTH_PYTHON_TREE} PARENT_SCOPE)

# Installed where that Python looks (Debian: PREFIX/lib/python3.X/dist-packages).
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sys; print(f'python{sys.version_info[0]}.{sys.version_info[1]}')"
                OUTPUT_VARIABLE MECHSYNTH_PYTHON_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE)
set(MECHSYNTH_PYTHON_INSTALL_DIR lib/${MECHSYNTH_PYTHON_VERSION}/dist-packages
    CACHE STRING "where the package mechsynth is installed, relative to the prefix")
install(TARGETS _mechsynth LIBRARY DESTINATION ${MECHSYNTH_PYTHON_INSTALL_DIR}/mechsynth)
install(FILES ${MECHSYNTH_PY_FILES} DESTINATION ${MECHSYNTH_PYTHON_INSTALL_DIR}/mechsynth)

# The binding's benchmark: one call's overhead over the same C++ call, and a
# batch's throughput against `mechsynth dataset` (python/bench/bench_binding.py).
add_custom_target(bench_python
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${MECHSYNTH_PYTHON_TREE}
          ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_binding.py
          --bin $<TARGET_FILE:mechsynth> --examples ${PROJECT_SOURCE_DIR}/examples
  DEPENDS _mechsynth mechsynth USES_TERMINAL)
