# The `vox` command-line program and the benchmarks.
file(GLOB VOX_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(vox ${VOX_CLI_SOURCES})
target_include_directories(vox PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(vox PRIVATE vox::vox CLI11::CLI11 fmt::fmt yaml-cpp)
vox_warnings(vox)

if(VOX_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB VOX_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(VOX_BENCH_SOURCES)
    add_executable(vox_bench ${VOX_BENCH_SOURCES})
    target_link_libraries(vox_bench PRIVATE vox::vox benchmark::benchmark_main)
    # The benchmark compares against CGAL directly (per-voxel Side_of_triangle_mesh).
    target_include_directories(vox_bench PRIVATE ${PROJECT_SOURCE_DIR}/libvox/src)
    target_link_libraries(vox_bench PRIVATE CGAL::CGAL)
    vox_warnings(vox_bench)
  endif()
endif()
