add_library(strata_cli STATIC commands.cpp viewer.cpp)
target_link_libraries(strata_cli PUBLIC strata_hybrid PRIVATE strata_warnings glfw)
target_compile_definitions(strata_cli PRIVATE STRATA_VERSION="${PROJECT_VERSION}")

add_executable(strata main.cpp)
target_link_libraries(strata PRIVATE strata_cli CLI11::CLI11 strata_warnings)
target_compile_definitions(strata PRIVATE STRATA_VERSION="${PROJECT_VERSION}")
