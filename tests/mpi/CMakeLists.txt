# strata run under mpirun (issue 16): frame-parallel batches, failing and silent ranks. Only
# where strata was built with MPI; each case skips (77) when mpirun is missing.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
    foreach(_case match fail usage silent)
        add_test(NAME MpiFrames.${_case}
                 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_frames.sh
                         $<TARGET_FILE:strata> ${PROJECT_SOURCE_DIR} ${_case})
        set_tests_properties(MpiFrames.${_case} PROPERTIES LABELS mpi TIMEOUT 300
                             SKIP_RETURN_CODE 77)
    endforeach()
endif()

# The batch ranges' parsing and product (modules/data/batch.h) need no MPI: tests/unit/test_batch.cpp.

# The data-parallel algorithms that need no MPI (the k-d split, the visibility order, the
# compositing against a double-precision reference) are tested in tests/unit/test_bricks.cpp.

# strata run --distribute data under mpirun on 1, 2, 3 and 4 ranks against one process.
add_executable(strata_image_compare image_compare.cpp)
target_link_libraries(strata_image_compare PRIVATE strata_io strata_warnings)
# The clip box on its own and the refusals need no MPI.
add_test(NAME MpiData.clipbox
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_data.sh $<TARGET_FILE:strata>
                 $<TARGET_FILE:strata_image_compare> ${PROJECT_SOURCE_DIR} clipbox)
if(MPI_C_FOUND)
    foreach(_case heart pieces shells supersampled inside edgeon orbit fault-data fault-context
                  fault-piece deep silent)
        add_test(NAME MpiData.${_case}
                 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_data.sh
                         $<TARGET_FILE:strata> $<TARGET_FILE:strata_image_compare>
                         ${PROJECT_SOURCE_DIR} ${_case})
        set_tests_properties(MpiData.${_case} PROPERTIES LABELS mpi TIMEOUT 300
                             SKIP_RETURN_CODE 77)
    endforeach()
endif()
