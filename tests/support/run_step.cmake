# run_step(<what> <command>...): runs the command, prints "ok: <what> (N s)",
# or its output and FATAL_ERROR on a nonzero exit; its output is left in
# step_output. Included by the CMake -P scripts that build consumers of a
# fresh install (tests/embedding/consumers.cmake, tests/ogre/ogre_sample.cmake).
function(run_step what)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  string(TIMESTAMP t1 "%s")
  math(EXPR dt "${t1} - ${t0}")
  if(NOT rc EQUAL 0)
    message("${out}")
    message(FATAL_ERROR "FAILED: ${what} (exit ${rc})")
  endif()
  message(STATUS "ok: ${what} (${dt} s)")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()
