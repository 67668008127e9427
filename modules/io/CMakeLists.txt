add_library(strata_io
    vtk_volume_reader.cpp
    vtk_mesh_reader.cpp
    image_io.cpp
    vtk_messages.cpp
    reader_support.cpp
    metaimage_header.cpp
    ply_check.cpp
    obj_reader.cpp
    vtk_mesh_writer.cpp
)
target_include_directories(strata_io PUBLIC ${PROJECT_SOURCE_DIR}/modules)
target_link_libraries(strata_io
    PUBLIC strata_data
    PRIVATE strata_warnings OpenImageIO::OpenImageIO OpenEXR::OpenEXR ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS strata_io MODULES ${VTK_LIBRARIES})
