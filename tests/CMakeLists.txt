find_package(GTest REQUIRED)
include(GoogleTest)

# skymbd_add_test(name source...): one GoogleTest binary, its tests registered with ctest
function(skymbd_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE skymbd::core GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SKYMBD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SKYMBD_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    SKYMBD_CLI="$<TARGET_FILE:skymbd>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

skymbd_add_test(linalg_test linalg/skyline_test.cpp linalg/ordering_test.cpp)
skymbd_add_test(assembly_test assembly/system_test.cpp)
skymbd_add_test(solvers_test solvers/solver_test.cpp)
skymbd_add_test(analysis_test analysis/analysis_test.cpp)
skymbd_add_test(dynamics_test analysis/dynamics_test.cpp)
skymbd_add_test(independent_chain_test reference/independent_chain_test.cpp)
skymbd_add_test(reference_test reference/reference_test.cpp)
# replaces operator new to count allocations, which AddressSanitizer's allocator does not allow
if(NOT SKYMBD_SANITIZE)
  skymbd_add_test(no_allocation_test analysis/no_allocation_test.cpp)
endif()
skymbd_add_test(io_test io/model_io_test.cpp)
skymbd_add_test(partitioned_test solvers/partitioned_test.cpp)
skymbd_add_test(cli_test cli/cli_test.cpp)
add_dependencies(cli_test skymbd)  # runs the built CLI
