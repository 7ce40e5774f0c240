# Standalone Simbody reference program for skymbd's validation.
# NOT part of the main skymbd build:
#     cmake -S validation -B validation/build && cmake --build validation/build
cmake_minimum_required(VERSION 3.16)
project(skymbd_simbody_ref CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Simbody REQUIRED)

# Debian's Simbody 3.7 is built WITHOUT -DNDEBUG. Code that includes its headers compiled
# WITH -DNDEBUG has been seen to crash (class layouts/inline checks differ between the
# library and the caller), so this project never defines NDEBUG: the flags are set here
# explicitly and the per-configuration flags CMake would add (which contain -DNDEBUG for
# Release/RelWithDebInfo/MinSizeRel) are cleared.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type (NDEBUG is removed anyway)" FORCE)
endif()
foreach(cfg RELEASE RELWITHDEBINFO MINSIZEREL DEBUG)
  set(CMAKE_CXX_FLAGS_${cfg} "" CACHE STRING "cleared: see the NDEBUG note" FORCE)
endforeach()

add_executable(simbody_ref simbody_ref.cpp)
target_compile_options(simbody_ref PRIVATE -O2 -g -UNDEBUG -Wall -Wextra)
target_include_directories(simbody_ref PRIVATE ${Simbody_INCLUDE_DIR})
target_link_libraries(simbody_ref PRIVATE ${Simbody_LIBRARIES})
