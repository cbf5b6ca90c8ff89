# run(COMMAND...): runs a command in a ctest -P script, fails the script with its output if it
# fails, and leaves its standard output in last_output. Included by install_package_test.cmake
# and package_test.cmake.
function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGV}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
