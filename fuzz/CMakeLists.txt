# libFuzzer targets (SKYMBD_FUZZ=ON, clang; `make fuzz`, fuzz/README.md). The top-level
# CMakeLists.txt compiles every library with -fsanitize=fuzzer-no-link,address,undefined; the
# targets here link libFuzzer's main (-fsanitize=fuzzer).

# LeakSanitizer's suppression of CLN's start-up allocation (src/support/lsan_suppressions.cpp),
# in every executable of this build as SKYMBD_SANITIZE does; without it every input "leaks"
if(NOT SKYMBD_SANITIZE)
  add_library(skymbd_fuzz_lsan OBJECT ${CMAKE_SOURCE_DIR}/src/support/lsan_suppressions.cpp)
  target_sources(skymbd_core INTERFACE $<TARGET_OBJECTS:skymbd_fuzz_lsan>)
endif()

foreach(target model_reader_fuzz cli_options_fuzz)
  add_executable(${target} ${target}.cpp)
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE skymbd::core CLI11::CLI11)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(fuzz_targets DEPENDS model_reader_fuzz cli_options_fuzz)
