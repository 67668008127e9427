add_executable(strata_molecule_tests
    test_pdb_reader.cpp
    test_bonds.cpp
    test_electrostatics.cpp
    test_molecule_meshes.cpp
    test_real_protein.cpp
)
target_link_libraries(strata_molecule_tests PRIVATE strata_hybrid strata_algorithm strata_warnings
                                                    GTest::gtest_main)
# The protein files are in the project's data/ (so the tests always run); ../shared/data is the
# fallback (STRATA_SHARED_DATA overrides it at run time).
get_filename_component(_strata_shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
target_compile_definitions(strata_molecule_tests PRIVATE
    STRATA_SHARED_DATA_DIR="${_strata_shared_data}"
    STRATA_TEST_PROJECT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(strata_molecule_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
