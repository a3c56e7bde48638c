cmake_minimum_required(VERSION 3.22)
project(libvox VERSION 0.1.0 LANGUAGES CXX)

# libvox — visible points of discrete surfaces (Thürmer, Pousset, Braquelaire, DGCI 2000).
# Every dependency comes from a Debian package through find_package; nothing is downloaded.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VOX_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VOX_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(VOX_WERROR "Treat warnings as errors" OFF)
option(VOX_BUILD_FUZZ "Build the libFuzzer targets (clang only; see fuzz/ and ./vox fuzz)" OFF)
if(VOX_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VOX_BUILD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  string(APPEND CMAKE_CXX_FLAGS " -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined")
  string(APPEND CMAKE_EXE_LINKER_FLAGS " -fsanitize=address,undefined")
endif()

# Sanitizer build type: cmake -DCMAKE_BUILD_TYPE=Sanitize
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
    CACHE STRING "Flags for the Sanitize build type")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "")

# Hardware popcount: the packed grids and the visibility bricks count bits in their inner
# loops, and without -mpopcnt std::popcount is a libgcc call. Used only when this machine's CPU
# has the instruction (the build runs where it is used); integer-only, so no result changes.
option(VOX_POPCNT "Use the POPCNT instruction when the build machine has it" ON)
if(VOX_POPCNT AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT CMAKE_CROSSCOMPILING)
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-mpopcnt")
  check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"popcnt\") ? 0 : 1; }"
                        VOX_HAVE_POPCNT)
  unset(CMAKE_REQUIRED_FLAGS)
  if(VOX_HAVE_POPCNT)
    add_compile_options(-mpopcnt)
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh CONFIG REQUIRED)  # before CGAL, whose FindOpenMesh.cmake would shadow it
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # header-only; every JSON reader and writer

function(vox_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(VOX_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

add_subdirectory(libvox)
add_subdirectory(experiments)
# `cmake --install build --prefix P`: the library, its headers and CMake package (rules in
# libvox/CMakeLists.txt, component libvox_Development) and the `vox` program (vox_Runtime).
include(GNUInstallDirs)
install(TARGETS vox RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT vox_Runtime)
if(VOX_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

if(VOX_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
