# The Python module's pytest suite against the build tree's package (PYTHONPATH) and strata
# command (STRATA_EXE): one ctest test per test function (read from the files: `def test_...`
# at the start of a line), so that ctest -j spreads them and a skipped function shows as
# skipped in ctest's summary instead of hiding inside a passing file. A parametrized function
# is one ctest test for all its cases. Changing a file re-runs the configuration.
set(_python_tests test_heart test_data test_network test_examples test_editor test_modules test_editor_hostile
                  test_editor_page test_interrupt test_stubs test_animation test_notebooks
                  test_live_view)
foreach(_test IN LISTS _python_tests)
    set(_file ${CMAKE_CURRENT_SOURCE_DIR}/${_test}.py)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
    file(STRINGS ${_file} _definitions REGEX "^def test_[A-Za-z0-9_]+\\(")
    if(NOT _definitions)
        message(FATAL_ERROR "${_file}: no test functions found")
    endif()
    foreach(_definition IN LISTS _definitions)
        string(REGEX REPLACE "^def (test_[A-Za-z0-9_]+)\\(.*" "\\1" _function "${_definition}")
        add_test(NAME Python.${_test}.${_function}
                 COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider
                         ${_file}::${_function}
                 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
        set_tests_properties(Python.${_test}.${_function} PROPERTIES LABELS python TIMEOUT 600
            SKIP_REGULAR_EXPRESSION "[0-9]+ skipped"
            ENVIRONMENT "PYTHONPATH=${STRATA_PYTHON_BUILD_DIR};STRATA_EXE=$<TARGET_FILE:strata>;STRATA_TEST_PLUGIN=$<TARGET_FILE:volume_slice>;STRATA_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
    endforeach()
endforeach()
