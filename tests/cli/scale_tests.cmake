# A study in pieces (issue: Monte Carlo beyond one machine): shards merged, bad shard sets
# refused, and MPI runs equal to the single-process run.  Included by tests/cli/CMakeLists.txt.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(SCALE ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scale_check.py)
  set(EXE $<TARGET_FILE:sjacert>)
  add_test(NAME cli.shards_merge_to_unsharded COMMAND ${SCALE} shards ${EXE} ${O}/scale_shards)
  add_test(NAME cli.merge_rejects_bad_sets COMMAND ${SCALE} reject ${EXE} ${O}/scale_reject)
  # Edited and forged shards (hashes recomputed as a forger would) are refused, naming the field or case.
  add_test(NAME cli.merge_rejects_forged_shards
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/shard_forgery.py ${EXE} ${O}/scale_forgery)
  set(scale_tests cli.shards_merge_to_unsharded cli.merge_rejects_bad_sets cli.merge_rejects_forged_shards)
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

# Shard and demonstration options: refused when they cannot mean anything, and a failing shard
# leaves no shard file.
sjacert_cli_test(shard_needs_file CODE 2 ARGS montecarlo --shard 0/3 STDERR "--shard: needs --shard-file")
sjacert_cli_test(shard_out_of_range CODE 2 ARGS montecarlo --shard 3/3 --shard-file ${O}/shard_range.json
  STDERR "--shard 3/3: expected K/S with 0 <= K < S" LACKS_FILES shard_range.json)
sjacert_cli_test(shard_malformed CODE 2 ARGS montecarlo --shard 1of3 --shard-file ${O}/shard_bad.json
  STDERR "--shard 1of3: expected K/S" LACKS_FILES shard_bad.json)
sjacert_cli_test(shard_not_with_out CODE 2 ARGS montecarlo --shard 0/2 --shard-file ${O}/shard_out.json --out ${O}/out_shard
  STDERR "--out: not with --shard" NO_DIR ${O}/out_shard LACKS_FILES shard_out.json)
sjacert_cli_test(shard_bad_input CODE 2 ARGS montecarlo --config ${D}/nan.toml --shard 0/2 --shard-file ${O}/shard_nan.json
  STDERR "nan.toml:[0-9]+: gains.gamma" LACKS_FILES shard_nan.json)
sjacert_cli_test(shard_cannot_write CODE 3 ARGS montecarlo --cases 2 --shard 0/2 --shard-file ${D}/nan.toml/shard.json
  STDERR "cannot write output: .*nan.toml/shard.json")
sjacert_cli_test(merge_needs_files CODE 2 ARGS merge STDERR "files is required")
sjacert_cli_test(merge_not_a_shard CODE 2 ARGS merge ${D}/nan.toml STDERR "nan.toml: not a shard file")
sjacert_cli_test(target_pfail_demonstrated CODE 0 ARGS montecarlo --target-pfail 0.2 --json
  STDOUT "\"status\": \"demonstrated\"")
sjacert_cli_test(target_pfail_failure_found CODE 1 ARGS montecarlo --config ${D}/paper_sign.toml --target-pfail 0.2
  STDOUT "target failure probability: not demonstrated")
sjacert_cli_test(target_pfail_too_many_cases CODE 2 ARGS montecarlo --target-pfail 1e-9 STDERR "--target-pfail = 1e-09: .* needs about")
sjacert_cli_test(target_pfail_not_with_cases CODE 2 ARGS montecarlo --target-pfail 0.1 --cases 5
  STDERR "--cases: not with --target-pfail")
sjacert_cli_test(confidence_needs_target CODE 2 ARGS montecarlo --confidence 0.9 STDERR "--confidence: needs --target-pfail")
