#!/bin/bash
# One experiment as a Slurm job array: task I of N runs shard I/N of the
# sweep into the shared results folder (radfmm run --shard; README "On a
# cluster"). Submit with submit-sweep.sh, which queues summary.sbatch after
# the array. The two lines to edit: the array's size (indices 0 to N-1, no
# step: task I runs shard I of N) and each task's cores.
#SBATCH --job-name=radfmm-sweep
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --output=radfmm-sweep-%A-%a.out
set -euo pipefail
# Run from the radfmm checkout (built: make build); the results folder must
# be on a file system every node sees.
cd "${RADFMM_DIR:-$SLURM_SUBMIT_DIR}"
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# Shard I of N from the array, whatever its first index; a step would skip shards
if [ "${SLURM_ARRAY_TASK_STEP:-1}" != 1 ]; then
  echo "sweep-array.sbatch: --array with a step leaves shards unrun: use 0-(N-1)" >&2
  exit 2
fi
build/radfmm run "${EXPERIMENT:-experiments/scaling.json}" \
  --shard "$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN))/$SLURM_ARRAY_TASK_COUNT" ${RADFMM_RUN_ARGS:-}
