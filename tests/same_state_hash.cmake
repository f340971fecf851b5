# ctest script: runs two dem_bench builds (A, B) on the same short reference run and fails unless
# both print the same state hash (FNV-1a of the final x, y, vx, vy). Used to check that the
# portable binary's multiversioned kernels (AVX-512 / AVX2 clones, picked from this CPU) and an
# SSE2-only build of the same sources give the same trajectory bit for bit, and that the distance
# test kernels (GRANMIX_PAIR_KERNEL, given as ENV_A / ENV_B = "NAME=value") and the time-skewed
# blocks (GRANMIX_SKEW) do. ENV2_A / ENV2_B: a second variable.
if(NOT THREADS)
  set(THREADS 1)
endif()
foreach(exe A B)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env ${ENV_${exe}} ${ENV2_${exe}} ${${exe}} 0 1500 ${THREADS} uniform 500
                  OUTPUT_VARIABLE out_${exe} RESULT_VARIABLE rc_${exe})
  string(REGEX MATCH "state [0-9a-f]+" hash_${exe} "${out_${exe}}")
  if(NOT rc_${exe} EQUAL 0 OR NOT hash_${exe})
    message(FATAL_ERROR "${${exe}} failed (exit ${rc_${exe}}): ${out_${exe}}")
  endif()
endforeach()
# EXPECT_B: a regular expression B's output must match (that what B was asked to run really ran).
if(EXPECT_B AND NOT out_B MATCHES "${EXPECT_B}")
  message(FATAL_ERROR "${B} did not print '${EXPECT_B}': ${out_B}")
endif()
if(NOT hash_A STREQUAL hash_B)
  message(FATAL_ERROR "different trajectories: ${hash_A} (${A}) vs ${hash_B} (${B})")
endif()
message(STATUS "same ${hash_A}")
