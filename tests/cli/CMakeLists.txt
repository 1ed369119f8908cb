# CLI tests: run the real `mib` binary and check its exit code and output.
# mib_add_cli_test(NAME EXIT code OUTPUT regex ARGS args...)
#   The test passes when mib exits with `code` and its stdout+stderr matches the extended regex.
#   "$MIB_DATA" in ARGS is expanded by the runner to the data root; tests using it skip (exit 77)
#   when the data root is missing.
function(mib_add_cli_test name)
  cmake_parse_arguments(ARG "" "EXIT;OUTPUT" "ARGS" ${ARGN})
  add_test(NAME cli_${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh "${ARG_EXIT}" "${ARG_OUTPUT}"
                   $<TARGET_FILE:mib> ${ARG_ARGS}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(cli_${name} PROPERTIES LABELS cli SKIP_RETURN_CODE 77
    ENVIRONMENT "MIB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

file(GLOB MIB_CLI_TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(file ${MIB_CLI_TEST_FILES})
  include(${file})
endforeach()
