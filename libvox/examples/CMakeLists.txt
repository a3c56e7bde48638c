# SPDX-License-Identifier: GPL-3.0-or-later
# libvox examples: a standalone project that uses an installed libvox (docs/library.md).
#   cmake --install build --prefix /opt/libvox          # in the libvox checkout
#   cmake -S libvox/examples -B build-examples -DCMAKE_PREFIX_PATH=/opt/libvox
#   cmake --build build-examples && build-examples/scene_metrics paper:two-spheres
cmake_minimum_required(VERSION 3.22)
project(libvox_examples LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The package finds libvox's own dependencies (Eigen3, TBB, CGAL, ZLIB, PNG, ...) and gives
# one target; C++20 comes with it.
find_package(libvox 0.1 CONFIG REQUIRED)

foreach(example scene_metrics criteria_sweep mesh_topology)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE libvox::vox)
endforeach()
