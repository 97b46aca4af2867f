# The cluster path on a real Slurm: a one-node cluster on localhost (slurm_cluster.sh) runs the
# sample dataset's sweep as an array job. Skipped, with the reason, when Slurm cannot start
# (not root, slurm-wlm or munge not installed).
add_test(NAME slurm.ArrayJobEqualsLocalTune
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/SlurmArrayTest.sh $<TARGET_FILE:peduncle>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.ArrayJobEqualsLocalTune PROPERTIES LABELS slurm SKIP_RETURN_CODE 77
                     TIMEOUT 150 RUN_SERIAL TRUE ${PEDUNCLE_TEST_PROPERTIES})
