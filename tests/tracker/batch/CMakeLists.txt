# The batch stage: manifests (bad lines reported, not fatal), shards, and whole batches of flite lines
# (outputs, the report, --resume, merging the shards' reports). The manifest and shard tests also run
# under the sanitizers.
persona_add_test(batch_manifest_tests SOURCES manifest_test.cpp LIBS persona::batch LABELS cpu SANITIZE)
persona_add_test(batch_run_tests SOURCES batch_test.cpp
  LIBS persona::batch persona::synth persona::audio persona::animation nlohmann_json::nlohmann_json LABELS cpu)
if(TARGET persona)
  # The CLI's exit codes: 1 when a line fails, 0 when all succeed, 2 for a bad shard, 3 for a missing manifest.
  add_test(NAME cli_batch_exit_codes
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_batch_test.sh $<TARGET_FILE:persona> ${CMAKE_CURRENT_BINARY_DIR}/cli-batch)
  set_tests_properties(cli_batch_exit_codes PROPERTIES LABELS cpu)
  # Past one machine: a single-node Slurm on localhost runs a 4-shard array (samples/slurm/).
  add_test(NAME slurm_array_batch
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:persona> ${PROJECT_SOURCE_DIR}/samples/slurm/submit.sh
            ${CMAKE_CURRENT_BINARY_DIR}/slurm)
  set_tests_properties(slurm_array_batch PROPERTIES LABELS cpu TIMEOUT 300)
endif()
