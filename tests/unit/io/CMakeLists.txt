add_executable(strata_io_tests
    test_vtk_volume_reader.cpp
    test_vtk_volume_pieces.cpp
    test_vtk_mesh_reader.cpp
    test_vtk_mesh_writer.cpp
    test_image_io.cpp
    test_hostile_inputs.cpp
    test_exr_check.cpp
    test_corpus.cpp
)
# The tests write their fixtures with VTK's writers and inspect PNG bytes with OpenImageIO.
target_link_libraries(strata_io_tests PRIVATE strata_io strata_warnings GTest::gtest_main
                                              OpenImageIO::OpenImageIO ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS strata_io_tests MODULES ${VTK_LIBRARIES})
# The hostile-input tests compress gzip NRRD fixtures with zlib; without it they skip those.
find_package(ZLIB)
if(ZLIB_FOUND)
    target_link_libraries(strata_io_tests PRIVATE ZLIB::ZLIB)
    target_compile_definitions(strata_io_tests PRIVATE STRATA_HAVE_ZLIB)
endif()
# Real data sets live next to the checkout (../shared/data); tests that need them skip when it
# is absent. STRATA_SHARED_DATA overrides the location at run time.
get_filename_component(_strata_shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
target_compile_definitions(strata_io_tests PRIVATE STRATA_SHARED_DATA_DIR="${_strata_shared_data}"
                                                  STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(strata_io_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
