# Plugin modules for the loader's tests (test_modules.cpp), built as a user's would be: MODULE
# libraries linking strata_hybrid, named <module>.so. Each lies in a folder of its own kind, so
# that a folder on STRATA_MODULE_PATH holds only what a test means it to: good/ the two that
# load, bad/ those the loader must refuse.
function(strata_test_module target folder)
    add_library(${target} MODULE ${ARGN})
    target_link_libraries(${target} PRIVATE strata_hybrid strata_warnings)
    set_target_properties(${target} PROPERTIES
        PREFIX ""
        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${folder})
endfunction()

strata_test_module(plugin_test good plugin_test_module.cpp)
# The module's shaders lie next to it, as an installed module's do.
add_custom_command(TARGET plugin_test POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/glsl
            $<TARGET_FILE_DIR:plugin_test>/glsl)
strata_test_module(plugin_test_extra good plugin_test_extra.cpp)
# Processors with the engine's roles (data/roles.h), in a folder of its own.
strata_test_module(plugin_test_roles roles plugin_test_roles.cpp)

set(_bad_modules "")
foreach(_case VERSION ABI LAYOUT NAME RESERVED THROWS NO_ENTRY)
    string(TOLOWER ${_case} _lower)
    strata_test_module(plugin_test_bad_${_lower} bad plugin_test_bad.cpp)
    target_compile_definitions(plugin_test_bad_${_lower} PRIVATE PLUGIN_TEST_BAD_${_case})
    list(APPEND _bad_modules plugin_test_bad_${_lower})
endforeach()
# A processor type of another module (plugin_test), and one of the built-in ones.
strata_test_module(plugin_test_clash bad plugin_test_bad.cpp)
target_compile_definitions(plugin_test_clash PRIVATE PLUGIN_TEST_BAD_CLASH
    PLUGIN_TEST_CLASH_MODULE="plugin_test_clash" PLUGIN_TEST_CLASH_TYPE="TestLevelSource")
strata_test_module(plugin_test_builtin_clash bad plugin_test_bad.cpp)
target_compile_definitions(plugin_test_builtin_clash PRIVATE PLUGIN_TEST_BAD_CLASH
    PLUGIN_TEST_CLASH_MODULE="plugin_test_builtin_clash" PLUGIN_TEST_CLASH_TYPE="MeshSource")
list(APPEND _bad_modules plugin_test_clash plugin_test_builtin_clash)

add_executable(strata_module_tests test_modules.cpp)
target_link_libraries(strata_module_tests PRIVATE strata_hybrid strata_warnings GTest::gtest_main)
target_include_directories(strata_module_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(strata_module_tests PRIVATE
    STRATA_EXECUTABLE="$<TARGET_FILE:strata>"
    PLUGIN_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    PLUGIN_TEST_GOOD_DIR="${CMAKE_CURRENT_BINARY_DIR}/good"
    PLUGIN_TEST_BAD_DIR="${CMAKE_CURRENT_BINARY_DIR}/bad"
    PLUGIN_TEST_ROLES="$<TARGET_FILE:plugin_test_roles>")
add_dependencies(strata_module_tests strata plugin_test plugin_test_extra plugin_test_roles
                 ${_bad_modules})
gtest_discover_tests(strata_module_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS modules)
