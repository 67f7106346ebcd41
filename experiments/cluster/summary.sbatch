#!/bin/bash
# The summary of a sharded sweep, once every array task has finished (queued
# by submit-sweep.sh with --dependency=afterany): fails, naming them, if a
# shard left configurations without a run.
#SBATCH --job-name=radfmm-summary
#SBATCH --ntasks=1
#SBATCH --output=radfmm-summary-%j.out
set -euo pipefail
cd "${RADFMM_DIR:-$SLURM_SUBMIT_DIR}"
build/radfmm run "${EXPERIMENT:-experiments/scaling.json}" --summary-only ${RADFMM_RUN_ARGS:-}
