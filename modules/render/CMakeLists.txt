# The rendering layer: the A-buffer layouts (one C++ file each in layouts/, one GLSL file each
# in glsl/abuffer/layouts/), the volume ray caster, the mesh GPU cache, and the one place a
# camera becomes uniforms (camera_frame). The processors in processors/rendering/ only
# turn their properties into its settings.
add_library(strata_render
    abuffer.cpp
    mesh_cache.cpp
    camera_frame.cpp
    volume_raycaster.cpp
    layouts/list_layout.cpp
    layouts/linked_list.cpp
    layouts/paged_list.cpp
    layouts/layered.cpp
    layouts/counted.cpp
)
target_include_directories(strata_render PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(strata_render PUBLIC strata_core strata_data strata_gl PRIVATE $<BUILD_INTERFACE:strata_warnings>)
