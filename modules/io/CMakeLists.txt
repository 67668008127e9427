add_library(strata_io
    vtk_volume_reader.cpp
    vtk_mesh_reader.cpp
    mesh_reader.cpp
    image_io.cpp
    deep_exr.cpp
    vtk_messages.cpp
    reader_support.cpp
    metaimage_header.cpp
    ply_reader.cpp
    legacy_vtk_check.cpp
    vtk_xml_check.cpp
    vtk_dataset_reader.cpp
    vtk_cells.cpp
    exr_check.cpp
    mapped_file.cpp
    obj_reader.cpp
    vtk_mesh_writer.cpp
    volume_writer.cpp
    text_scanner.cpp
    volume_reader.cpp
    opendx_reader.cpp
    cube_reader.cpp
    nrrd_reader.cpp
    slc_reader.cpp
    pdb_reader.cpp
)
target_include_directories(strata_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules>)
target_link_libraries(strata_io
    PUBLIC strata_data
    PRIVATE $<BUILD_INTERFACE:strata_warnings> PNG::PNG OpenEXR::OpenEXR ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS strata_io MODULES ${VTK_LIBRARIES})
# gzip-encoded NRRD data (nrrd_reader.cpp); without zlib only raw and text NRRD data are read.
find_package(ZLIB)
if(ZLIB_FOUND)
    target_link_libraries(strata_io PRIVATE ZLIB::ZLIB)
    target_compile_definitions(strata_io PRIVATE STRATA_HAVE_ZLIB)
endif()
