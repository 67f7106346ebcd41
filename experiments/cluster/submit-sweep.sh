#!/bin/sh
# Queues a sharded sweep and its summary:
#   EXPERIMENT=experiments/scaling.json experiments/cluster/submit-sweep.sh [sbatch options]
# (options go to both jobs, e.g. --partition=...; SHARDS=N overrides the
# array's size, 0 to N-1). Prints the two job ids.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
array=$(sbatch --parsable ${SHARDS:+--array=0-$((SHARDS - 1))} "$@" "$here/sweep-array.sbatch")
summary=$(sbatch --parsable "$@" --dependency=afterany:"${array%%;*}" "$here/summary.sbatch")
echo "sweep array job $array, summary job $summary"
