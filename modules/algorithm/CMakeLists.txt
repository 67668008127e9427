add_library(strata_algorithm
    reference_compositor.cpp
    noise.cpp
    lic.cpp
    streamlines.cpp
    primitives.cpp
    ribbon.cpp
    electrostatics.cpp
    text.cpp
    bricks.cpp
)
target_include_directories(strata_algorithm PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules>)
target_link_libraries(strata_algorithm PUBLIC strata_data glm::glm PRIVATE $<BUILD_INTERFACE:strata_warnings> Freetype::Freetype)
