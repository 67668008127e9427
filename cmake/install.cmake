# `cmake --install`: the strata command, the libraries, their headers, the shaders, the data and
# the example workspaces, and a CMake package (find_package(Strata)) with imported targets
# Strata::core, Strata::gl, ... An installed strata finds its shaders and data relative to
# itself (modules/core/install_paths.h).
include(CMakePackageConfigHelpers)

set(_strata_libraries strata_core strata_gl strata_data strata_io strata_algorithm strata_render
                      strata_hybrid)
foreach(_lib IN LISTS _strata_libraries)
    string(REPLACE "strata_" "" _name ${_lib})
    # The libraries lie side by side in <prefix>/lib.
    set_target_properties(${_lib} PROPERTIES EXPORT_NAME ${_name} INSTALL_RPATH "$ORIGIN")
    target_include_directories(${_lib} INTERFACE
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/strata>)
    add_library(Strata::${_name} ALIAS ${_lib})
endforeach()

install(TARGETS ${_strata_libraries} EXPORT StrataTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS strata RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Headers keep the paths the code includes them by: "core/processor.h", "processors/...",
# "ports/...", and "glsl/util/bindings.h" (constants shared with the shaders).
set(_strata_include ${CMAKE_INSTALL_INCLUDEDIR}/strata)
install(DIRECTORY modules/ DESTINATION ${_strata_include} FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/generated/core/version.h DESTINATION ${_strata_include}/core)
install(DIRECTORY processors ports DESTINATION ${_strata_include} FILES_MATCHING PATTERN "*.h")
install(DIRECTORY glsl DESTINATION ${_strata_include} FILES_MATCHING PATTERN "*.h")

install(DIRECTORY glsl DESTINATION ${STRATA_INSTALL_DATADIR})
install(DIRECTORY data workspaces DESTINATION ${STRATA_INSTALL_DATADIR})
install(DIRECTORY apps/editor/web/ DESTINATION ${STRATA_INSTALL_DATADIR}/editor)

set(_strata_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/Strata)
install(EXPORT StrataTargets NAMESPACE Strata:: DESTINATION ${_strata_cmake_dir})
string(REPLACE ";" " " STRATA_VTK_COMPONENTS "${STRATA_VTK_COMPONENTS}")
configure_package_config_file(cmake/StrataConfig.cmake.in
    ${PROJECT_BINARY_DIR}/StrataConfig.cmake
    INSTALL_DESTINATION ${_strata_cmake_dir}
    PATH_VARS STRATA_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/StrataConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/StrataConfig.cmake ${PROJECT_BINARY_DIR}/StrataConfigVersion.cmake
    DESTINATION ${_strata_cmake_dir})
