# skymbd_bench: one Google Benchmark executable (lands in <build>/bin/), see docs/performance.md.
# Needs Google Benchmark (found by the top-level CMakeLists), CHOLMOD (SuiteSparse) and the
# Boost.Graph headers; scripts/install-deps.sh installs all three on Debian.
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATHS /usr/include/suitesparse PATH_SUFFIXES suitesparse REQUIRED)
find_package(Boost 1.70 REQUIRED CONFIG)  # header-only use: Boost::headers

add_executable(skymbd_bench bench_acceleration.cpp bench_limit.cpp bench_linalg.cpp bench_ordering.cpp
                            bench_partitioned.cpp bench_realtime.cpp)
target_include_directories(skymbd_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(skymbd_bench SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(skymbd_bench PRIVATE skymbd::core benchmark::benchmark benchmark::benchmark_main
                      ${CHOLMOD_LIBRARY} Boost::headers)
