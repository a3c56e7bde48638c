# pytest suites of the Python module (libvox/python): the CLI and the module on the same
# scenes must give identical points, states, blockers and metrics; the examples in
# libvox/examples/python run here too. Added only when the module is built.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                RESULT_VARIABLE vox_pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(vox_pytest_missing)
  message(STATUS "libvox Python tests: skipped (${Python3_EXECUTABLE} lacks pytest or numpy: "
                 "Debian python3-pytest, python3-numpy)")
  return()
endif()
file(GLOB vox_py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(t ${vox_py_tests})
  get_filename_component(name ${t} NAME_WE)
  string(REGEX REPLACE "^test_" "" name ${name})
  add_test(NAME python.${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
  set_tests_properties(python.${name} PROPERTIES
    LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${VOX_PYTHON_DIR};VOX_CLI=$<TARGET_FILE:vox>;VOX_SOURCE_DIR=${PROJECT_SOURCE_DIR};VOX_SHARED_MESHES=${VOX_SHARED_MESHES};MPLBACKEND=Agg")
endforeach()
