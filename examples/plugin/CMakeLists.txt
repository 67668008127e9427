# volume_slice: an example plugin module for Strata (docs/plugins.md), built against an
# installed Strata:
#   cmake -S examples/plugin -B build-volume-slice -DCMAKE_PREFIX_PATH=/opt/strata
#   cmake --build build-volume-slice
#   strata run --module build-volume-slice/modules/volume_slice.so workspaces/head_slice.json
# Strata's own build also builds it (tests/CMakeLists.txt), against the build tree's targets.
cmake_minimum_required(VERSION 3.25)
project(VolumeSlice LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT TARGET Strata::hybrid)
    # The module must be built against the Strata that loads it: same version, same compiler.
    find_package(Strata 0.1 REQUIRED)
endif()
include(GNUInstallDirs)

# The module: a shared library loaded at run time (MODULE: nothing links it), named after the
# module. Its shaders lie next to it in glsl/volume_slice/, in the build folder and installed.
add_library(volume_slice MODULE volume_slice_module.cpp volume_slice.cpp)
target_include_directories(volume_slice PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(volume_slice PRIVATE Strata::hybrid)
set_target_properties(volume_slice PROPERTIES
    PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/modules)
add_custom_command(TARGET volume_slice POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/glsl
            $<TARGET_FILE_DIR:volume_slice>/glsl)

# Installed as <prefix>/lib/strata/modules/{volume_slice.so,glsl/volume_slice/}: put that folder
# on STRATA_MODULE_PATH.
set(VOLUME_SLICE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/strata/modules)
install(TARGETS volume_slice LIBRARY DESTINATION ${VOLUME_SLICE_INSTALL_DIR})
install(DIRECTORY glsl DESTINATION ${VOLUME_SLICE_INSTALL_DIR})
install(DIRECTORY workspaces DESTINATION ${CMAKE_INSTALL_DATADIR}/volume_slice)

# The module's check (check/volume_slice_check.cpp): loads the built module through Strata's
# loader and compares its slices with closed-form answers and its GPU output with its CPU
# reference.
add_executable(volume_slice_check check/volume_slice_check.cpp)
target_link_libraries(volume_slice_check PRIVATE Strata::hybrid)
add_dependencies(volume_slice_check volume_slice)

# Inside Strata's build, Strata's warnings (errors in CI) apply to the example too.
if(TARGET strata_warnings)
    target_link_libraries(volume_slice PRIVATE strata_warnings)
    target_link_libraries(volume_slice_check PRIVATE strata_warnings)
endif()
