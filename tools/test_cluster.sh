#!/bin/sh
# make test-cluster: the Slurm scripts of experiments/cluster/ on a one-node
# Slurm started here (slurmctld and slurmd from Debian's slurm-wlm, munge
# for authentication, a throw-away configuration in a temporary folder and
# ports of its own), then stopped again. Checks that
# 1. submit-sweep.sh runs a tiny experiment as a 2-task job array and the
#    dependent summary job writes every configuration's row, each from one
#    shard;
# 2. direct-mpi.sbatch, mpirun inside the allocation, writes the result of
#    one process byte for byte.
#   tools/test_cluster.sh BUILD
set -eu
build=$(cd "$1" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
[ "$(id -u)" -eq 0 ] || { echo "test-cluster: run as root (it starts slurmd and munged)" >&2; exit 2; }
# The scripts call build/radfmm of RADFMM_DIR
[ "$build" = "$src/build" ] || { echo "test-cluster: BUILD must be $src/build (the scripts run build/radfmm)" >&2; exit 2; }
dir=$(mktemp -d "${TMPDIR:-/tmp}/radfmm_cluster.XXXXXX")
export SLURM_CONF=$dir/slurm.conf
started_munge=""
cleanup() {
  scontrol shutdown > /dev/null 2>&1 || true
  sleep 1
  [ -f "$dir/slurmd.pid" ] && kill "$(cat "$dir/slurmd.pid")" 2> /dev/null || true
  [ -f "$dir/slurmctld.pid" ] && kill "$(cat "$dir/slurmctld.pid")" 2> /dev/null || true
  [ -n "$started_munge" ] && [ -f /run/munge/munged.pid ] && kill "$(cat /run/munge/munged.pid)" 2> /dev/null || true
  rm -rf "$dir"
}
trap cleanup EXIT
fail() {
  echo "test-cluster: FAIL: $*" >&2
  for f in "$dir"/*.log "$dir"/*.out; do [ -f "$f" ] && { echo "--- $f" >&2; tail -20 "$f" >&2; }; done
  exit 1
}

# Ports of this run's own, so that a real Slurm on the machine is left alone
port=$((20000 + $$ % 20000))
host=$(hostname)
mkdir -p "$dir/state" "$dir/spool"
cat > "$SLURM_CONF" <<CONF
ClusterName=radfmmtest
SlurmctldHost=$host
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldPort=$port
SlurmdPort=$((port + 1))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF

# munge: the running daemon, or one started as the munge user
if ! pgrep -x munged > /dev/null; then
  mkdir -p /run/munge && chown munge:munge /run/munge
  su -s /bin/sh munge -c munged || fail "could not start munged"
  started_munge=1
fi
slurmctld -i || fail "slurmctld did not start"
slurmd || fail "slurmd did not start"
for i in $(seq 30); do
  sinfo -h -o %T 2> /dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %T | grep -q idle || fail "the node did not come up"

wait_jobs() {  # until the queue is empty, at most $1 seconds
  for i in $(seq "$1"); do
    [ -z "$(squeue -h 2> /dev/null)" ] && return 0
    sleep 1
  done
  fail "jobs still queued after $1 s: $(squeue -h)"
}

# 1. A tiny sweep in 2 shards, then its summary
cat > "$dir/t.json" <<'JSON'
{"format": "radfmm-experiment", "version": 1, "name": "t", "scenes": ["a"],
 "n": [300, 400, 500], "methods": ["direct", "slfmm"], "iterations": 2}
JSON
cd "$dir"
RADFMM_DIR=$src EXPERIMENT=$dir/t.json SHARDS=2 \
  RADFMM_RUN_ARGS="--results $dir/results --scenes $src/scenes" \
  sh "$src/experiments/cluster/submit-sweep.sh" --chdir="$dir" > "$dir/submit.out" 2>&1 \
  || fail "submit-sweep.sh: $(cat "$dir/submit.out")"
wait_jobs 300
summary=$dir/results/t/summary.csv
[ -f "$summary" ] || fail "the summary job wrote no summary"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { rows++; if ($c["status"] != "ok") bad = 1; shard[$c["shard"]]++ }
  END { if (rows != 6 || shard["0/2"] != 3 || shard["1/2"] != 3) bad = 1; exit bad }' "$summary" \
  || fail "summary: $(cat "$summary")"
echo "test-cluster: a 2-task job array ran 6 configurations, 3 each, and the summary job wrote them"

# 2. Direct over 2 MPI ranks inside an allocation, against one process
"$build/radfmm" solve --scene "$src/scenes/b.json" --n 1500 --method direct --iterations 3 \
  --out "$dir/one.csv" -q
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 RADFMM_DIR=$src \
  SCENE=$src/scenes/b.json N=1500 OUT=$dir/two.csv METRICS=$dir/two.json \
  MPIRUN_ARGS=--oversubscribe sbatch --chdir="$dir" "$src/experiments/cluster/direct-mpi.sbatch" \
  > /dev/null || fail "sbatch direct-mpi.sbatch"
wait_jobs 300
cmp -s "$dir/one.csv" "$dir/two.csv" || fail "direct over 2 ranks under Slurm differs from one process"
echo "test-cluster: direct over 2 MPI ranks in a Slurm allocation equals one process"
