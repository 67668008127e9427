add_library(strata_hybrid
    hybrid_module.cpp
    module.cpp
    module_loader.cpp
    ${PROJECT_SOURCE_DIR}/processors/sources/volume_source.cpp
    ${PROJECT_SOURCE_DIR}/processors/sources/mesh_source.cpp
    ${PROJECT_SOURCE_DIR}/processors/mesh/mesh_appearance.cpp
    ${PROJECT_SOURCE_DIR}/processors/geometry/bounding_box_mesh.cpp
    ${PROJECT_SOURCE_DIR}/processors/geometry/iso_surface.cpp
    ${PROJECT_SOURCE_DIR}/processors/flow/noise_volume.cpp
    ${PROJECT_SOURCE_DIR}/processors/flow/lic_volume.cpp
    ${PROJECT_SOURCE_DIR}/processors/flow/stream_tubes.cpp
    ${PROJECT_SOURCE_DIR}/processors/rendering/fragment_collector.cpp
    ${PROJECT_SOURCE_DIR}/processors/rendering/hybrid_compositor.cpp
    ${PROJECT_SOURCE_DIR}/processors/volume/volume_appearance.cpp
    ${PROJECT_SOURCE_DIR}/processors/output/image_writer.cpp
    ${PROJECT_SOURCE_DIR}/processors/output/deep_image_writer.cpp
    ${PROJECT_SOURCE_DIR}/processors/output/output_name.cpp
    ${PROJECT_SOURCE_DIR}/processors/output/mesh_writer.cpp
    ${PROJECT_SOURCE_DIR}/processors/molecule/molecule_source.cpp
    ${PROJECT_SOURCE_DIR}/processors/molecule/licorice_mesh.cpp
    ${PROJECT_SOURCE_DIR}/processors/molecule/ribbon_mesh.cpp
    ${PROJECT_SOURCE_DIR}/processors/molecule/charge_volume.cpp
    ${PROJECT_SOURCE_DIR}/processors/annotation/color_legend.cpp
    ${PROJECT_SOURCE_DIR}/processors/output/volume_writer.cpp
)
# Processors and ports are included as "processors/..." and "ports/..."; shader constants shared
# with GLSL as "glsl/...".
target_include_directories(strata_hybrid PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules>)
target_link_libraries(strata_hybrid
    PUBLIC strata_core strata_data strata_gl strata_io strata_algorithm strata_render
    PRIVATE $<BUILD_INTERFACE:strata_warnings> ${VTK_LIBRARIES} ${CMAKE_DL_LIBS})
vtk_module_autoinit(TARGETS strata_hybrid MODULES ${VTK_LIBRARIES})
