# The hostile-input campaign (tests/hostile/generate.py, run.py; docs/robustness.md): a few
# thousand damaged model files and command lines against the built CLI, each with a timeout and
# an expected outcome. Generated afresh into the build directory every run; fails on a crash, a
# hang, a NaN in the output or an exit code 0 where the input must fail. About 2 minutes on one
# core (python3 tests/hostile/generate.py --full OUT gives the longer campaign).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME hostile_inputs
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run.py
                   --cli $<TARGET_FILE:skymbd> --workdir ${CMAKE_CURRENT_BINARY_DIR}/hostile --generate --jobs 1
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # a sanitizer build starts each process several times slower
  if(SKYMBD_SANITIZE)
    set_tests_properties(hostile_inputs PROPERTIES TIMEOUT 3600)
  else()
    set_tests_properties(hostile_inputs PROPERTIES TIMEOUT 600)
  endif()
else()
  message(STATUS "python3 not found: the hostile_inputs test is not registered")
endif()
