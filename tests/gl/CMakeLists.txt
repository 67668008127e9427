add_executable(strata_gl_tests
    test_context.cpp
    test_shader.cpp
)
target_link_libraries(strata_gl_tests PRIVATE strata_gl strata_warnings GTest::gtest_main)
target_compile_definitions(strata_gl_tests PRIVATE
    STRATA_TEST_GLSL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/glsl"
    STRATA_GLSL_DIR="${STRATA_GLSL_DIR}")
gtest_discover_tests(strata_gl_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)

# Rendering through the real processors; needs the hybrid module.
add_executable(strata_render_tests
    test_opaque_render.cpp
    test_abuffer.cpp
    test_early_discard.cpp
    test_layout_plugin.cpp
    test_antialias.cpp
)
target_link_libraries(strata_render_tests PRIVATE strata_hybrid strata_algorithm strata_warnings GTest::gtest_main)
target_compile_definitions(strata_render_tests PRIVATE STRATA_TEST_GLSL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/glsl"
                                                   STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(strata_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)

# 3D LIC on the GPU against the double-precision reference, and its caching.
add_executable(strata_lic_tests test_lic.cpp)
target_link_libraries(strata_lic_tests PRIVATE strata_hybrid strata_algorithm strata_warnings GTest::gtest_main)
gtest_discover_tests(strata_lic_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)

# Volume ray casting merged with the fragments, against closed-form answers (issue 4).
add_executable(strata_volume_tests test_volume.cpp test_volume_shading.cpp)
target_link_libraries(strata_volume_tests PRIVATE strata_hybrid strata_algorithm strata_warnings GTest::gtest_main)
target_compile_definitions(strata_volume_tests PRIVATE STRATA_TEST_GLSL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/glsl")
gtest_discover_tests(strata_volume_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)

# ChargeVolume's compute shader against the double-precision potential reference (issue 6).
add_executable(strata_charge_volume_tests test_charge_volume.cpp)
target_link_libraries(strata_charge_volume_tests PRIVATE strata_hybrid strata_algorithm strata_warnings GTest::gtest_main)
target_compile_definitions(strata_charge_volume_tests PRIVATE STRATA_TEST_PROJECT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(strata_charge_volume_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)

# `strata run` on real scenes under hostile conditions: a full disk, a long orbit's memory.
add_executable(strata_cli_render_tests test_cli_render.cpp)
target_link_libraries(strata_cli_render_tests PRIVATE strata_core strata_io strata_warnings
                                                      GTest::gtest_main)
target_include_directories(strata_cli_render_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(strata_cli_render_tests PRIVATE
    STRATA_EXECUTABLE="$<TARGET_FILE:strata>"
    STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(strata_cli_render_tests strata)
gtest_discover_tests(strata_cli_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)

# Issue 14: colour maps, the camera fit, the colour legend (FreeType text against a reference
# image) and VolumeWriter round trips.
add_executable(strata_annotation_tests test_annotation.cpp)
target_link_libraries(strata_annotation_tests PRIVATE strata_hybrid strata_algorithm strata_warnings GTest::gtest_main)
target_compile_definitions(strata_annotation_tests PRIVATE
    STRATA_TEST_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference")
gtest_discover_tests(strata_annotation_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)

# Deep OpenEXR output (issue 15, item 3): the compositor's deep samples against its flat image,
# OpenEXR's deep API and oiiotool --flatten / --deepmerge.
add_executable(strata_deep_tests test_deep.cpp)
target_link_libraries(strata_deep_tests PRIVATE strata_hybrid strata_algorithm strata_warnings
                      OpenEXR::OpenEXR GTest::gtest_main)
target_include_directories(strata_deep_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(strata_deep_tests PRIVATE
    STRATA_EXECUTABLE="$<TARGET_FILE:strata>"
    STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(strata_deep_tests strata)
gtest_discover_tests(strata_deep_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)
