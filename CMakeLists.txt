cmake_minimum_required(VERSION 3.20)
project(skymbd VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# as a subproject (add_subdirectory, FetchContent) only the library is built, with no install rules
option(SKYMBD_BUILD_CLI "Build the command-line program skymbd" ${PROJECT_IS_TOP_LEVEL})
option(SKYMBD_BUILD_TESTS "Build the tests (they run the CLI too)" ${PROJECT_IS_TOP_LEVEL})
option(SKYMBD_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(SKYMBD_INSTALL "Install rules: the library, its headers, the CLI, the CMake package" ${PROJECT_IS_TOP_LEVEL})
if(SKYMBD_BUILD_TESTS AND NOT SKYMBD_BUILD_CLI)
  message(FATAL_ERROR "SKYMBD_BUILD_TESTS needs SKYMBD_BUILD_CLI (the tests run the command-line program)")
endif()
# every stage is compiled position-independent: the installed library is one shared object made of them
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
option(SKYMBD_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

add_compile_options(-Wall -Wextra)
if(SKYMBD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets in fuzz/ (`make fuzz`): clang only; every library is instrumented for
# coverage, ASan and UBSan (a UBSan report aborts, so the fuzzer counts it as a crash)
option(SKYMBD_FUZZ "Build the libFuzzer targets in fuzz/ (clang++, ASan, UBSan)" OFF)
if(SKYMBD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SKYMBD_FUZZ needs clang: configure with CXX=clang++-14 (see fuzz/README.md)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# the Python module (python/): not under the sanitizers or the fuzzer (an extension module would
# need the sanitizer runtime preloaded into python)
if(PROJECT_IS_TOP_LEVEL AND NOT SKYMBD_SANITIZE AND NOT SKYMBD_FUZZ)
  set(skymbd_python_default ON)
else()
  set(skymbd_python_default OFF)
endif()
option(SKYMBD_BUILD_PYTHON "Build the Python module skymbd (pybind11)" ${skymbd_python_default})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
if(SKYMBD_BUILD_CLI OR SKYMBD_FUZZ)
  find_package(CLI11 REQUIRED)
endif()
find_package(OpenMP REQUIRED)
find_package(PNG REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)

# one library per stage; dependencies flow one way (docs/architecture.md)
add_library(skymbd_linalg src/linalg/skyline.cpp src/linalg/ordering.cpp)
target_include_directories(skymbd_linalg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)

# printable user text in messages (used by the model and the expressions)
add_library(skymbd_text src/model/text.cpp)
target_include_directories(skymbd_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)

# expressions of t: GiNaC differentiates, muparser evaluates (the model holds them)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SKYMBD_EXPR_DEPS REQUIRED IMPORTED_TARGET muparser ginac)
add_library(skymbd_expr src/elements/expression.cpp)
target_include_directories(skymbd_expr PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(skymbd_expr PRIVATE PkgConfig::SKYMBD_EXPR_DEPS PUBLIC skymbd_text)

add_library(skymbd_model src/model/model.cpp)
target_include_directories(skymbd_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(skymbd_model PUBLIC Eigen3::Eigen skymbd_expr skymbd_text)

# the element types (joints, drivers, forces) and their one list; below assembly, above model
add_library(skymbd_elements src/elements/element.cpp src/elements/registry.cpp)
target_link_libraries(skymbd_elements PUBLIC skymbd_model)

add_library(skymbd_assembly src/assembly/system.cpp src/assembly/system_spatial.cpp)
target_link_libraries(skymbd_assembly PUBLIC skymbd_elements PRIVATE OpenMP::OpenMP_CXX)
# glibc's vector sine and cosine (libmvec, x86-64, part of libc6-dev): every body's rotation four
# at a time by the AVX2 functions where the CPU has AVX2 and FMA (chosen at run time), else two at
# a time by the SSE2 ones, 4x (SSE2) to 13x (AVX2) faster than scalar sincos (docs/performance.md,
# "Kernel", "Session 17"); without libmvec the scalar functions are used
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_LIBRARIES mvec)
check_cxx_source_compiles("
#include <immintrin.h>
extern \"C\" __m128d _ZGVbN2v_sin(__m128d);
extern \"C\" __m128d _ZGVbN2v_cos(__m128d);
extern \"C\" __attribute__((target(\"avx2\"))) __m256d _ZGVdN4v_sin(__m256d);
extern \"C\" __attribute__((target(\"avx2\"))) __m256d _ZGVdN4v_cos(__m256d);
__attribute__((target(\"avx2\"))) double four() {
  const __m256d x = _mm256_set1_pd(0.5);
  return _mm256_cvtsd_f64(_mm256_add_pd(_ZGVdN4v_sin(x), _ZGVdN4v_cos(x)));
}
int main(int argc, char**) {
  __m128d x = _mm_set1_pd(0.5); x = _mm_add_pd(_ZGVbN2v_sin(x), _ZGVbN2v_cos(x));
  return (argc > 5 ? four() : _mm_cvtsd_f64(x)) > 0 ? 0 : 1;
}
" SKYMBD_HAVE_LIBMVEC)
unset(CMAKE_REQUIRED_LIBRARIES)
if(SKYMBD_HAVE_LIBMVEC)
  target_compile_definitions(skymbd_assembly PRIVATE SKYMBD_HAVE_LIBMVEC=1)
  target_link_libraries(skymbd_assembly PRIVATE mvec)
endif()

add_library(skymbd_partition src/partition/partition.cpp)
target_link_libraries(skymbd_partition PUBLIC skymbd_model PRIVATE ${METIS_LIBRARY})
target_include_directories(skymbd_partition PRIVATE ${METIS_INCLUDE_DIR})

add_library(skymbd_solvers src/solvers/schur.cpp src/solvers/proposed.cpp src/solvers/conventional.cpp src/solvers/newton.cpp
            src/solvers/partitioned.cpp src/solvers/registry.cpp)
target_link_libraries(skymbd_solvers PUBLIC skymbd_assembly skymbd_linalg skymbd_partition PRIVATE OpenMP::OpenMP_CXX)
# the baseline stays serial: with -fopenmp Eigen would otherwise spread its dense LU over every
# core (and, on a loaded machine, run many times slower); the solvers are compared on one core
set_source_files_properties(src/solvers/conventional.cpp PROPERTIES COMPILE_DEFINITIONS EIGEN_DONT_PARALLELIZE)

add_library(skymbd_integrate src/integrate/integrator.cpp src/integrate/butcher.cpp src/integrate/explicit_rk.cpp src/integrate/bdf.cpp
            src/integrate/generalized_alpha.cpp)
target_include_directories(skymbd_integrate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# SUNDIALS (Debian libsundials-dev): CVODE's BDF for stiff models
find_package(SUNDIALS 6 REQUIRED CONFIG)
target_link_libraries(skymbd_integrate PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared)

add_library(skymbd_analysis src/analysis/analysis.cpp src/analysis/simulation.cpp src/analysis/reactions.cpp src/analysis/statics.cpp
  src/analysis/redundancy.cpp)
target_link_libraries(skymbd_analysis PUBLIC skymbd_solvers skymbd_integrate)

add_library(skymbd_io src/io/model_io.cpp src/io/yaml_tree.cpp src/io/ladder.cpp)
target_link_libraries(skymbd_io PUBLIC skymbd_model PRIVATE skymbd_elements skymbd_integrate yaml-cpp OpenMP::OpenMP_CXX)

# the animation page (src/output/animation.html) compiled in as a string; an edit of the page
# reconfigures
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/src/output/animation.html SKYMBD_ANIMATION_PAGE)
configure_file(src/output/animation_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/animation_page.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS src/output/animation.html)
# the spatial models' page (src/output/animation_spatial.html) draws with three.js, embedded in
# the page so that it stays one file that loads nothing: Debian's libjs-three (r111 in Debian 12),
# read here; without it configure stops (give another copy with -DSKYMBD_THREE_JS=FILE)
find_file(SKYMBD_THREE_JS three.min.js PATHS /usr/share/javascript/three /usr/share/nodejs/three/build
          NO_DEFAULT_PATH DOC "three.js (three.min.js) embedded in the spatial animation page")
if(NOT SKYMBD_THREE_JS OR NOT EXISTS "${SKYMBD_THREE_JS}")
  message(FATAL_ERROR "three.js not found: the spatial animation page (skymbd animate on a model with dimension: 3) "
                      "embeds it. Install Debian's libjs-three (apt-get install libjs-three, or scripts/install-deps.sh), "
                      "or give the file with -DSKYMBD_THREE_JS=/path/to/three.min.js")
endif()
file(READ ${SKYMBD_THREE_JS} SKYMBD_THREE_SOURCE)
# REVISION="111" (three.min.js) or REVISION = '111' (the unminified three.js): either quote
string(REGEX MATCH "REVISION *= *[\"']([0-9]+)[^\"']*[\"']" SKYMBD_THREE_REVISION_MATCH "${SKYMBD_THREE_SOURCE}")
set(SKYMBD_THREE_REVISION "${CMAKE_MATCH_1}")
if(SKYMBD_THREE_REVISION STREQUAL "")
  message(FATAL_ERROR "${SKYMBD_THREE_JS}: not three.js (no REVISION in it)")
endif()
# the page calls BufferGeometry.setAttribute (r110 and later) and names that r144 removed
# (CylinderBufferGeometry and the other *BufferGeometry aliases)
if(SKYMBD_THREE_REVISION LESS 110 OR SKYMBD_THREE_REVISION GREATER 143)
  message(FATAL_ERROR "${SKYMBD_THREE_JS}: three.js r${SKYMBD_THREE_REVISION}; the spatial animation page needs r110 to r143 "
                      "(it calls BufferGeometry.setAttribute, new in r110, and names removed in r144)")
endif()
string(FIND "${SKYMBD_THREE_SOURCE}" ")skymbd_three\"" SKYMBD_THREE_DELIM)
string(TOLOWER "${SKYMBD_THREE_SOURCE}" SKYMBD_THREE_LOWER)
string(FIND "${SKYMBD_THREE_LOWER}" "</script" SKYMBD_THREE_ENDS_SCRIPT)
string(FIND "${SKYMBD_THREE_LOWER}" "<!--" SKYMBD_THREE_COMMENT)
unset(SKYMBD_THREE_LOWER)
if(NOT SKYMBD_THREE_DELIM EQUAL -1 OR NOT SKYMBD_THREE_ENDS_SCRIPT EQUAL -1 OR NOT SKYMBD_THREE_COMMENT EQUAL -1)
  message(FATAL_ERROR "${SKYMBD_THREE_JS}: holds text that would end the page's script; cannot be embedded")
endif()
message(STATUS "three.js r${SKYMBD_THREE_REVISION} for the spatial animation page: ${SKYMBD_THREE_JS}")
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/src/output/animation_spatial.html SKYMBD_ANIMATION_SPATIAL_PAGE)
configure_file(src/output/animation_spatial_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/animation_spatial_page.cpp @ONLY)
unset(SKYMBD_THREE_SOURCE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS src/output/animation_spatial.html ${SKYMBD_THREE_JS})
# HDF5 results (output/hdf5_writer.hpp, docs/output.md) through the HDF5 C library, serial
# (Debian libhdf5-dev: pkg-config hdf5-serial; elsewhere CMake's FindHDF5)
pkg_check_modules(SKYMBD_HDF5 QUIET IMPORTED_TARGET hdf5-serial)
if(SKYMBD_HDF5_FOUND)
  add_library(skymbd_hdf5 INTERFACE)
  target_link_libraries(skymbd_hdf5 INTERFACE PkgConfig::SKYMBD_HDF5)
else()
  set(HDF5_PREFER_PARALLEL FALSE)
  find_package(HDF5 REQUIRED COMPONENTS C)
  add_library(skymbd_hdf5 INTERFACE)
  target_include_directories(skymbd_hdf5 INTERFACE ${HDF5_C_INCLUDE_DIRS})
  target_compile_definitions(skymbd_hdf5 INTERFACE ${HDF5_C_DEFINITIONS})
  target_link_libraries(skymbd_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
endif()
# PNG files (output/png.hpp) through libpng (Debian libpng-dev)
add_library(skymbd_output src/output/csv_writer.cpp src/output/csv_reader.cpp src/output/result_writer.cpp
            src/output/hdf5_writer.cpp src/output/hdf5_reader.cpp src/output/hdf5_support.cpp src/output/matrix_market.cpp
            src/output/files.cpp src/output/png.cpp src/output/animation.cpp src/output/animation_spatial.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/generated/animation_page.cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/animation_spatial_page.cpp)
target_link_libraries(skymbd_output PUBLIC skymbd_model skymbd_linalg PRIVATE skymbd_elements PNG::PNG skymbd_hdf5)
target_compile_definitions(skymbd_output PRIVATE SKYMBD_VERSION="${PROJECT_VERSION}")

# design studies (skymbd sweep, docs/sweep.md): a study file's runs, each the base model's document
# with its values written in and read again; one run's outputs; the table (CSV, or HDF5 through
# skymbd_output's HDF5 support)
add_library(skymbd_study src/study/study.cpp src/study/table_hdf5.cpp)
target_link_libraries(skymbd_study PUBLIC skymbd_model PRIVATE skymbd_analysis skymbd_io skymbd_output skymbd_hdf5 yaml-cpp)

add_library(skymbd_core INTERFACE)
target_link_libraries(skymbd_core INTERFACE skymbd_analysis skymbd_io skymbd_output)
add_library(skymbd::core ALIAS skymbd_core)
if(SKYMBD_SANITIZE)
  # LeakSanitizer's suppression of CLN's start-up allocation, in every executable (see the file)
  add_library(skymbd_lsan OBJECT src/support/lsan_suppressions.cpp)
  target_sources(skymbd_core INTERFACE $<TARGET_OBJECTS:skymbd_lsan>)
endif()

# the library a program embeds (find_package(skymbd), skymbd::skymbd; docs/api.md): every stage's
# objects in one shared libskymbd, their third-party libraries linked into it (only Eigen, used by
# the headers, is the user's); the headers are src/'s, under include/skymbd, and
# include/skymbd/skymbd.hpp the one to include
set(SKYMBD_STAGES skymbd_text skymbd_expr skymbd_model skymbd_elements skymbd_linalg skymbd_assembly skymbd_partition
    skymbd_solvers skymbd_integrate skymbd_analysis skymbd_io skymbd_output)
# (not in the fuzzing build, whose objects carry libFuzzer's instrumentation)
if(NOT SKYMBD_FUZZ)
  add_library(skymbd_shared SHARED)
  foreach(stage IN LISTS SKYMBD_STAGES)
    target_sources(skymbd_shared PRIVATE $<TARGET_OBJECTS:${stage}>)
  endforeach()
  target_link_libraries(skymbd_shared PRIVATE skymbd_core PUBLIC Eigen3::Eigen)
  target_include_directories(skymbd_shared PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
    $<INSTALL_INTERFACE:include> $<INSTALL_INTERFACE:include/skymbd>)
  target_compile_features(skymbd_shared PUBLIC cxx_std_20)
  set_target_properties(skymbd_shared PROPERTIES OUTPUT_NAME skymbd EXPORT_NAME skymbd VERSION ${PROJECT_VERSION} SOVERSION 0)
  add_library(skymbd::skymbd ALIAS skymbd_shared)
endif()

if(SKYMBD_BUILD_CLI)
  add_executable(skymbd src/cli/main.cpp src/cli/run_setup.cpp src/cli/pattern.cpp src/cli/check.cpp src/cli/plot.cpp
                 src/cli/animate.cpp src/cli/progress.cpp src/cli/sweep.cpp)
  target_link_libraries(skymbd PRIVATE skymbd::core skymbd_study CLI11::CLI11)
  # large blocks on huge pages (the file says why); the sanitizers keep their own operator new
  if(NOT SKYMBD_SANITIZE)
    target_sources(skymbd PRIVATE src/cli/huge_pages.cpp)
  endif()
  # MPI (Debian's libopenmpi-dev) for `mpirun -np K skymbd sweep`: initialised by the sweep
  # command only, and only under mpirun; without it the sweep runs in one process
  # (its C interface: the C++ bindings, deprecated, are not -Wextra clean)
  enable_language(C)
  find_package(MPI COMPONENTS C QUIET)
  if(MPI_C_FOUND)
    target_link_libraries(skymbd PRIVATE MPI::MPI_C)
    set_source_files_properties(src/cli/sweep.cpp PROPERTIES COMPILE_DEFINITIONS SKYMBD_HAVE_MPI=1)
  endif()
endif()

if(SKYMBD_INSTALL AND NOT SKYMBD_FUZZ)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS skymbd_shared EXPORT skymbdTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  if(SKYMBD_BUILD_CLI)
    install(TARGETS skymbd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
  install(DIRECTORY include/skymbd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # the headers skymbd.hpp includes, and no other (the rest is private); the test package_consumer
  # builds against them alone. The list is what `g++ -M` of skymbd.hpp names under src/.
  set(SKYMBD_PUBLIC_HEADERS model/model.hpp elements/expression.hpp elements/element.hpp elements/planar.hpp
      io/model_io.hpp assembly/system.hpp linalg/skyline.hpp solvers/linear_solver.hpp solvers/newton.hpp
      solvers/schur.hpp integrate/integrator.hpp analysis/analysis.hpp analysis/simulation.hpp
      analysis/reactions.hpp analysis/redundancy.hpp analysis/statics.hpp output/csv_writer.hpp
      output/csv_reader.hpp output/result_writer.hpp output/result_reader.hpp)
  foreach(h IN LISTS SKYMBD_PUBLIC_HEADERS)
    get_filename_component(dir ${h} DIRECTORY)
    install(FILES src/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skymbd/${dir})
  endforeach()
  install(EXPORT skymbdTargets NAMESPACE skymbd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skymbd)
  configure_package_config_file(cmake/skymbdConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/skymbdConfig.cmake
                                INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skymbd)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/skymbdConfigVersion.cmake COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/skymbdConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/skymbdConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skymbd)
endif()

if(SKYMBD_BUILD_PYTHON)
  if(SKYMBD_FUZZ)
    message(FATAL_ERROR "SKYMBD_BUILD_PYTHON needs the shared library, which SKYMBD_FUZZ does not build")
  endif()
  # the system's Python (Debian's, with python3-numpy and python3-pytest), not one earlier in PATH
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  add_subdirectory(python)
endif()

if(SKYMBD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SKYMBD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(SKYMBD_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
  endif()
endif()
