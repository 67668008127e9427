add_library(strata_gl
    context.cpp
    capabilities.cpp
    shader_source.cpp
    shader.cpp
    objects.cpp
    timer_query.cpp
    state.cpp
)
# The project root too, for "glsl/util/bindings.h": binding points shared with the shaders.
target_include_directories(strata_gl PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(strata_gl
    PUBLIC strata_core PkgConfig::EPOXY glm::glm
    PRIVATE $<BUILD_INTERFACE:strata_warnings> PkgConfig::EGL glfw)
