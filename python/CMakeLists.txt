# The Python module skymbd (docs/api.md): the compiled part _skymbd (pybind11, linked to
# libskymbd.so) and the package python/skymbd, laid out in ${CMAKE_BINARY_DIR}/python so the
# build tree is importable (PYTHONPATH=build/python), and installed by cmake --install.
# Python3: found by the top level (the tests use its interpreter too)
find_package(pybind11 2.6 CONFIG REQUIRED)
set(SKYMBD_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/skymbd)
pybind11_add_module(skymbd_python MODULE NO_EXTRAS module.cpp)  # no LTO: the module is a thin layer over libskymbd.so
target_link_libraries(skymbd_python PRIVATE skymbd::skymbd)
set_target_properties(skymbd_python PROPERTIES OUTPUT_NAME _skymbd LIBRARY_OUTPUT_DIRECTORY ${SKYMBD_PYTHON_DIR}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# the package's Python files beside it (copied again whenever they change: CMake re-runs)
set(SKYMBD_PYTHON_SOURCES skymbd/__init__.py)
foreach(f IN LISTS SKYMBD_PYTHON_SOURCES)
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

if(SKYMBD_INSTALL)
  # Debian's layout (lib/python3/dist-packages); another prefix: PYTHONPATH=<prefix>/<this dir>
  set(SKYMBD_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
      "Where cmake --install puts the Python package skymbd (relative to the prefix)")
  # from there to the library in lib/
  file(RELATIVE_PATH to_lib /${SKYMBD_PYTHON_INSTALL_DIR}/skymbd /${CMAKE_INSTALL_LIBDIR})
  set_target_properties(skymbd_python PROPERTIES INSTALL_RPATH "$ORIGIN/${to_lib}")
  install(TARGETS skymbd_python LIBRARY DESTINATION ${SKYMBD_PYTHON_INSTALL_DIR}/skymbd)
  install(FILES ${SKYMBD_PYTHON_SOURCES} DESTINATION ${SKYMBD_PYTHON_INSTALL_DIR}/skymbd)
endif()
