add_library(strata_cli STATIC commands.cpp viewer.cpp mpi_job.cpp movie.cpp
                              distribute.cpp)
target_link_libraries(strata_cli PUBLIC strata_hybrid PRIVATE strata_warnings glfw)
# MPI is optional: without it strata runs as one process and refuses to run under mpirun.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
    target_link_libraries(strata_cli PRIVATE MPI::MPI_C)
    # The C API only: the deprecated C++ bindings would need libmpi_cxx.
    target_compile_definitions(strata_cli PRIVATE STRATA_WITH_MPI=1 OMPI_SKIP_MPICXX=1
                                                  MPICH_SKIP_MPICXX=1)
endif()
target_compile_definitions(strata_cli PRIVATE STRATA_VERSION="${PROJECT_VERSION}")

# The node editor (strata edit): an HTTP server (cpp-httplib) and its page (editor/web).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The session it serves is modules/editor (strata_session).
add_library(strata_editor STATIC editor/server.cpp)
target_include_directories(strata_editor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(strata_editor PUBLIC strata_session strata_hybrid
                      PRIVATE strata_warnings PkgConfig::HTTPLIB)

add_executable(strata main.cpp)
target_link_libraries(strata PRIVATE strata_cli strata_editor CLI11::CLI11 strata_warnings)
target_compile_definitions(strata PRIVATE STRATA_VERSION="${PROJECT_VERSION}")
