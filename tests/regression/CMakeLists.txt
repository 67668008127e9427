add_executable(strata_regression_tests test_regression.cpp)
target_link_libraries(strata_regression_tests PRIVATE strata_hybrid strata_warnings GTest::gtest_main)
target_compile_definitions(strata_regression_tests PRIVATE
    STRATA_REGRESSION_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(strata_regression_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS regression)
