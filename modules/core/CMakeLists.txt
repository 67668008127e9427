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
    install_paths.cpp
    processor_factory.cpp
    workspace.cpp
)
target_include_directories(strata_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules>)
target_link_libraries(strata_core
    PUBLIC nlohmann_json::nlohmann_json glm::glm
    PRIVATE $<BUILD_INTERFACE:strata_warnings>)
# Where the build tree's programs find the shaders and data (the source tree) and where an
# installed one finds them (core/install_paths.h).
file(RELATIVE_PATH _strata_bin_to_data "${CMAKE_INSTALL_FULL_BINDIR}" "${STRATA_INSTALL_FULL_DATADIR}")
file(RELATIVE_PATH _strata_lib_to_data "${CMAKE_INSTALL_FULL_LIBDIR}" "${STRATA_INSTALL_FULL_DATADIR}")
target_compile_definitions(strata_core PRIVATE
    STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STRATA_BINARY_DIR="${PROJECT_BINARY_DIR}"
    STRATA_INSTALL_DATADIR="${STRATA_INSTALL_FULL_DATADIR}"
    STRATA_BINDIR_TO_DATADIR="${_strata_bin_to_data}"
    STRATA_LIBDIR_TO_DATADIR="${_strata_lib_to_data}")

# core/version.h: the version and C++ library ABI a plugin module records (hybrid/module.h).
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)
target_include_directories(strata_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
