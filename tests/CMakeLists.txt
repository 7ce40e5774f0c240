find_package(GTest REQUIRED)
include(GoogleTest)

# skymbd_add_test(name source...): one GoogleTest binary, its tests registered with ctest
function(skymbd_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE skymbd::core GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SKYMBD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SKYMBD_REFERENCE_DIR="${CMAKE_SOURCE_DIR}/tests/reference/data"
    SKYMBD_CLI="$<TARGET_FILE:skymbd>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

skymbd_add_test(linalg_test linalg/skyline_test.cpp linalg/ordering_test.cpp)
skymbd_add_test(expression_test elements/expression_test.cpp)
target_link_libraries(expression_test PRIVATE skymbd_expr)
# counts operator new calls (not under AddressSanitizer, as no_allocation_test below)
if(NOT SKYMBD_SANITIZE)
  skymbd_add_test(expression_alloc_test elements/expression_alloc_test.cpp)
  target_link_libraries(expression_alloc_test PRIVATE skymbd_expr)
endif()
skymbd_add_test(assembly_test assembly/system_test.cpp assembly/spatial_system_test.cpp)
skymbd_add_test(element_sweep_test elements/element_sweep_test.cpp)
skymbd_add_test(spatial_elements_test elements/spatial_elements_test.cpp)
skymbd_add_test(solvers_test solvers/solver_test.cpp solvers/newton_test.cpp solvers/spatial_solver_test.cpp)
skymbd_add_test(analysis_test analysis/analysis_test.cpp)
skymbd_add_test(integrator_test integrate/integrator_test.cpp)
skymbd_add_test(dynamics_test analysis/dynamics_test.cpp)
skymbd_add_test(elements_physics_test analysis/elements_physics_test.cpp)
skymbd_add_test(redundancy_test analysis/redundancy_test.cpp)
skymbd_add_test(spatial_analyses_test analysis/spatial_analyses_test.cpp)
skymbd_add_test(independent_chain_test reference/independent_chain_test.cpp)
skymbd_add_test(reference_test reference/reference_test.cpp)
skymbd_add_test(spatial_dynamics_test reference/spatial_dynamics_test.cpp)
# replaces operator new to count allocations, which AddressSanitizer's allocator does not allow
if(NOT SKYMBD_SANITIZE)
  skymbd_add_test(no_allocation_test analysis/no_allocation_test.cpp)
endif()
skymbd_add_test(io_test io/model_io_test.cpp io/spatial_model_io_test.cpp io/yaml_tree_test.cpp)
target_link_libraries(io_test PRIVATE OpenMP::OpenMP_CXX)
skymbd_add_test(partitioned_test solvers/partitioned_test.cpp)
skymbd_add_test(cli_test cli/cli_test.cpp)
add_dependencies(cli_test skymbd)  # runs the built CLI
skymbd_add_test(pattern_test cli/pattern_test.cpp)
add_dependencies(pattern_test skymbd)  # runs the built CLI
skymbd_add_test(animation_test output/animation_test.cpp)
skymbd_add_test(csv_test output/csv_test.cpp)
# HDF5 results read back through the HDF5 C API (tests/output/h5_test_support.hpp)
skymbd_add_test(hdf5_test output/hdf5_test.cpp)
target_link_libraries(hdf5_test PRIVATE skymbd_hdf5)
skymbd_add_test(check_test cli/check_test.cpp)
add_dependencies(check_test skymbd)  # runs the built CLI
skymbd_add_test(plot_test cli/plot_test.cpp)
add_dependencies(plot_test skymbd)  # runs the built CLI
skymbd_add_test(hdf5_cli_test cli/hdf5_cli_test.cpp)
target_link_libraries(hdf5_cli_test PRIVATE skymbd_hdf5)
add_dependencies(hdf5_cli_test skymbd)  # runs the built CLI
# the HDF5 result read by h5py (Debian python3-h5py), skipped (77) where h5py is not installed
if(EXISTS /usr/bin/python3)
  add_test(NAME hdf5_h5py
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/output/h5py_test.py --cli $<TARGET_FILE:skymbd>
                   --source ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/h5py)
  set_tests_properties(hdf5_h5py PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
skymbd_add_test(sweep_test cli/sweep_test.cpp)
target_link_libraries(sweep_test PRIVATE skymbd_hdf5)  # the HDF5 table read back (h5_test_support.hpp)
add_dependencies(sweep_test skymbd)  # runs the built CLI
# the sweep under mpirun (2 ranks, loopback) against the serial sweep: the same table bytes;
# skipped (77) where mpirun is not installed
add_test(NAME sweep_mpi COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_mpi_test.sh $<TARGET_FILE:skymbd>
         ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/sweep_mpi)
set_tests_properties(sweep_mpi PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# skymbd against Simbody (validation/simbody_ref), only where Debian's libsimbody-dev is installed.
# The Simbody program is configured and built as its own project (no -DNDEBUG from this one; see
# validation/README.md) into <build>/validation.
find_package(Simbody QUIET)
if(Simbody_FOUND)
  set(SKYMBD_SIMBODY_REF ${CMAKE_BINARY_DIR}/validation/simbody_ref)
  add_custom_target(simbody_ref ALL
    COMMAND ${CMAKE_COMMAND} -S ${CMAKE_SOURCE_DIR}/validation -B ${CMAKE_BINARY_DIR}/validation
    COMMAND ${CMAKE_COMMAND} -E env --unset=MAKEFLAGS --unset=MFLAGS ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR}/validation
    BYPRODUCTS ${SKYMBD_SIMBODY_REF}
    COMMENT "validation/: the Simbody reference program (its own build, no NDEBUG)"
    VERBATIM)
  skymbd_add_test(simbody_test validation/simbody_test.cpp)
  target_compile_definitions(simbody_test PRIVATE SKYMBD_SIMBODY_REF="${SKYMBD_SIMBODY_REF}")
  add_dependencies(simbody_test simbody_ref skymbd)
endif()
skymbd_add_test(fuzz_regression_test fuzz_regression_test.cpp)
add_subdirectory(hostile)

# the animation page in headless Chromium (tests/animation/browser_test.py; Debian's chromium and
# chromium-driver, python3-pil, python3-yaml): skipped where they are not installed. Alone on
# the machine (its frame rate is measured); under the sanitizers without the 1000-body chain.
# The spatial page (three.js) in a second session with WebGL by SwiftShader, and in a third
# without WebGL (its notice).
if(EXISTS /usr/bin/python3)
  set(SKYMBD_BROWSER_ARGS)
  if(SKYMBD_SANITIZE)
    set(SKYMBD_BROWSER_ARGS --only-small)
  endif()
  add_test(NAME animation_browser
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/animation/browser_test.py --cli $<TARGET_FILE:skymbd>
                   --source ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/animation ${SKYMBD_BROWSER_ARGS})
  set_tests_properties(animation_browser PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 900)
endif()

# the installed CMake package used by a program of its own (tests/package/consumer_test.sh,
# examples/consumer); not under the sanitizers or the fuzzer (the consumer is built without them)
if(SKYMBD_INSTALL AND NOT SKYMBD_SANITIZE AND NOT SKYMBD_FUZZ)
  add_test(NAME package_consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/package)
  set_tests_properties(package_consumer PROPERTIES TIMEOUT 600)
endif()

# the Python module (tests/python, pytest): results equal the CLI's to the last bit, a PD loop,
# errors with the CLI's messages; run on the build tree's python/ directory
if(SKYMBD_BUILD_PYTHON)
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SKYMBD_CLI=$<TARGET_FILE:skymbd>;SKYMBD_SOURCE_DIR=${CMAKE_SOURCE_DIR};PYTHON=${Python3_EXECUTABLE}")
endif()
