add_library(strata_core
    logging.cpp
    strings.cpp
    limits.cpp
    output_file.cpp
    json_format.cpp
    property.cpp
    port.cpp
    processor.cpp
    network.cpp
    execution_plan.cpp
    search_path.cpp
    processor_factory.cpp
    workspace.cpp
)
target_include_directories(strata_core PUBLIC ${PROJECT_SOURCE_DIR}/modules)
target_link_libraries(strata_core
    PUBLIC nlohmann_json::nlohmann_json glm::glm
    PRIVATE strata_warnings)
target_compile_definitions(strata_core PRIVATE STRATA_PROJECT_DATA_DIR="${STRATA_PROJECT_DATA_DIR}")
