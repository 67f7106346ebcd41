#!/usr/bin/env bash
# Visibility's rays per pair (issue 12, part 8): the direct method with
# --visibility rays and k segments per pair, converged, against the same
# with the most the solver takes (k = 256, the many-ray reference), on
# scene C at one N for every square k up to 64 (the trade-off: error against
# rays and their time) and, for the default k, on C and D at larger N (the
# check that the default is accurate enough, and that Table 15's reference,
# direct with the default k, is itself near the many-ray one).
#
#   experiments/visibility_samples.sh OUT MODE BUILD
#
# Writes OUT/summary-samples.csv (one row per scene, N and k; the report's
# table and sentences come from it: experiments/report/visibility_samples.awk)
# and per-patch results in OUT/raw/ (not in git). experiments/visibility.sh
# runs it into its own new folder; alone, OUT = results/visibility adds the
# summary beside that experiment's. The direct method with rays casts k
# segments for every facing pair the audit cannot clear (about 0.7 N^2 / 2 on
# C): the reference at N = 5,000 is 2.2e9 rays, about a minute on this
# machine (some 3e7 rays/s on 2 threads), so the check stops there.
set -euo pipefail
out=$1
mode=$2
bin=$3/radfmm
# The solver's default k and its largest (kMaxVisibilitySamples), as its
# help gives them: the default is what the trade-off should justify, the
# largest the reference
samples_help=$("$bin" solve --help | grep -e '--visibility-samples ' || true)
default=$(sed -n 's/.*--visibility-samples [A-Z]*=\([0-9]*\).*/\1/p' <<< "$samples_help")
reference=$(sed -n 's/.* to \([0-9]*\) (stratified).*/\1/p' <<< "$samples_help")
if [ -z "$default" ] || [ -z "$reference" ]; then
  echo "visibility_samples.sh: no default or largest --visibility-samples in radfmm solve --help" >&2
  exit 1
fi
if [ "$mode" = quick ]; then
  sweep_n=1000; sweep_k="1 4 16"; checks="d:1000"
else
  # Every square up to 64 at the sweep's N; the default against the
  # reference on both scenes up to Table 15's N (5,000)
  sweep_n=2000; sweep_k="1 4 9 16 25 36 49 64"; checks="d:2000 c:5000 d:5000"
fi
json() { jq -r "$1" "$2"; }
load() { cut -d' ' -f1 /proc/loadavg; }
mkdir -p "$out/raw"
summary=$out/summary-samples.csv.tmp
echo "scene,n_requested,n,k,default_k,reference_k,rays,visibility_s,setup_s,iterations,max_abs,mean_abs,rel_l2,load,commit,dirty,date" > "$summary"

# run SCENE N K: one converged direct solve with k rays per pair into raw/
run() {
  echo "visibility samples: $1 N=$2 direct --visibility rays --visibility-samples $3"
  "$bin" solve -q --scene "scenes/$1.json" --n "$2" --method direct --visibility rays \
    --visibility-samples "$3" --out "$out/raw/samples-$1-$2-$3.csv" --metrics "$out/raw/samples-$1-$2-$3.json"
}

# row SCENE N K: its summary row, against the reference run at the same N
row() {
  local base=$out/raw/samples-$1-$2 errors=",,"
  if [ "$3" != "$reference" ]; then
    "$bin" compare "$base-$3.csv" "$base-$reference.csv" --json "$base-$3-compare.json" > /dev/null
    errors=$(json '[.all.max_abs, .all.mean_abs, .all.rel_l2] | map(tostring) | join(",")' "$base-$3-compare.json")
  fi
  local fields
  fields=$(jq -r --arg k "$3" --arg dk "$default" --arg ref "$reference" \
    '[.n, $k, $dk, $ref, .visibility.rays, .visibility.seconds, .setup_seconds, .iterations] | map(. // "" | tostring) | join(",")' \
    "$base-$3.json")
  local prov
  prov=$(json '[.provenance.git_commit, (.provenance.git_dirty|tostring), .provenance.date]|join(",")' "$base-$3.json")
  echo "$1,$2,$fields,$errors,$(load),$prov" >> "$summary"
}

# scene_runs SCENE N K...: the reference first, then each k, then the rows
scene_runs() {
  local s=$1 n=$2 k
  shift 2
  run "$s" "$n" "$reference"
  for k in "$@"; do run "$s" "$n" "$k"; done
  for k in "$@" "$reference"; do row "$s" "$n" "$k"; done
}

# The trade-off on C (the default k among the sweep's, once)
scene_runs c "$sweep_n" $(printf '%s\n' $sweep_k "$default" | sort -n -u | grep -vx "$reference")
for c in $checks; do scene_runs "${c%%:*}" "${c#*:}" "$default"; done
mv "$summary" "$out/summary-samples.csv"
echo "visibility samples: $out/summary-samples.csv"
