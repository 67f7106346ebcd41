#!/bin/bash
# The direct method split over MPI ranks (radfmm solve under mpirun: each
# rank computes its share of the receivers; the result equals one process's).
# The two lines to edit: the number of ranks and the cores per rank (the
# solve's scene and N come from SCENE and N, or edit the command below).
#SBATCH --job-name=radfmm-direct
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --output=radfmm-direct-%j.out
set -euo pipefail
cd "${RADFMM_DIR:-$SLURM_SUBMIT_DIR}"
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# Open MPI's mpirun reads the allocation from Slurm: one rank per task, each
# bound to its task's cores (plain mpirun would bind a rank to one core)
mpirun --map-by "slot:PE=${SLURM_CPUS_PER_TASK:-1}" --bind-to core ${MPIRUN_ARGS:-} build/radfmm solve --scene "${SCENE:-scenes/b.json}" --n "${N:-100000}" \
  --method direct --iterations 3 --out "${OUT:-direct-$SLURM_JOB_ID.csv}" \
  --metrics "${METRICS:-direct-$SLURM_JOB_ID.json}"
