# One fuzz target per parser (docs/reliability.md), each a fuzz_<name>.cpp defining
# LLVMFuzzerTestOneInput. With STRATA_FUZZ (clang) the targets link libFuzzer's main and
# scripts/fuzz.sh runs them; otherwise they link replay_main.cpp, and each is a ctest test
# (label fuzz) over its seeds (fuzz/seeds/<name>/), mutations of them and its regression inputs
# (fuzz/regressions/<name>/: crash inputs found by fuzzing, kept once fixed).

add_library(strata_fuzz_support STATIC fuzz_support.cpp)
target_include_directories(strata_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(strata_fuzz_support PUBLIC strata_core PRIVATE strata_warnings)

if(NOT STRATA_FUZZ)
    add_library(strata_fuzz_replay OBJECT replay_main.cpp)
    target_link_libraries(strata_fuzz_replay PRIVATE strata_fuzz_support strata_warnings)
endif()

set(_seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
set(_regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
# Mutations per seed in the replay tests: a few seconds per target in the g++ build. Under the
# sanitizers every run is several times slower, and corrupt EXR headers make OpenEXR allocate
# and clear up to 2 GB (docs/reliability.md), so those builds try fewer.
if(STRATA_SANITIZE)
    set(_mutations 100)
else()
    set(_mutations 300)
endif()

# strata_fuzz_target(NAME LIBRARY [FULL_STACKS] [SEEDS folder...]): fuzz_NAME from
# fuzz_NAME.cpp, linked with LIBRARY; the replay test mutates fuzz/seeds/NAME and the extra SEEDS
# folders. FULL_STACKS: under STRATA_SANITIZE the replay unwinds allocation stacks fully.
function(strata_fuzz_target name library)
    cmake_parse_arguments(ARG "FULL_STACKS" "" "SEEDS" ${ARGN})
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE strata_fuzz_support ${library} strata_warnings)
    if(STRATA_FUZZ)
        target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
        target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    else()
        target_link_libraries(fuzz_${name} PRIVATE strata_fuzz_replay)
        if(STRATA_BUILD_TESTS)
            set(_mutate --mutate ${_seeds}/${name})
            foreach(_folder IN LISTS ARG_SEEDS)
                list(APPEND _mutate --mutate ${_folder})
            endforeach()
            add_test(NAME fuzz_replay_${name}
                     COMMAND fuzz_${name} --mutations ${_mutations} ${_mutate}
                             ${_regressions}/${name}
                     WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
            set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz TIMEOUT 600)
            if(STRATA_SANITIZE AND ARG_FULL_STACKS)
                # Full allocation stacks, so that LeakSanitizer's suppressions can name the
                # third-party function that leaks: the default unwinder stops in the first
                # system library built without frame pointers (libstdc++, for the PNG leak).
                set_tests_properties(fuzz_replay_${name} PROPERTIES ENVIRONMENT_MODIFICATION
                    "ASAN_OPTIONS=string_append::fast_unwind_on_malloc=0")
            endif()
        endif()
    endif()
endfunction()

strata_fuzz_target(workspace strata_hybrid SEEDS
    ${PROJECT_SOURCE_DIR}/workspaces ${PROJECT_SOURCE_DIR}/workspaces/examples
    ${PROJECT_SOURCE_DIR}/workspaces/tools)
strata_fuzz_target(nrrd strata_io)
strata_fuzz_target(slc strata_io)
strata_fuzz_target(stl strata_io)
strata_fuzz_target(metaimage strata_io)
strata_fuzz_target(opendx strata_io)
strata_fuzz_target(cube strata_io)
strata_fuzz_target(pdb strata_io)
strata_fuzz_target(obj strata_io)
strata_fuzz_target(ply strata_io)
strata_fuzz_target(vtk_volume strata_io)
strata_fuzz_target(vtk_mesh strata_io)
strata_fuzz_target(vti strata_io)
strata_fuzz_target(vtp strata_io)
strata_fuzz_target(vtu strata_io)
strata_fuzz_target(png strata_io FULL_STACKS)
strata_fuzz_target(exr strata_io)
