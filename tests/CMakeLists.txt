find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(unit)
add_subdirectory(gl)
add_subdirectory(regression)
add_subdirectory(viewer)
