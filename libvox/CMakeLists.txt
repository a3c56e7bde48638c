# The library: one target, modules as folders (see ../README.md and docs/).
file(GLOB_RECURSE VOX_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(libvox STATIC ${VOX_SOURCES})
add_library(vox::vox ALIAS libvox)
set_target_properties(libvox PROPERTIES OUTPUT_NAME vox POSITION_INDEPENDENT_CODE ON)
target_include_directories(libvox
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(libvox
  PUBLIC Eigen3::Eigen TBB::tbb
  PRIVATE CGAL::CGAL ZLIB::ZLIB PNG::PNG
  # Half-edge meshes (src/mesh/openmesh_tools.cpp only): Loop, quadric decimation, corner normals.
  OpenMeshCore OpenMeshTools
  # Header-only and used only in src/ (raw sidecar, metrics JSON): not part of the export.
  $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_definitions(libvox PUBLIC _USE_MATH_DEFINES)
# CGAL headers are noisy; they are only ever included from src/.
target_compile_definitions(libvox PRIVATE CGAL_DISABLE_ROUNDING_MATH_CHECK)
vox_warnings(libvox)

# --- install and CMake package: find_package(libvox CONFIG) -> libvox::vox (docs/library.md) --
# `cmake --install build --prefix P` installs lib/libvox.a, include/vox/**/*.hpp and
# lib/cmake/libvox/{libvoxConfig,libvoxConfigVersion,libvoxTargets*}.cmake (component
# libvox_Development). The exported target is libvox::vox; the same name is an alias here.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
add_library(libvox::vox ALIAS libvox)
set_target_properties(libvox PROPERTIES EXPORT_NAME vox)
target_compile_features(libvox PUBLIC cxx_std_20)  # the public headers are C++20
set(VOX_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/libvox
    CACHE STRING "Where the libvox CMake package is installed (relative to the prefix)")
install(TARGETS libvox EXPORT libvoxTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT libvox_Development
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/vox DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT libvox_Development FILES_MATCHING PATTERN "*.hpp")
install(EXPORT libvoxTargets NAMESPACE libvox:: DESTINATION ${VOX_INSTALL_CMAKEDIR}
  COMPONENT libvox_Development)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/libvoxConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/libvoxConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/libvoxConfigVersion.cmake
  DESTINATION ${VOX_INSTALL_CMAKEDIR} COMPONENT libvox_Development)

# libvoxConfig.cmake must find_dependency every package whose targets the export names: the
# public ones and, for a static library, the private ones too ($<LINK_ONLY:...>). The list is
# read from the target's INTERFACE_LINK_LIBRARIES once the whole project is configured (so a
# target_link_libraries added anywhere is seen): package = the part of "Pkg::target" before
# "::", found as the top-level CMakeLists.txt finds it.
function(vox_write_package_config)
  get_target_property(src libvox SOURCE_DIR)
  get_target_property(bin libvox BINARY_DIR)
  get_target_property(items libvox INTERFACE_LINK_LIBRARIES)
  set(packages "")
  foreach(item IN LISTS items)
    if(item MATCHES "^\\$<BUILD_INTERFACE:")
      continue()  # not exported
    endif()
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" item "${item}")
    if(item MATCHES "^([A-Za-z0-9_.+-]+)::")
      list(APPEND packages ${CMAKE_MATCH_1})
    elseif(item MATCHES "^OpenMesh(Core|Tools)$")  # OpenMesh exports un-namespaced targets
      list(APPEND packages OpenMesh)
    elseif(TARGET ${item})
      message(FATAL_ERROR "libvox links target '${item}' without a Pkg:: namespace: "
                          "libvoxConfig.cmake cannot tell which package provides it "
                          "(link its namespaced target, or extend vox_write_package_config)")
    endif()  # else a plain library name or flag: nothing to find
  endforeach()
  list(REMOVE_DUPLICATES packages)
  set(VOX_FIND_DEPENDENCIES "")
  foreach(pkg IN LISTS packages)
    if(pkg STREQUAL "Eigen3")
      string(APPEND VOX_FIND_DEPENDENCIES "find_dependency(Eigen3 3.3 NO_MODULE)\n")
    elseif(pkg STREQUAL "OpenMesh")  # CONFIG: CGAL's FindOpenMesh.cmake defines no targets
      string(APPEND VOX_FIND_DEPENDENCIES "find_dependency(OpenMesh CONFIG)\n")
    else()
      string(APPEND VOX_FIND_DEPENDENCIES "find_dependency(${pkg})\n")
    endif()
  endforeach()
  configure_package_config_file(${src}/cmake/libvoxConfig.cmake.in ${bin}/libvoxConfig.cmake
    INSTALL_DESTINATION ${VOX_INSTALL_CMAKEDIR})
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL vox_write_package_config)

# The Python module (pybind11; skipped with a message when pybind11-dev is missing).
add_subdirectory(python)
