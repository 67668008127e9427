# The Python module's pytest suite, one ctest test per file (so ctest -j spreads them), against
# the build tree's package (PYTHONPATH) and strata command (STRATA_EXE).
set(_python_tests test_heart test_data test_network test_examples test_editor test_modules test_editor_hostile
                  test_editor_page test_interrupt test_stubs test_animation test_notebooks)
foreach(_test IN LISTS _python_tests)
    add_test(NAME Python.${_test}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/${_test}.py
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(Python.${_test} PROPERTIES LABELS python TIMEOUT 600
        ENVIRONMENT "PYTHONPATH=${STRATA_PYTHON_BUILD_DIR};STRATA_EXE=$<TARGET_FILE:strata>;STRATA_TEST_PLUGIN=$<TARGET_FILE:volume_slice>;STRATA_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
