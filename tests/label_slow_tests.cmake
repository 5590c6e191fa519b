# Run by CTest after doctest's discovered tests are added: the cases of the
# doctest suite "slow" get the CTest label "slow", so that a stage may leave
# them out (`ctest -LE slow`). doctest_discover_tests' own ADD_LABELS asks
# case by case with --test-case=NAME, which splits names at commas.
execute_process(COMMAND "${TESTS_EXECUTABLE}" --list-test-cases --test-suite=slow --no-version
                OUTPUT_VARIABLE listing RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "listing the slow test cases failed: ${status}")
endif()
string(REPLACE "\n" ";" listing "${listing}")
foreach(name IN LISTS listing)
  if(name STREQUAL "" OR name MATCHES "^===" OR name MATCHES "^\\[doctest\\] ")
    continue()
  endif()
  set_tests_properties("${name}" PROPERTIES LABELS slow)
endforeach()
