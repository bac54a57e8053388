# Determinism at several thread counts (oversubscription beyond 2 cores is intended): one
# ctest case per count, each comparing against a 1-thread run of the same state.
foreach(nt 1 2 3 4 7)
  add_test(NAME determinism_threads_${nt}
           COMMAND determinism_test --gtest_filter=Determinism.*)
  set_tests_properties(determinism_threads_${nt} PROPERTIES
                       ENVIRONMENT "SILODEM_TEST_THREADS=${nt};OMP_NUM_THREADS=${nt};OMP_WAIT_POLICY=PASSIVE"
                       LABELS determinism)
endforeach()
