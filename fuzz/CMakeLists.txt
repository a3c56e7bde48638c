# libFuzzer targets (clang only): cmake -DVOX_BUILD_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++;
# run them with `./vox fuzz [SECONDS]`. The sources are compiled with
# -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt). To keep the build
# short, the targets link a library of only the sources the readers need (not the CGAL-heavy
# voxelizer and references).
set(src ${PROJECT_SOURCE_DIR}/libvox/src)
file(GLOB VOX_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS ${src}/core/*.cpp ${src}/io/*.cpp)
list(APPEND VOX_FUZZ_LIB_SOURCES
  ${src}/camera/camera.cpp ${src}/ray/discrete_ray.cpp ${src}/visibility/visibility.cpp
  ${src}/mesh/primitive.cpp ${src}/mesh/mesh.cpp ${src}/mesh/mesh_io.cpp ${src}/mesh/off.cpp
  ${src}/mesh/obj.cpp ${src}/mesh/ply.cpp ${src}/mesh/stl.cpp ${src}/normals/normals.cpp
  ${src}/normals/true_normals.cpp ${src}/normals/vcm.cpp ${src}/exact/bvh.cpp ${src}/exact/cell_grid.cpp
  ${src}/mesh/openmesh_tools.cpp ${src}/mesh/validate.cpp
  ${PROJECT_SOURCE_DIR}/experiments/harness/config.cpp
  ${PROJECT_SOURCE_DIR}/experiments/harness/yaml_util.cpp
  ${PROJECT_BINARY_DIR}/experiments/harness/embedded_configs.cpp)
add_library(vox_fuzz_lib STATIC ${VOX_FUZZ_LIB_SOURCES})
target_include_directories(vox_fuzz_lib
  PUBLIC ${PROJECT_SOURCE_DIR}/libvox/include ${PROJECT_SOURCE_DIR}/experiments/harness
  PRIVATE ${src} ${PROJECT_BINARY_DIR}/experiments/harness)
target_compile_definitions(vox_fuzz_lib PUBLIC _USE_MATH_DEFINES PRIVATE CGAL_DISABLE_ROUNDING_MATH_CHECK)
target_link_libraries(vox_fuzz_lib PUBLIC Eigen3::Eigen TBB::tbb yaml-cpp ZLIB::ZLIB
  PRIVATE CGAL::CGAL PNG::PNG nlohmann_json::nlohmann_json
  OpenMeshCore OpenMeshTools)  # true:phong normals (true_normals.cpp)

add_custom_target(vox_fuzz_targets)
foreach(t vol binvox nrrd vti raw points_ply config mesh)
  add_executable(fuzz_${t} fuzz_target.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE VOX_FUZZ_TARGET="${t}")
  target_link_libraries(fuzz_${t} PRIVATE vox_fuzz_lib)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(vox_fuzz_targets fuzz_${t})
endforeach()
