# A study in pieces (issue: Monte Carlo beyond one machine): shards merged, bad shard sets
# refused, and MPI runs equal to the single-process run.  Included by tests/cli/CMakeLists.txt.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(SCALE ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scale_check.py)
  set(EXE $<TARGET_FILE:sjacert>)
  add_test(NAME cli.shards_merge_to_unsharded COMMAND ${SCALE} shards ${EXE} ${O}/scale_shards)
  add_test(NAME cli.merge_rejects_bad_sets COMMAND ${SCALE} reject ${EXE} ${O}/scale_reject)
  set(scale_tests cli.shards_merge_to_unsharded cli.merge_rejects_bad_sets)
  # Open MPI's own allocations at MPI_Init are reported as leaks by the address sanitizer, so the
  # MPI runs are checked in the plain build only.
  if(SJACERT_WITH_MPI AND MPIEXEC_EXECUTABLE AND NOT SJACERT_SANITIZE)
    foreach(np 1 2 3)
      add_test(NAME cli.mpi_${np}_ranks_equal_single COMMAND ${SCALE} mpi ${EXE} ${O}/scale_mpi${np} ${MPIEXEC_EXECUTABLE} ${np})
      list(APPEND scale_tests cli.mpi_${np}_ranks_equal_single)
    endforeach()
    # The ranks fail alike: a failure on one rank reaches every rank, naming it.
    add_executable(mpi_rank_failure ${CMAKE_CURRENT_SOURCE_DIR}/mpi_rank_failure.cpp)
    target_link_libraries(mpi_rank_failure PRIVATE sjacert::analysis)
    add_test(NAME cli.mpi_rank_failure_reaches_every_rank
      COMMAND ${MPIEXEC_EXECUTABLE} -np 3 $<TARGET_FILE:mpi_rank_failure>)
    set_tests_properties(cli.mpi_rank_failure_reaches_every_rank PROPERTIES
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
    list(APPEND scale_tests cli.mpi_rank_failure_reaches_every_rank)
  endif()
  set_tests_properties(${scale_tests} PROPERTIES LABELS cli TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
