# The Python module `strata` (docs/python.md): the extension strata._strata (pybind11) and the
# package around it (strata/__init__.py, type stubs). In the build tree it is assembled in
# <build>/python/strata, importable with PYTHONPATH=<build>/python; `cmake --install` puts it in
# <prefix>/${STRATA_PYTHON_INSTALL_DIR}/strata.
#
# Debian's own python3 (/usr/bin/python3) is the one its pybind11, numpy and pytest packages are
# built for; an interpreter found earlier on the PATH (pyenv, a virtual environment) may lack
# them, so /usr/bin/python3 is preferred unless Python3_EXECUTABLE names another.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(STRATA_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the Python package, relative to the prefix")
set(STRATA_PYTHON_BUILD_DIR "${PROJECT_BINARY_DIR}/python" PARENT_SCOPE)
set(_package_dir "${PROJECT_BINARY_DIR}/python/strata")

# NO_EXTRAS: no link-time optimisation (the bindings are not where time goes; LTO made the link
# the slowest step of the build).
pybind11_add_module(strata_python MODULE NO_EXTRAS strata_python.cpp)
set_target_properties(strata_python PROPERTIES
    OUTPUT_NAME _strata
    LIBRARY_OUTPUT_DIRECTORY "${_package_dir}")
target_link_libraries(strata_python PRIVATE strata_hybrid $<BUILD_INTERFACE:strata_warnings>)
target_compile_definitions(strata_python PRIVATE STRATA_VERSION="${PROJECT_VERSION}")

# The package's Python files, copied next to the extension whenever they change.
set(_python_files __init__.py __init__.pyi py.typed _live.py)
set(_copied "")
foreach(_file IN LISTS _python_files)
    add_custom_command(OUTPUT "${_package_dir}/${_file}"
        COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/strata/${_file}"
                "${_package_dir}/${_file}"
        DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/strata/${_file}")
    list(APPEND _copied "${_package_dir}/${_file}")
endforeach()
add_custom_target(strata_python_files ALL DEPENDS ${_copied})
add_dependencies(strata_python strata_python_files)

# Installed: <prefix>/lib/python3.X/dist-packages/strata/_strata...so finds the libraries in
# <prefix>/lib relative to itself.
file(RELATIVE_PATH _python_to_lib "${CMAKE_INSTALL_PREFIX}/${STRATA_PYTHON_INSTALL_DIR}/strata"
     "${CMAKE_INSTALL_FULL_LIBDIR}")
set_target_properties(strata_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_python_to_lib}")
install(TARGETS strata_python LIBRARY DESTINATION "${STRATA_PYTHON_INSTALL_DIR}/strata")
list(TRANSFORM _python_files PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/strata/")
install(FILES ${_python_files} DESTINATION "${STRATA_PYTHON_INSTALL_DIR}/strata")
