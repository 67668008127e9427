add_executable(strata_viewer_tests test_viewer.cpp)
target_link_libraries(strata_viewer_tests PRIVATE strata_io strata_warnings GTest::gtest_main)
target_compile_definitions(strata_viewer_tests PRIVATE
    STRATA_EXECUTABLE="$<TARGET_FILE:strata>"
    STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(strata_viewer_tests strata)
gtest_discover_tests(strata_viewer_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viewer RUN_SERIAL TRUE)
