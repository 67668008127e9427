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
# The fuzz targets (fuzz/). In a normal build each one links a replay driver and runs as a ctest
# test (label fuzz) over its seeds, its regression inputs and mutations of them.
option(STRATA_BUILD_FUZZ "Build the fuzz targets with their replay driver (ctest label fuzz)" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer on the project's own targets
# (scripts/sanitize.sh builds build-asan/ with it). Third-party libraries stay uninstrumented.
option(STRATA_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# libFuzzer builds (scripts/fuzz.sh builds build-fuzz/ with it): clang only; the project's
# libraries get coverage instrumentation and ASan/UBSan, the fuzz targets link libFuzzer's main.
option(STRATA_FUZZ "Build the fuzz targets for libFuzzer (clang)" OFF)

# Strata's libraries are shared, so that the strata command, programs of their own, the Python
# module and plugin modules loaded at run time all use one copy of the engine (one processor
# factory, one shader search path).
set(BUILD_SHARED_LIBS ON)
include(GNUInstallDirs)
# Installed programs and libraries find the libraries relative to themselves, so a moved prefix
# still works.
file(RELATIVE_PATH _strata_bin_to_lib "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/${_strata_bin_to_lib}")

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

if(STRATA_FUZZ AND NOT (CMAKE_CXX_COMPILER_ID STREQUAL "Clang"
                        AND CMAKE_C_COMPILER_ID STREQUAL "Clang"))
    message(FATAL_ERROR "STRATA_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()
# Directory-wide, so every target of this project gets them (imported targets do not), compile
# and link.
if(STRATA_SANITIZE OR STRATA_FUZZ)
    set(STRATA_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
                               -fno-sanitize-recover=undefined)
    add_compile_options(${STRATA_SANITIZER_FLAGS})
    add_link_options(${STRATA_SANITIZER_FLAGS})
endif()
if(STRATA_FUZZ)
    # Coverage instrumentation without libFuzzer's main(); fuzz/ links its targets with
    # -fsanitize=fuzzer.
    add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
find_package(glfw3 3.3 REQUIRED)
# PNG and OpenEXR files are written and read with libpng and OpenEXR themselves (io/image_io);
# OpenImageIO only checks them in the tests and draws the benchmarks' plots.
find_package(PNG REQUIRED)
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
# Text in legends and annotations (modules/algorithm/text), linked privately.
find_package(Freetype REQUIRED)
set(STRATA_VTK_COMPONENTS
    CommonCore CommonDataModel CommonExecutionModel
    IOLegacy IOXML IOImage IOGeometry IOPLY
    FiltersCore FiltersGeneral FiltersGeometry)
find_package(VTK REQUIRED COMPONENTS ${STRATA_VTK_COMPONENTS})
# VTK's own OpenGL renderer, for the peer benchmark only (bench/bench_peer.cpp). Found here, where
# VTK's targets are imported (their X11, GLEW and OpenGL dependencies must be found in the same
# scope), but kept out of VTK_LIBRARIES, which the project's libraries link.
set(_strata_vtk_libraries ${VTK_LIBRARIES})
set(STRATA_VTK_RENDERING_LIBRARIES "")
if(STRATA_BUILD_BENCH)
    find_package(VTK QUIET COMPONENTS
        RenderingCore RenderingOpenGL2 RenderingVolume RenderingVolumeOpenGL2 InteractionStyle)
    if(VTK_FOUND)
        set(STRATA_VTK_RENDERING_LIBRARIES ${VTK_LIBRARIES})
    endif()
endif()
set(VTK_LIBRARIES ${_strata_vtk_libraries})

# Where the running program finds its shaders and the project's data folder. Both can be
# overridden at run time (STRATA_GLSL_DIR, STRATA_DATA).
set(STRATA_GLSL_DIR "${CMAKE_CURRENT_SOURCE_DIR}/glsl")
set(STRATA_PROJECT_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# Installed layout: <prefix>/share/strata holds the shaders, data and workspaces (cmake/install.cmake).
set(STRATA_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/strata)
set(STRATA_INSTALL_FULL_DATADIR ${CMAKE_INSTALL_FULL_DATADIR}/strata)

add_subdirectory(modules/core)
add_subdirectory(modules/data)
add_subdirectory(modules/gl)
add_subdirectory(modules/io)
add_subdirectory(modules/algorithm)
add_subdirectory(modules/render)
add_subdirectory(modules/hybrid)
add_subdirectory(modules/editor)
# The Python module. Off in sanitizer and fuzz builds: an instrumented extension cannot be
# loaded into Debian's uninstrumented interpreter without preloading the sanitizer runtime.
if(STRATA_SANITIZE OR STRATA_FUZZ)
    set(_strata_python_default OFF)
else()
    set(_strata_python_default ON)
endif()
option(STRATA_BUILD_PYTHON "Build the Python module (pybind11)" ${_strata_python_default})
if(STRATA_BUILD_PYTHON)
    add_subdirectory(modules/python)
endif()
add_subdirectory(apps)
include(cmake/install.cmake)

if(STRATA_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(STRATA_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(STRATA_BUILD_FUZZ OR STRATA_FUZZ)
    add_subdirectory(fuzz)
endif()
