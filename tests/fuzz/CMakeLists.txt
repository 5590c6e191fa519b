# libFuzzer harnesses of the three readers of user files. The libraries the
# readers live in carry the fuzzer's coverage instrumentation; the target-CSV
# reader is compiled into its harness, away from the rest of synth.
foreach(lib common multibody_core surrogate)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()
add_executable(fuzz_linkage fuzz_linkage.cpp)
target_link_libraries(fuzz_linkage PRIVATE multibody_core)
add_executable(fuzz_target_csv fuzz_target_csv.cpp ${PROJECT_SOURCE_DIR}/synth/synthesis/target_csv.cpp)
target_link_libraries(fuzz_target_csv PRIVATE multibody_core)
add_executable(fuzz_model_file fuzz_model_file.cpp)
target_link_libraries(fuzz_model_file PRIVATE surrogate)
foreach(fuzzer fuzz_linkage fuzz_target_csv fuzz_model_file)
  target_compile_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
endforeach()
