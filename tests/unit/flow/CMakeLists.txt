add_executable(strata_flow_tests
    test_noise.cpp
    test_lic_reference.cpp
    test_lic_world.cpp
    test_streamlines.cpp
    test_iso_surface.cpp
)
# The iso-surface tests compare with a direct vtkFlyingEdges3D call, hence VTK.
target_link_libraries(strata_flow_tests PRIVATE strata_hybrid strata_algorithm strata_warnings
                                                GTest::gtest_main ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS strata_flow_tests MODULES ${VTK_LIBRARIES})
gtest_discover_tests(strata_flow_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
