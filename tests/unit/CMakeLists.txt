add_executable(strata_unit_tests
    test_network.cpp
    test_properties.cpp
    test_workspace.cpp
    test_all_processors.cpp
    test_cli.cpp
    test_output_file.cpp
    test_search_path.cpp
    test_camera_frame.cpp
    test_animation.cpp
    test_bricks.cpp
    test_batch.cpp
    test_shared_vector.cpp
)
target_link_libraries(strata_unit_tests PRIVATE strata_hybrid strata_warnings GTest::gtest_main)
target_include_directories(strata_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(strata_unit_tests PRIVATE
    STRATA_EXECUTABLE="$<TARGET_FILE:strata>"
    STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(strata_unit_tests strata)
gtest_discover_tests(strata_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
add_subdirectory(io)
add_subdirectory(molecule)
add_subdirectory(io_volume)
add_subdirectory(flow)
add_subdirectory(io_dataset)
