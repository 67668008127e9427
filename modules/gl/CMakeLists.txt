add_library(strata_gl
    context.cpp
    capabilities.cpp
    shader_source.cpp
    shader.cpp
    objects.cpp
    timer_query.cpp
)
# The project root too, for "glsl/util/bindings.h": binding points shared with the shaders.
target_include_directories(strata_gl PUBLIC ${PROJECT_SOURCE_DIR}/modules ${PROJECT_SOURCE_DIR})
target_link_libraries(strata_gl
    PUBLIC strata_core PkgConfig::EPOXY glm::glm
    PRIVATE strata_warnings PkgConfig::EGL glfw)
target_compile_definitions(strata_gl PRIVATE STRATA_GLSL_DIR="${STRATA_GLSL_DIR}")
