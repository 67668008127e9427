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
