# The Python module `libvox` (docs/python.md): pybind11 from Debian's pybind11-dev, built into
# <build>/python/ (PYTHONPATH=<build>/python; `./vox python` sets it). Skipped with a message
# when pybind11 or the Python headers are missing, so the rest of the tree builds without them.
# Debian's interpreter (python3-numpy, python3-pytest are its packages) unless one is given:
# a python3 earlier on PATH (pyenv, a venv) may lack numpy.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)  # uses the Python3 found above
endif()
if(NOT pybind11_FOUND)
  message(STATUS "libvox Python module: skipped (pybind11 or the Python headers not found: "
                 "Debian pybind11-dev, python3-dev)")
  return()
endif()
# On by default where pybind11 is found, except in a sanitizer or fuzzer build (the module
# cannot load into an uninstrumented python3 there).
set(vox_python_default ON)
if(CMAKE_BUILD_TYPE STREQUAL "Sanitize" OR VOX_BUILD_FUZZ)
  set(vox_python_default OFF)
endif()
option(VOX_BUILD_PYTHON "Build the Python module libvox (needs pybind11-dev, python3-dev)"
       ${vox_python_default})
if(NOT VOX_BUILD_PYTHON)
  message(STATUS "libvox Python module: off (VOX_BUILD_PYTHON=OFF)")
  return()
endif()
message(STATUS "libvox Python module: on (pybind11 ${pybind11_VERSION}, Python ${Python3_VERSION})")

# NO_EXTRAS: no LTO (its link step warns "serial compilation" and gains nothing here), no strip.
pybind11_add_module(vox_python MODULE NO_EXTRAS libvox_module.cpp)
set_target_properties(vox_python PROPERTIES
  OUTPUT_NAME libvox
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
# camera_option.hpp: the front ends' camera text form (header-only, on the library's API).
target_include_directories(vox_python PRIVATE ${PROJECT_SOURCE_DIR}/experiments/harness)
target_compile_definitions(vox_python PRIVATE LIBVOX_VERSION="${PROJECT_VERSION}")
target_link_libraries(vox_python PRIVATE vox::vox)
vox_warnings(vox_python)
set(VOX_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "Folder of the Python module")
