add_executable(strata_io_dataset_tests
    test_vtk_datasets.cpp
)
# The tests write their fixtures with VTK's XML writers.
target_link_libraries(strata_io_dataset_tests PRIVATE strata_hybrid strata_io strata_warnings
                                                      GTest::gtest_main ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS strata_io_dataset_tests MODULES ${VTK_LIBRARIES})
target_include_directories(strata_io_dataset_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../io)
target_compile_definitions(strata_io_dataset_tests PRIVATE
    STRATA_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    STRATA_PROJECT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(strata_io_dataset_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# strata run --movie, through the command (and ffmpeg/ffprobe when installed).
add_executable(strata_movie_tests test_movie.cpp)
target_link_libraries(strata_movie_tests PRIVATE strata_core strata_io strata_warnings
                                                 GTest::gtest_main)
target_include_directories(strata_movie_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../io)
target_compile_definitions(strata_movie_tests PRIVATE
    STRATA_EXECUTABLE="$<TARGET_FILE:strata>"
    STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STRATA_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
add_dependencies(strata_movie_tests strata)
gtest_discover_tests(strata_movie_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
