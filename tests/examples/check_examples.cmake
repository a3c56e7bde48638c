# SPDX-License-Identifier: GPL-3.0-or-later
# CTest examples.find_package (tests/CMakeLists.txt): install this build tree into a prefix
# under the build dir, configure libvox/examples against it with find_package(libvox CONFIG)
# only, build it and run every example, checking its exit code and output. The expected
# numbers of the built-in scenes are those of the committed results (results/paper-fig6 and
# paper-fig7 cells.csv: ortho (0,0,-1) and oblique (0.3,0.2,-1), halfspace, true normals, mesh
# reference), computed there by the experiment harness. Nothing is downloaded.
#
#   cmake -DVOX_BINARY_DIR=... -DVOX_EXAMPLES_DIR=... -DVOX_WORK_DIR=... -DVOX_GENERATOR=...
#         [-DVOX_MAKE_PROGRAM=...] -DVOX_CXX_COMPILER=... -DVOX_BUILD_TYPE=...
#         [-DVOX_CXX_FLAGS=... -DVOX_CXX_FLAGS_CONFIG=... -DVOX_LINKER_FLAGS=...
#          -DVOX_LINKER_FLAGS_CONFIG=...] [-DVOX_SHARED_MESHES=...] -P check_examples.cmake
cmake_minimum_required(VERSION 3.22)

foreach(var VOX_BINARY_DIR VOX_EXAMPLES_DIR VOX_WORK_DIR VOX_GENERATOR VOX_CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "check_examples.cmake: ${var} is not set")
  endif()
endforeach()
if(NOT VOX_BUILD_TYPE)
  set(VOX_BUILD_TYPE Release)
endif()
string(TOUPPER "${VOX_BUILD_TYPE}" config)
set(prefix "${VOX_WORK_DIR}/prefix")
set(build "${VOX_WORK_DIR}/build")

# Run a command; stop the test with its output when it fails. The output is left in `out`.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE stdout
                  ERROR_VARIABLE stderr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}): ${ARGN}\n${stdout}\n${stderr}")
  endif()
  set(out "${stdout}" PARENT_SCOPE)
endfunction()

# Every regex must match the output of `what`.
function(expect what text)
  foreach(re IN LISTS ARGN)
    if(NOT text MATCHES "${re}")
      message(FATAL_ERROR "${what}: output does not match '${re}':\n${text}")
    endif()
  endforeach()
  message(STATUS "${what}: ok")
endfunction()

# 1. Install (the whole tree, as `cmake --install build --prefix P` does).
file(REMOVE_RECURSE "${VOX_WORK_DIR}")
run("install" ${CMAKE_COMMAND} --install "${VOX_BINARY_DIR}" --prefix "${prefix}")
foreach(f lib/libvox.a include/vox/scene/load.hpp include/vox/core/grid.hpp
          lib/cmake/libvox/libvoxConfig.cmake lib/cmake/libvox/libvoxConfigVersion.cmake
          lib/cmake/libvox/libvoxTargets.cmake bin/vox)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "install: ${prefix}/${f} is missing")
  endif()
endforeach()
file(GLOB_RECURSE private RELATIVE "${prefix}" "${prefix}/include/*cgal*" "${prefix}/include/*.cpp")
if(private)
  message(FATAL_ERROR "install: private files under include/: ${private}")
endif()

# 2. Configure the examples against the prefix only (no package registry, no build tree), with
#    this build's compiler and flags (a sanitizer build's library needs the same flags).
set(args -S "${VOX_EXAMPLES_DIR}" -B "${build}" -G "${VOX_GENERATOR}"
    "-DCMAKE_BUILD_TYPE=${VOX_BUILD_TYPE}" "-DCMAKE_PREFIX_PATH=${prefix}"
    "-DCMAKE_CXX_COMPILER=${VOX_CXX_COMPILER}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    "-DCMAKE_CXX_FLAGS=${VOX_CXX_FLAGS}" "-DCMAKE_CXX_FLAGS_${config}=${VOX_CXX_FLAGS_CONFIG}"
    "-DCMAKE_EXE_LINKER_FLAGS=${VOX_LINKER_FLAGS}"
    "-DCMAKE_EXE_LINKER_FLAGS_${config}=${VOX_LINKER_FLAGS_CONFIG}")
if(VOX_MAKE_PROGRAM)
  list(APPEND args "-DCMAKE_MAKE_PROGRAM=${VOX_MAKE_PROGRAM}")
endif()
run("configure examples" ${CMAKE_COMMAND} ${args})
file(STRINGS "${build}/CMakeCache.txt" dir REGEX "^libvox_DIR:")
if(NOT dir STREQUAL "libvox_DIR:PATH=${prefix}/lib/cmake/libvox")
  message(FATAL_ERROR "configure examples: libvox found outside the prefix: ${dir}")
endif()

# 3. Build.
run("build examples" ${CMAKE_COMMAND} --build "${build}" --parallel 2)

# 4. Run. Built-in scenes always; a shared mesh when the folder is there.
run("scene_metrics" "${build}/scene_metrics" paper:two-spheres true)
expect("scene_metrics paper:two-spheres" "${out}" "8351 surface points" "reference mesh"
       "\nvisible 2426\n" "\nexact_visible 3850\n" "\nfp 4\n" "\nfn 1428\n" "\nuncovered_fn 0\n"
       "\nintrusions 0\n" "\ngaps 2\n")

run("criteria_sweep" "${build}/criteria_sweep")
expect("criteria_sweep paper:two-cuboids" "${out}" "8766 surface points, 4133 exactly visible"
       "\nhalfspace +26 +4080 +[0-9]+ +[0-9]+ +39 +92\n"
       "\nhalfspace +6 +4006 +[0-9]+ +[0-9]+ +37 +164\n"
       "\nstrict +6 " "\ntangent +26 " "\nskip:1 +6 " "\nskip:2 +26 ")

run("mesh_topology" "${build}/mesh_topology")
expect("mesh_topology paper:two-cuboids" "${out}" "\n  o6_connected +pass "
       "\nobject 1: [0-9]+ of 17 checks pass\n" "\nobject 2: [0-9]+ of 17 checks pass\n")

set(bunny "${VOX_SHARED_MESHES}/bunny.obj")
if(VOX_SHARED_MESHES AND EXISTS "${bunny}")
  run("scene_metrics" "${build}/scene_metrics" "${bunny}" tw)
  expect("scene_metrics bunny.obj" "${out}" "1 objects" "reference mesh" "\nprecision 0\\.9"
         "\nrecall 0\\.[5-9]")
  run("mesh_topology" "${build}/mesh_topology" "${bunny}")
  expect("mesh_topology bunny.obj" "${out}" "6598 faces, 1 components.*: watertight\n"
         "\n  o6_connected +pass " "\nobject 1: [0-9]+ of 17 checks pass\n")
else()
  message(STATUS "mesh examples skipped: ${bunny} is absent")
endif()
