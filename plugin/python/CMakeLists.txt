# The Python package `bigrasp`: the pybind11 extension bigrasp._bigrasp and the pure-Python
# modules, assembled in build/python/bigrasp/ (PYTHONPATH=build/python imports it) and
# installed where Debian's python3 finds it. It is built for the interpreter the top level found
# (Debian's /usr/bin/python3 unless -DPython3_EXECUTABLE says otherwise), so that it matches
# the python3 that has python3-numpy, python3-pandas and python3-distributed.
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_Development.Module_FOUND OR NOT pybind11_FOUND)
  message(STATUS "bigrasp: no Python module (needs pybind11-dev and python3-dev)")
  return()
endif()

set(BIGRASP_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/bigrasp)
pybind11_add_module(bigrasp_python MODULE src/bigrasp_module.cc)
set_target_properties(bigrasp_python PROPERTIES OUTPUT_NAME _bigrasp
                      LIBRARY_OUTPUT_DIRECTORY ${BIGRASP_PYTHON_PACKAGE_DIR})
target_link_libraries(bigrasp_python PRIVATE bigrasp::plugin_formats bigrasp::plugin_batch
                      nlohmann_json::nlohmann_json yaml-cpp bigrasp_warnings)

file(GLOB _python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bigrasp/*.py)
foreach(_source ${_python_sources})
  get_filename_component(_name ${_source} NAME)
  configure_file(${_source} ${BIGRASP_PYTHON_PACKAGE_DIR}/${_name} COPYONLY)
endforeach()

# Debian's python3 reads /usr/lib/python3/dist-packages for the prefix /usr and
# <prefix>/lib/python3.X/dist-packages otherwise (/usr/local by default).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_site lib/python3/dist-packages)
else()
  set(_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(BIGRASP_PYTHON_INSTALL_DIR ${_site} CACHE STRING
    "where cmake --install puts the Python package bigrasp (relative to the prefix)")
install(TARGETS bigrasp_python LIBRARY DESTINATION ${BIGRASP_PYTHON_INSTALL_DIR}/bigrasp)
install(FILES ${_python_sources} DESTINATION ${BIGRASP_PYTHON_INSTALL_DIR}/bigrasp)
