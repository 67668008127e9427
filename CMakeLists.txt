cmake_minimum_required(VERSION 3.25)
project(Strata VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STRATA_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(STRATA_BUILD_TESTS "Build the test suite" ON)
option(STRATA_BUILD_BENCH "Build the benchmarks" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
    set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Warnings for the project's own targets only (third-party headers come in as SYSTEM).
add_library(strata_warnings INTERFACE)
target_compile_options(strata_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                 -Wno-missing-field-initializers)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string at -O3 (GCC bug
# 105329); they are not in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(strata_warnings INTERFACE -Wno-restrict)
endif()
if(STRATA_WERROR)
    target_compile_options(strata_warnings INTERFACE -Werror)
endif()

find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian 12's OpenImageIO config lists /usr/include/opencv4 as an include directory even when
# OpenCV's headers are not installed (Strata does not use OpenCV); drop directories that do not
# exist so CMake accepts the imported target.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_existing "")
foreach(_dir IN LISTS _oiio_includes)
    if(EXISTS "${_dir}")
        list(APPEND _oiio_existing "${_dir}")
    endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_existing}")
find_package(OpenEXR REQUIRED)
find_package(VTK REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonExecutionModel
    IOLegacy IOXML IOImage IOGeometry IOPLY
    FiltersCore FiltersGeneral FiltersGeometry)

# Where the running program finds its shaders and the project's data folder. Both can be
# overridden at run time (STRATA_GLSL_DIR, STRATA_DATA).
set(STRATA_GLSL_DIR "${CMAKE_CURRENT_SOURCE_DIR}/glsl")
set(STRATA_PROJECT_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

add_subdirectory(modules/core)
add_subdirectory(modules/data)
add_subdirectory(modules/gl)
add_subdirectory(modules/io)
add_subdirectory(modules/algorithm)
add_subdirectory(modules/hybrid)
add_subdirectory(apps)

if(STRATA_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(STRATA_BUILD_BENCH)
    add_subdirectory(bench)
endif()
