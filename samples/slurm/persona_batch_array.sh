#!/bin/sh
# One shard of a dialogue library per Slurm array task: task K of N runs `persona batch --shard K/N`
# over a folder every node sees, and writes its own report (report-K.json). submit.sh submits the
# array and the job that merges the reports. Any of these can be given to sbatch as options instead:
#SBATCH --job-name=persona-batch
#SBATCH --cpus-per-task=2
#
# Environment: PERSONA (the persona binary), MANIFEST, OUT_DIR; optional BATCH_ARGS (e.g. "--fps 60").
set -eu
: "${PERSONA:?the persona binary}" "${MANIFEST:?the manifest}" "${OUT_DIR:?the output folder}"
k="${SLURM_ARRAY_TASK_ID:?run as a Slurm array task}"
n="${SLURM_ARRAY_TASK_COUNT:?run as a Slurm array task}"
# A shard's failed lines are in its report; the exit code tells Slurm that the task did not succeed.
# shellcheck disable=SC2086
exec "$PERSONA" batch --manifest "$MANIFEST" --out-dir "$OUT_DIR" --shard "$k/$n" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --report "$OUT_DIR/report-$k.json" --resume ${BATCH_ARGS:-}
