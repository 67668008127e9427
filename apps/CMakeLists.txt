add_library(strata_cli STATIC commands.cpp viewer.cpp)
target_link_libraries(strata_cli PUBLIC strata_hybrid PRIVATE strata_warnings glfw)
target_compile_definitions(strata_cli PRIVATE STRATA_VERSION="${PROJECT_VERSION}")

# The node editor (strata edit): an HTTP server (cpp-httplib) and its page (editor/web).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(strata_editor STATIC editor/session.cpp editor/server.cpp)
target_include_directories(strata_editor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(strata_editor PUBLIC strata_hybrid PRIVATE strata_warnings PkgConfig::HTTPLIB)

add_executable(strata main.cpp)
target_link_libraries(strata PRIVATE strata_cli strata_editor CLI11::CLI11 strata_warnings)
target_compile_definitions(strata PRIVATE STRATA_VERSION="${PROJECT_VERSION}")
