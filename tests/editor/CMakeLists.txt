# The node editor's session (apps/editor) without its HTTP server: edits, undo, saves and the
# render thread, with several threads at once (also run under the sanitizers).
add_executable(strata_editor_tests test_session.cpp)
target_link_libraries(strata_editor_tests PRIVATE strata_editor strata_warnings GTest::gtest_main)
# A plugin's view (tests/modules/plugin_test_roles.cpp) in the editor's session.
target_compile_definitions(strata_editor_tests PRIVATE
    PLUGIN_TEST_ROLES="$<TARGET_FILE:plugin_test_roles>")
add_dependencies(strata_editor_tests plugin_test_roles)
gtest_discover_tests(strata_editor_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl TIMEOUT 300)
