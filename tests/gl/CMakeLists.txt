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
)
target_link_libraries(strata_render_tests PRIVATE strata_hybrid strata_algorithm strata_warnings GTest::gtest_main)
gtest_discover_tests(strata_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)
