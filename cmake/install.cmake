# `cmake --install`: the libraries (static), their public headers under
# include/mechsynth/, the `mechsynth` command, and a package that
# `find_package(mechsynth)` finds, with the targets mechsynth::common,
# mechsynth::multibody_core (no SUNDIALS), mechsynth::multibody, mechsynth::surrogate and mechsynth::synth.
# SUNDIALS, KLU, NLopt and xxHash are private: no installed header includes
# them, but a static library still needs them at link time, so the package
# finds them again (SUNDIALS where this build found it).
include(CMakePackageConfigHelpers)
# The files are libmechsynth_common.a and so on: a plain libcommon.a would
# collide with another project's in a shared prefix.
foreach(lib common multibody_core multibody surrogate synth)
  set_target_properties(${lib} PROPERTIES OUTPUT_NAME mechsynth_${lib})
endforeach()
install(TARGETS common multibody_core multibody surrogate synth EXPORT mechsynthTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS mechsynth RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# the public headers, in their layer folders: everything but the SUNDIALS
# adapters (tests/public_headers_check.cmake)
foreach(dir common multibody surrogate synth)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mechsynth/${dir}
          FILES_MATCHING PATTERN "*.hpp"
          PATTERN "dense_linear_solver.hpp" EXCLUDE PATTERN "fast_nvector.hpp" EXCLUDE PATTERN "fresh_newton.hpp" EXCLUDE
          PATTERN "idas_session.hpp" EXCLUDE PATTERN "singularity_monitor.hpp" EXCLUDE
          PATTERN "simulator_impl.hpp" EXCLUDE)
endforeach()
install(EXPORT mechsynthTargets NAMESPACE mechsynth:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mechsynth)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/mechsynthConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/mechsynthConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mechsynth)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mechsynthConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mechsynthConfig.cmake ${PROJECT_BINARY_DIR}/mechsynthConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mechsynth)
