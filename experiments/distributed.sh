#!/usr/bin/env bash
# The measurements behind the report's "Beyond one machine" (issue 13,
# part 7): mlfmm on one thread, its stage times per apply, and what a Morton
# partition of its tree over P ranks would give each rank to compute and to
# receive (methods/morton_partition.hpp, in the metrics' parameters.partition).
# No distributed FMM runs: the per-rank compute time is each stage's measured
# time times the rank's share of that stage's work.
#
#   experiments/distributed.sh RESULTS MODE BUILD
#
# Writes RESULTS/distributed/summary.csv: one row per scene, N and P (P = 1
# the measured process itself), with the stage medians (seconds per apply,
# over the applies after the first), the model's compute time of the
# slowest and the mean rank, and the largest and mean locally essential
# tree's remote part (multipoles, patches, shared nodes, peers). Metrics
# JSON in RESULTS/distributed/raw/ (not in git).
set -euo pipefail
results=$1
mode=$2
bin=$3/radfmm
out=$results/distributed
if [ "$mode" = quick ]; then sizes="3000 8000"; else sizes="20000 50000 100000"; fi
raw=$out.new/raw
rm -rf "$out.new"
mkdir -p "$raw"
summary=$out.new/summary.csv
echo "scene,n,ranks,setup_s,apply_s,p2p_s,p2m_s,m2m_s,m2l_s,p2l_s,l2l_s,l2p_s,m2p_s,bound_s,compute_max_s,compute_mean_s,rows_max,multipoles_max,multipoles_mean,patches_max,patches_mean,shared_max,peers_max,values_per_multipole,bytes_per_value,load,commit,dirty,date" > "$summary"

# One CSV row per P from a solve's metrics: the stage medians, and per rank
# the sum of each stage's time times its share (M2M and L2L by the rank's
# share of nodes; P2M, L2P and the mixed bound by its share of rows)
rows='
def med: sort | if length == 0 then 0 else .[(length / 2 | floor)] end;
def mean: if length == 0 then 0 else add / length end;
.n as $n | .per_iteration[1:] as $its
| (["P2P", "P2M", "M2M", "M2L", "P2L", "L2L", "L2P", "M2P", "mixed-bound"]
   | map(. as $k | [$its[].stages[$k] // 0] | med)) as $s
| ([.apply_seconds[1:][]] | med) as $apply
| (.provenance | [.git_commit, (.git_dirty | tostring), .date]) as $prov
| .parameters.partition as $part
| def rank: $s[0] * .p2p + $s[3] * .m2l + $s[7] * .m2p + $s[4] * .p2l + ($s[2] + $s[5]) * .nodes
            + ($s[1] + $s[6] + $s[8]) * .rows / $n;
  ([$scene, $n, 1, .setup_seconds, $apply] + $s + [($s | add), ($s | add), $n, 0, 0, 0, 0, 0, 0]
   + [$part.values_per_multipole, $part.bytes_per_value, $load] + $prov),
  ($part.by_ranks[] | .per_rank as $r
   | [$scene, $n, .ranks, null, null] + ($s | map(null))
     + [([$r[] | rank] | max), ([$r[] | rank] | mean), ([$r[].rows] | max),
        ([$r[].remote_multipoles] | max), ([$r[].remote_multipoles] | mean),
        ([$r[].remote_patches] | max), ([$r[].remote_patches] | mean),
        ([$r[].shared_nodes] | max), ([$r[].peers] | max)]
     + [$part.values_per_multipole, $part.bytes_per_value, $load] + $prov)
| map(. // "" | tostring) | join(",")'

for s in a b; do
  for n in $sizes; do
    echo "distributed: mlfmm on $s, N=$n, 1 thread"
    load=$(cut -d' ' -f1 /proc/loadavg)
    "$bin" solve -q --scene "scenes/$s.json" --n "$n" --method mlfmm --form-factor point \
      --threads 1 --iterations 4 --out "$raw/$s-$n.csv" --metrics "$raw/$s-$n.json"
    jq -r --arg scene "$s" --arg load "$load" "$rows" "$raw/$s-$n.json" >> "$summary"
  done
done
# Replaces the old results only once every run has finished
rm -rf "$out"
mv "$out.new" "$out"
echo "distributed: $out/summary.csv"
