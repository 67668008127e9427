find_package(benchmark REQUIRED)

# plot.h draws PNG plots with OpenImageIO and writes them through strata_io.
add_library(strata_bench_plot INTERFACE)
target_link_libraries(strata_bench_plot INTERFACE strata_io OpenImageIO::OpenImageIO)

add_executable(strata_bench_engine bench_engine.cpp)
target_link_libraries(strata_bench_engine PRIVATE strata_core strata_warnings benchmark::benchmark)

add_executable(strata_bench_context bench_context.cpp)
target_link_libraries(strata_bench_context PRIVATE strata_hybrid strata_warnings benchmark::benchmark)

add_executable(strata_bench_abuffer bench_abuffer.cpp)
target_link_libraries(strata_bench_abuffer PRIVATE strata_bench_plot strata_hybrid strata_algorithm strata_warnings)

add_executable(strata_bench_flow bench_flow.cpp)
target_link_libraries(strata_bench_flow PRIVATE strata_hybrid strata_algorithm strata_warnings ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS strata_bench_flow MODULES ${VTK_LIBRARIES})
target_compile_definitions(strata_bench_flow PRIVATE STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(strata_bench_molecule bench_molecule.cpp)
target_link_libraries(strata_bench_molecule PRIVATE strata_hybrid strata_algorithm strata_warnings)
target_compile_definitions(strata_bench_molecule PRIVATE STRATA_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

add_executable(strata_bench_results bench_results.cpp)
target_link_libraries(strata_bench_results PRIVATE strata_bench_plot strata_hybrid strata_algorithm strata_warnings)

add_executable(strata_bench_volume bench_volume.cpp)
target_link_libraries(strata_bench_volume PRIVATE strata_bench_plot strata_hybrid strata_algorithm strata_warnings)
target_compile_definitions(strata_bench_volume PRIVATE STRATA_PROJECT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

add_executable(strata_bench_accuracy bench_accuracy.cpp)
target_link_libraries(strata_bench_accuracy PRIVATE strata_bench_plot strata_hybrid strata_algorithm strata_warnings)
target_compile_definitions(strata_bench_accuracy PRIVATE STRATA_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# The peer benchmark against VTK's own renderer (issue 11), with VTK's OpenGL rendering modules
# (found in the top-level CMakeLists.txt, STRATA_VTK_RENDERING_LIBRARIES). VTK 9.1 on Debian
# renders through GLX, so it runs under Xvfb: see docs/benchmarks.md.
if(STRATA_VTK_RENDERING_LIBRARIES)
    add_executable(strata_bench_peer bench_peer.cpp)
    target_link_libraries(strata_bench_peer PRIVATE strata_bench_plot strata_hybrid strata_algorithm
                          strata_warnings PkgConfig::EPOXY ${STRATA_VTK_RENDERING_LIBRARIES})
    vtk_module_autoinit(TARGETS strata_bench_peer MODULES ${STRATA_VTK_RENDERING_LIBRARIES})
    target_compile_definitions(strata_bench_peer PRIVATE
        STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        STRATA_BENCH_RESULTS_DIR="${PROJECT_BINARY_DIR}/bench-results/peer")
    if(STRATA_BUILD_TESTS)
        # Images agree (about 10 s on llvmpipe): both renderers, the analytic scene at 160^2, one
        # warm-up and two orbit frames under Xvfb; --check fails when images that should agree
        # do not. No time is checked. Skipped (77) without xvfb-run.
        add_test(NAME strata_bench_peer_images_agree
                 COMMAND sh -c "command -v xvfb-run > /dev/null || exit 77; exec xvfb-run -a -s '-screen 0 1024x1024x24' \"$0\" --quick --scenes analytic --check --out \"$1\""
                         $<TARGET_FILE:strata_bench_peer> ${CMAKE_CURRENT_BINARY_DIR}/peer-smoke)
        set_tests_properties(strata_bench_peer_images_agree PROPERTIES
            SKIP_RETURN_CODE 77 TIMEOUT 180 RUN_SERIAL TRUE LABELS "bench;xvfb")
    endif()
else()
    message(STATUS "strata_bench_peer not built: VTK's RenderingOpenGL2, RenderingVolumeOpenGL2 "
                   "and InteractionStyle modules were not found")
endif()

# The deep output's cost against the flat resolve (issue 15, item 3; docs/abuffer.md).
add_executable(strata_bench_deep bench_deep.cpp)
target_link_libraries(strata_bench_deep PRIVATE strata_hybrid strata_warnings)
target_compile_definitions(strata_bench_deep PRIVATE STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
