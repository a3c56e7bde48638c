# One GoogleTest executable per module folder: tests/<module>/*_test.cpp -> test_<module>.
include(GoogleTest)
set(VOX_SHARED_MESHES "${PROJECT_SOURCE_DIR}/../shared/meshes" CACHE PATH "Shared test meshes (tests skip when absent)")
file(GLOB VOX_TEST_DIRS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${VOX_TEST_DIRS})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
    file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
    if(srcs)
      add_executable(test_${dir} ${srcs})
      target_include_directories(test_${dir} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/libvox/src)
      target_link_libraries(test_${dir} PRIVATE vox::vox GTest::gtest GTest::gtest_main)
      target_compile_definitions(test_${dir} PRIVATE
        VOX_SHARED_MESHES="${VOX_SHARED_MESHES}"
        VOX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        VOX_CLI="$<TARGET_FILE:vox>"
        VOX_BENCH_DIR="${PROJECT_BINARY_DIR}")
      if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/needs_cgal)
        target_link_libraries(test_${dir} PRIVATE CGAL::CGAL)
      endif()
      if(dir STREQUAL "cli" OR dir STREQUAL "harness" OR dir STREQUAL "scale" OR dir STREQUAL "conjecture")
        add_dependencies(test_${dir} vox)  # end-to-end tests run the program
      endif()
      if(dir STREQUAL "harness" OR dir STREQUAL "fuzz")
        target_link_libraries(test_${dir} PRIVATE vox_harness)  # fuzz: the config loader
      endif()
      if(dir STREQUAL "conjecture")
        target_link_libraries(test_${dir} PRIVATE vox_conjecture)
        add_dependencies(test_${dir} vox)  # the witness test runs `vox visible`
      endif()
      vox_warnings(test_${dir})
      gtest_discover_tests(test_${dir} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endif()
endforeach()

# Script tests (Python, standard library only).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME tools.bench_compare
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/bench_compare_test.py)
endif()
