add_library(strata_data
    mesh.cpp
    volume.cpp
    image.cpp
    deep_image.cpp
    camera.cpp
    animation.cpp
    batch.cpp
    camera_fit.cpp
    color_maps.cpp
    transfer_function.cpp
    data_properties.cpp
    roles.cpp
    molecule.cpp
)
target_include_directories(strata_data PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules>)
target_link_libraries(strata_data PUBLIC strata_core strata_gl glm::glm PRIVATE $<BUILD_INTERFACE:strata_warnings>)
