add_executable(strata_io_volume_tests
    test_opendx_reader.cpp
    test_cube_reader.cpp
    test_nrrd_reader.cpp
    test_slc_reader.cpp
    test_volume_source.cpp
)
target_link_libraries(strata_io_volume_tests PRIVATE strata_hybrid strata_io strata_warnings
                                                     GTest::gtest_main)
target_include_directories(strata_io_volume_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../io)
# The gzip NRRD tests compress their fixtures with zlib; without it they check the error instead.
find_package(ZLIB)
if(ZLIB_FOUND)
    target_link_libraries(strata_io_volume_tests PRIVATE ZLIB::ZLIB)
    target_compile_definitions(strata_io_volume_tests PRIVATE STRATA_HAVE_ZLIB)
endif()
get_filename_component(_strata_shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
target_compile_definitions(strata_io_volume_tests PRIVATE
    STRATA_SHARED_DATA_DIR="${_strata_shared_data}"
    STRATA_PROJECT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(strata_io_volume_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
