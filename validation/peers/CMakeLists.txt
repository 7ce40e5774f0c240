# The other peers of issue 14's side-by-side timing (validation/README.md, "MuJoCo and DART"):
# mujoco_ref (Debian's libmujoco-dev) and dart_ref (libdart-dev), each built only where its
# library is found. A standalone project, NOT part of the main skymbd build:
#     cmake -S validation/peers -B validation/peers/build && cmake --build validation/peers/build
cmake_minimum_required(VERSION 3.16)
project(skymbd_peers CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(_src ${CMAKE_CURRENT_SOURCE_DIR}/..)

find_package(mujoco QUIET)
if(mujoco_FOUND)
  # Debian's mujocoTargets.cmake lists /usr/include/libqhull_r/ as an include directory of
  # mujoco::mujoco, which only libqhull-dev provides (and mujoco.h does not need): CMake stops
  # with "includes non-existent path". Keep only the directories that exist.
  get_target_property(_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_keep)
  foreach(_d IN LISTS _inc)
    if(EXISTS "${_d}")
      list(APPEND _keep "${_d}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_keep}")
  find_package(Threads REQUIRED)
  add_executable(mujoco_ref ${_src}/mujoco_ref.cpp)
  target_compile_options(mujoco_ref PRIVATE -Wall -Wextra)
  target_link_libraries(mujoco_ref PRIVATE mujoco::mujoco Threads::Threads)
  message(STATUS "mujoco_ref: MuJoCo ${mujoco_VERSION}")
else()
  message(STATUS "mujoco_ref: MuJoCo not found (Debian: libmujoco-dev), not built")
endif()

find_package(DART 6 QUIET COMPONENTS dart)
if(DART_FOUND)
  add_executable(dart_ref ${_src}/dart_ref.cpp)
  target_compile_options(dart_ref PRIVATE -Wall -Wextra)
  target_link_libraries(dart_ref PRIVATE dart)
  message(STATUS "dart_ref: DART ${DART_VERSION}")
else()
  message(STATUS "dart_ref: DART not found (Debian: libdart-dev), not built")
endif()

if(NOT mujoco_FOUND AND NOT DART_FOUND)
  message(WARNING "neither MuJoCo nor DART found: nothing to build")
endif()
