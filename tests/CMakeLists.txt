find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(unit)
add_subdirectory(gl)
add_subdirectory(regression)
add_subdirectory(viewer)
# The node editor's session, without HTTP.
add_subdirectory(editor)
# The Python module's pytest suite.
if(STRATA_BUILD_PYTHON)
    add_subdirectory(python)
endif()
# Plugin modules and their loader (issue 12), and the example module (examples/plugin) built
# against the build tree's targets (test_install.sh builds it against an installed prefix).
add_subdirectory(modules)
# strata run under mpirun (issue 16).
add_subdirectory(mpi)
add_subdirectory(${PROJECT_SOURCE_DIR}/examples/plugin ${CMAKE_CURRENT_BINARY_DIR}/example_plugin)
add_test(NAME ExamplePlugin.InfoRunAndCheck
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/modules/check_example_plugin.sh
                 $<TARGET_FILE:strata> $<TARGET_FILE:volume_slice> $<TARGET_FILE:volume_slice_check>
                 ${PROJECT_SOURCE_DIR}/examples/plugin/workspaces/head_slice.json)
set_tests_properties(ExamplePlugin.InfoRunAndCheck PROPERTIES LABELS modules TIMEOUT 120)

# `cmake --install` into a temporary prefix, a program of its own on find_package(Strata), and
# the installed strata finding its files under the (moved) prefix. Not in sanitizer builds: the
# package's consumers do not get the sanitizer's link flags.
if(NOT STRATA_SANITIZE AND NOT STRATA_FUZZ)
    add_test(NAME Install.PackageConsumerAndRelocatedCommand
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh
                     ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
    set_tests_properties(Install.PackageConsumerAndRelocatedCommand PROPERTIES LABELS install
                         TIMEOUT 300)
endif()

# Formatting as a habit (issue 31): every C++ file as the pinned clang-format lays it out.
add_test(NAME Format.EveryCxxFileIsFormatted
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
set_tests_properties(Format.EveryCxxFileIsFormatted PROPERTIES LABELS format TIMEOUT 300)
